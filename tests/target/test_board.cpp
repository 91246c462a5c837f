// The emulated board's own support: start-up (data, bss, constructors,
// FPU, stack), the SysTick loop clock, and the instruction counter.
#include <cstdint>

#include "board/qemu_common/icount.hpp"
#include "board/qemu_common/loop_clock.hpp"
#include "board/qemu_common/mps2.hpp"
#include "tests/target/harness/ttest.hpp"

extern "C" std::uint32_t __stack_bottom__[];
extern "C" std::uint32_t __stack_top__[];

namespace {
std::uint32_t g_initialised = 0xC0FFEE42U;  // .data: copied from flash by Reset_Handler
std::uint32_t g_zeroed[16];                 // .bss: zeroed by Reset_Handler

struct ConstructedAtStartup {
  ConstructedAtStartup() : value(opaque_seven()) {}
  static int opaque_seven() {
    volatile int v = 7;
    return v;
  }
  int value;
};
ConstructedAtStartup g_constructed;  // dynamic initialisation: runs from __init_array

namespace bi = phalanx::board::icount;

// Exactly 2 * n instructions (n >= 1) between the two timer reads, plus the
// fixed cost of the reads themselves.
[[gnu::noinline]] std::uint32_t time_loop(std::uint32_t n) {
  const std::uint32_t t0 = bi::now();
  asm volatile(
      "1:\n\t"
      "subs %0, %0, #1\n\t"
      "bne 1b\n\t"
      : "+l"(n)
      :
      : "cc");
  return bi::now() - t0;
}
}  // namespace

TEST(startup_copies_data_and_zeroes_bss) {
  ASSERT_EQ(g_initialised, 0xC0FFEE42U);
  for (const auto w : g_zeroed) ASSERT_EQ(w, 0U);
}

TEST(startup_runs_static_constructors) { ASSERT_EQ(g_constructed.value, 7); }

TEST(stack_is_ours_and_aligned) {
  std::uint32_t sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  ASSERT_TRUE(sp > reinterpret_cast<std::uintptr_t>(__stack_bottom__));
  ASSERT_TRUE(sp <= reinterpret_cast<std::uintptr_t>(__stack_top__));
  ASSERT_EQ(reinterpret_cast<std::uintptr_t>(__stack_top__) % 8U, 0U);
}

#if defined(__ARM_FP)
TEST(fpu_enabled_on_m4) {
  ASSERT_EQ(phalanx::board::mps2::reg(phalanx::board::mps2::kScbCpacr) & (0xFU << 20), 0xFU << 20);
  volatile float a = 1.5F;
  volatile float b = -2.25F;
  ASSERT_EQ(a * b, -3.375F);
}
#endif

TEST(icount_counts_instructions_exactly) {
  // With -icount shift=0 a tick of the 25 MHz timer is 40 instructions. The
  // difference between two loop lengths removes the fixed overhead; what is
  // left must be 2 instructions per iteration, to within the resolution of
  // two readings (+-1 tick each).
  bi::start();
  constexpr std::uint32_t n1 = 1000;
  constexpr std::uint32_t n2 = 1'001'000;
  const std::uint32_t t1 = time_loop(n1);
  const std::uint32_t t2 = time_loop(n2);
  const auto measured = static_cast<std::int64_t>(bi::to_instructions(t2 - t1));
  const std::int64_t expected = 2 * static_cast<std::int64_t>(n2 - n1);
  phalanx::target::Line line;
  line.text("  icount: loop of ").dec(expected).text(" instructions measured as ").dec(measured);
  line.text(" (error ").dec(measured - expected).text(", resolution ").dec(bi::kInstructionsPerTick).text(")").flush();
  ASSERT_TRUE(measured - expected <= 2 * std::int64_t{bi::kInstructionsPerTick});
  ASSERT_TRUE(expected - measured <= 2 * std::int64_t{bi::kInstructionsPerTick});
  // Repeatable: the same region measures the same, up to the phase of the
  // reads against the 40-instruction tick (+-1 tick).
  const std::uint32_t t3 = time_loop(n2);
  ASSERT_TRUE(t3 + 1U >= t2 && t3 <= t2 + 1U);
}

TEST(loop_clock_ticks_at_its_rate) {
  // 1 kHz SysTick on the 25 MHz processor clock: one tick per 25 000 timer
  // counts of the dual timer (same clock).
  bi::start();
  ASSERT_TRUE(phalanx::board::LoopClock::start(1000));
  phalanx::board::LoopClock::wait_next_tick();  // align to a tick edge
  const std::uint32_t t0 = bi::now();
  const std::uint32_t k0 = phalanx::board::LoopClock::ticks();
  for (int i = 0; i < 10; ++i) phalanx::board::LoopClock::wait_next_tick();
  const std::uint32_t dt = bi::now() - t0;
  phalanx::board::LoopClock::stop();
  phalanx::target::Line line;
  line.text("  loop clock: 10 ticks of 1 kHz took ").udec(dt).text(" timer counts (25 000 per ms)").flush();
  ASSERT_EQ(phalanx::board::LoopClock::ticks() - k0, 10U);
  // 10 periods = 250 000 counts, up to a few counts of interrupt latency.
  ASSERT_TRUE(dt >= 250'000U - 5U);
  ASSERT_TRUE(dt <= 250'000U + 5U);
  ASSERT_FALSE(phalanx::board::LoopClock::start(1));  // 25e6 counts: beyond SysTick's 24 bits
}
