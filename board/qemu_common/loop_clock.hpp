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
  /// Installs the hook and SysTick's priority (0x00 highest .. 0xE0 lowest)
  /// without starting the counter (see start_cycles() and pend()).
  static void install(Hook hook, std::uint8_t priority);
  /// Starts counting with the installed hook: one interrupt every `cycles`
  /// clock cycles (2 .. 2^24). Returns false if out of range.
  static bool start_cycles(std::uint32_t cycles);
  /// Sets SysTick pending from software (one tick now, whether or not the
  /// counter runs); the handler has run when this returns (if SysTick's
  /// priority is above the caller's).
  static void pend();
  static void stop();
  /// Ticks since start(); wraps after 2^32.
  [[nodiscard]] static std::uint32_t ticks();
  /// Waits (spinning, see loop_clock.cpp) until the next tick has happened.
  static void wait_next_tick();
};

}  // namespace phalanx::board
