#include "board/qemu_common/loop_clock.hpp"

#include "board/qemu_common/mps2.hpp"

namespace phalanx::board {
namespace {
volatile std::uint32_t g_ticks = 0;
LoopClock::Hook volatile g_hook = nullptr;
}  // namespace

bool LoopClock::start(std::uint32_t rate_hz, Hook hook) {
  using namespace mps2;
  if (rate_hz == 0U) return false;
  const std::uint32_t period = kSysClkHz / rate_hz;
  if (period < 2U || period - 1U > 0x00FF'FFFFU) return false;
  reg(kSysTickCsr) = 0U;
  g_hook = hook;
  g_ticks = 0U;
  // SysTick has the lowest configurable priority here: the loop's math may be
  // preempted by the sampling interrupts of a real board.
  reg(kScbShpr3) = (reg(kScbShpr3) & 0x00FF'FFFFU) | (0xE0U << 24);
  reg(kSysTickRvr) = period - 1U;
  reg(kSysTickCvr) = 0U;
  reg(kSysTickCsr) = kSysTickClkSourceCpu | kSysTickTickInt | kSysTickEnable;
  return true;
}

void LoopClock::install(Hook hook, std::uint8_t priority) {
  using namespace mps2;
  g_hook = hook;
  reg(kScbShpr3) = (reg(kScbShpr3) & 0x00FF'FFFFU) | (static_cast<std::uint32_t>(priority) << 24);
}

bool LoopClock::start_cycles(std::uint32_t cycles) {
  using namespace mps2;
  if (cycles < 2U || cycles - 1U > 0x00FF'FFFFU) return false;
  reg(kSysTickCsr) = 0U;
  reg(kSysTickRvr) = cycles - 1U;
  reg(kSysTickCvr) = 0U;
  reg(kSysTickCsr) = kSysTickClkSourceCpu | kSysTickTickInt | kSysTickEnable;
  return true;
}

void LoopClock::pend() {
  mps2::reg(mps2::kScbIcsr) = mps2::kIcsrPendStSet;
  asm volatile("dsb\n\tisb" ::: "memory");
}

void LoopClock::stop() { mps2::reg(mps2::kSysTickCsr) = 0U; }

std::uint32_t LoopClock::ticks() { return g_ticks; }

// Spins rather than sleeping in WFI. Under QEMU 7.2 with -icount
// sleep=off, every WFI wait lasted two timer periods and one of the two
// interrupts was lost (SysTick and the CMSDK timers alike), and sleep=on
// makes virtual time follow the host's clock (not deterministic). Spinning
// is exact and deterministic; it costs 1e6 emulated instructions per ms of
// waiting, so tests that need many cycles step their plant back to back
// instead of waiting for the clock.
void LoopClock::wait_next_tick() {
  const std::uint32_t t0 = g_ticks;
  while (g_ticks == t0) {
  }
}

}  // namespace phalanx::board

extern "C" void SysTick_Handler() noexcept {
  phalanx::board::g_ticks = phalanx::board::g_ticks + 1U;
  if (auto hook = phalanx::board::g_hook) hook();
}
