#pragma once
// The fixed-rate loop clock of the emulated boards: SysTick on the processor
// clock (25 MHz on MPS2), one interrupt per period. The handler only counts
// and calls the installed hook; what runs at that rate is the application's.
#include <cstdint>

namespace phalanx::board {

class LoopClock {
 public:
  using Hook = void (*)();
  /// Starts ticking at rate_hz (the period is rounded to whole clock cycles;
  /// 25 MHz / rate_hz must fit SysTick's 24-bit reload). Returns false if not.
  static bool start(std::uint32_t rate_hz, Hook hook = nullptr);
  static void stop();
  /// Ticks since start(); wraps after 2^32.
  [[nodiscard]] static std::uint32_t ticks();
  /// Waits (spinning, see loop_clock.cpp) until the next tick has happened.
  static void wait_next_tick();
};

}  // namespace phalanx::board
