// Bare-metal start-up for the emulated MPS2 boards (Cortex-M3 and -M4F):
// vector table, reset handler, fault reporting, and the few C/C++ runtime
// hooks that would otherwise come from newlib with their printf and malloc.
//
// Reset: enable the FPU (M4F), copy .data from its load address, zero .bss,
// run the static constructors (__preinit_array, __init_array), call main(),
// and end the emulation with main's return value as the exit status.
#include <cstdint>

#include "board/qemu_common/mps2.hpp"
#include "board/qemu_common/target_io.hpp"

// Symbols of board/qemu_common/mps2.ld.
extern "C" {
extern std::uint32_t __data_load__[];
extern std::uint32_t __data_start__[];
extern std::uint32_t __data_end__[];
extern std::uint32_t __bss_start__[];
extern std::uint32_t __bss_end__[];
extern std::uint32_t __stack_top__[];
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

[[noreturn]] void Reset_Handler() noexcept;
void Default_Handler() noexcept;
void HardFault_Handler() noexcept;
void NMI_Handler() noexcept __attribute__((weak, alias("Default_Handler")));
void MemManage_Handler() noexcept __attribute__((weak, alias("HardFault_Handler")));
void BusFault_Handler() noexcept __attribute__((weak, alias("HardFault_Handler")));
void UsageFault_Handler() noexcept __attribute__((weak, alias("HardFault_Handler")));
void SVC_Handler() noexcept __attribute__((weak, alias("Default_Handler")));
void DebugMon_Handler() noexcept __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler() noexcept __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler() noexcept __attribute__((weak, alias("Default_Handler")));
}

namespace {
using Vector = void (*)();
constexpr int kExternalIrqs = 32;  // AN385/AN386 NVIC
}  // namespace

// IRQ n of the board: weak, so that a driver defines Irq<n>_Handler-style
// entries by name only when it needs one. All unused ones report and exit.
#define PHALANX_IRQ(n) extern "C" void IRQ##n##_Handler() noexcept __attribute__((weak, alias("Default_Handler")))
PHALANX_IRQ(0);
PHALANX_IRQ(1);
PHALANX_IRQ(2);
PHALANX_IRQ(3);
PHALANX_IRQ(4);
PHALANX_IRQ(5);
PHALANX_IRQ(6);
PHALANX_IRQ(7);
PHALANX_IRQ(8);
PHALANX_IRQ(9);
PHALANX_IRQ(10);
PHALANX_IRQ(11);
PHALANX_IRQ(12);
PHALANX_IRQ(13);
PHALANX_IRQ(14);
PHALANX_IRQ(15);
PHALANX_IRQ(16);
PHALANX_IRQ(17);
PHALANX_IRQ(18);
PHALANX_IRQ(19);
PHALANX_IRQ(20);
PHALANX_IRQ(21);
PHALANX_IRQ(22);
PHALANX_IRQ(23);
PHALANX_IRQ(24);
PHALANX_IRQ(25);
PHALANX_IRQ(26);
PHALANX_IRQ(27);
PHALANX_IRQ(28);
PHALANX_IRQ(29);
PHALANX_IRQ(30);
PHALANX_IRQ(31);
#undef PHALANX_IRQ

// The table the core reads at reset (VTOR = 0 on MPS2: code SSRAM at 0x0).
extern "C" __attribute__((section(".vectors"), used)) const Vector g_vectors[16 + kExternalIrqs] = {
    reinterpret_cast<Vector>(__stack_top__),
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
    MemManage_Handler,
    BusFault_Handler,
    UsageFault_Handler,
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    SVC_Handler,
    DebugMon_Handler,
    nullptr,
    PendSV_Handler,
    SysTick_Handler,
    IRQ0_Handler,
    IRQ1_Handler,
    IRQ2_Handler,
    IRQ3_Handler,
    IRQ4_Handler,
    IRQ5_Handler,
    IRQ6_Handler,
    IRQ7_Handler,
    IRQ8_Handler,
    IRQ9_Handler,
    IRQ10_Handler,
    IRQ11_Handler,
    IRQ12_Handler,
    IRQ13_Handler,
    IRQ14_Handler,
    IRQ15_Handler,
    IRQ16_Handler,
    IRQ17_Handler,
    IRQ18_Handler,
    IRQ19_Handler,
    IRQ20_Handler,
    IRQ21_Handler,
    IRQ22_Handler,
    IRQ23_Handler,
    IRQ24_Handler,
    IRQ25_Handler,
    IRQ26_Handler,
    IRQ27_Handler,
    IRQ28_Handler,
    IRQ29_Handler,
    IRQ30_Handler,
    IRQ31_Handler,
};

// main() may not be called by name in C++; this is the same symbol.
int application_main() __asm__("main");

extern "C" void Reset_Handler() noexcept {
  using namespace phalanx::board::mps2;
#if defined(__ARM_FP)
  // Full access to CP10/CP11 before any floating-point instruction runs.
  reg(kScbCpacr) = reg(kScbCpacr) | (0xFU << 20);
  asm volatile("dsb\n\tisb" ::: "memory");
#endif
  // Faults get their own handlers (reported separately), and an integer
  // division by zero traps instead of silently giving 0.
  reg(kScbShcsr) = reg(kScbShcsr) | kShcsrFaultEnables;
  reg(kScbCcr) = reg(kScbCcr) | kCcrDiv0Trp;

  // volatile pointers: keep these loops from being turned into memcpy/memset
  // calls, which is harmless here but makes the reset path depend on libc.
  const volatile std::uint32_t* src = __data_load__;
  for (volatile std::uint32_t* dst = __data_start__; dst < __data_end__;) *dst++ = *src++;
  for (volatile std::uint32_t* dst = __bss_start__; dst < __bss_end__;) *dst++ = 0U;

  for (auto* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();

  const int rc = application_main();
  phalanx::target::exit(rc);
}

namespace {
std::uint32_t ipsr() {
  std::uint32_t v;
  asm volatile("mrs %0, ipsr" : "=r"(v));
  return v;
}
}  // namespace

extern "C" void Default_Handler() noexcept {
  phalanx::target::Line line;
  line.text("FATAL: unexpected exception ").udec(ipsr() & 0x1FFU).flush();
  phalanx::target::exit(phalanx::target::kExitUnexpectedIrq);
}

// Called from the naked HardFault_Handler with the stacked exception frame
// (r0-r3, r12, lr, pc, xpsr) of whichever stack was in use.
extern "C" [[noreturn]] __attribute__((used)) void phalanx_fault_report(const std::uint32_t* frame) {
  using namespace phalanx::board::mps2;
  const std::uint32_t cfsr = reg(kScbCfsr);
  phalanx::target::Line line;
  line.text("FATAL: fault (exception ").udec(ipsr() & 0x1FFU).text(") pc=").hex(frame[6]).text(" lr=").hex(frame[5]);
  line.text(" cfsr=").hex(cfsr).text(" hfsr=").hex(reg(kScbHfsr));
  if ((cfsr & (1U << 7)) != 0U) line.text(" mmfar=").hex(reg(kScbMmfar));
  if ((cfsr & (1U << 15)) != 0U) line.text(" bfar=").hex(reg(kScbBfar));
  line.flush();
  phalanx::target::exit(phalanx::target::kExitFault);
}

extern "C" __attribute__((naked)) void HardFault_Handler() noexcept {
  asm volatile(
      "tst lr, #4\n\t"
      "ite eq\n\t"
      "mrseq r0, msp\n\t"
      "mrsne r0, psp\n\t"
      "b phalanx_fault_report\n\t");
}

// --- runtime hooks -------------------------------------------------------
namespace {
[[noreturn]] void assert_exit(const char* what, const char* file, int line_no) {
  phalanx::target::Line line;
  line.text("FATAL: ").text(what);
  if (file != nullptr) line.text(" at ").text(file).ch(':').dec(line_no);
  line.flush();
  phalanx::target::exit(phalanx::target::kExitAssert);
}
}  // namespace

extern "C" {
// toolchain/target_config.h routes eigen_assert here.
void phalanx_assert_failed(const char* file, int line) { assert_exit("assertion failed", file, line); }
// <cassert>'s assert() (when NDEBUG is off): replaces newlib's, which prints with fiprintf.
[[noreturn]] void __assert_func(const char* file, int line, const char*, const char* expr) {
  phalanx::target::Line l;
  l.text("FATAL: assert(").text(expr).text(") at ").text(file).ch(':').dec(line).flush();
  phalanx::target::exit(phalanx::target::kExitAssert);
}
// Replaces newlib's, which raises SIGABRT through _kill/_getpid.
[[noreturn]] void abort() { assert_exit("abort()", nullptr, 0); }
// Instead of libsupc++'s, which calls std::terminate and the exception runtime.
[[noreturn]] void __cxa_pure_virtual() { assert_exit("pure virtual call", nullptr, 0); }
// -fno-use-cxa-atexit: destructors of static objects are registered with
// atexit(). A bare-metal image never returns to anyone, so they never run:
// accept the registration and drop it (newlib's keeps a table for nothing).
int atexit(void (*)()) { return 0; }
}
