#pragma once
// A deterministic instruction counter for the emulated boards.
//
// QEMU run with `-icount shift=0` advances virtual time by exactly 1 ns per
// guest instruction, and the CMSDK dual timer counts that virtual time at
// the 25 MHz system clock. So timer ticks * 40 = instructions, independent
// of the host's speed or load. The resolution is one tick = 40 instructions
// per reading; averaging over N calls makes it 40/N per call.
//
// Without -icount the numbers are wall-clock-ish and meaningless: the
// calibration test (tests/target/test_icount.cpp) checks this counter
// against a loop of known instruction count.
#include <cstdint>

#include "board/qemu_common/mps2.hpp"

namespace phalanx::board::icount {

/// Virtual ns per timer tick = instructions per tick at shift=0.
inline constexpr std::uint32_t kInstructionsPerTick = 1'000'000'000U / mps2::kSysClkHz;

/// Starts dual-timer 1 as a free-running 32-bit down-counter (wraps after
/// 2^32 ticks = 171.8 s of virtual time = 1.7e11 instructions).
inline void start() {
  using namespace mps2;
  reg(kDualTimer1Control) = 0U;
  reg(kDualTimer1Load) = 0xFFFF'FFFFU;
  reg(kDualTimer1Control) = kTimerCtrlSize32 | kTimerCtrlEnable;
}

/// Ticks since start(), counting up; differences are wrap-safe.
[[nodiscard]] inline std::uint32_t now() { return 0xFFFF'FFFFU - mps2::reg(mps2::kDualTimer1Value); }

[[nodiscard]] inline std::uint64_t to_instructions(std::uint32_t ticks) {
  return static_cast<std::uint64_t>(ticks) * kInstructionsPerTick;
}

}  // namespace phalanx::board::icount
