#pragma once
// The fixed-rate loop of the plant-in-the-loop images (the finger
// application against the simulated finger on the emulated boards), with
// the finger board's split of contexts (board/finger_g474/board.hpp):
//
//   SysTick, priority 0x00 (highest)  the sample hook (FingerApp::on_sample),
//                                     then PendSV is pended;
//   PendSV,  priority 0xE0 (lowest)   the control hook (FingerApp::on_control),
//                                     its instructions counted with the
//                                     icount timer (board/qemu_common/icount.hpp);
//   thread mode                       the command side (submit) and the
//                                     plant: one loop period of the
//                                     simulation after each control step.
//
// Two ways to clock it (Pacing):
//   back_to_back (default, the scenario tests): thread mode sets SysTick
//     pending by software (ICSR.PENDSTSET) once per period: both handlers run
//     (sample, then control, tail-chained) before trigger() returns, then
//     the plant advances by the period. Simulated time is the loop's period
//     count, not the SysTick counter. Why: waiting for a timed SysTick costs
//     1e6 emulated instructions per ms of spinning (QEMU 7.2 loses every
//     other interrupt when the core sleeps in WFI under -icount sleep=off,
//     see loop_clock.cpp, so the wait cannot be a sleep), i.e. 3 s of
//     spinning per scenario, while the sequence of contexts -- sample in the
//     top-priority interrupt, control below it, commands and plant in
//     thread mode -- is the same either way.
//   timer: SysTick counts at the period (25 MHz processor clock: 25 cycles
//     per us) and thread mode spins until the next control step is done;
//     what the finger board does, at the price of the spin (short runs).
// Either way the period is the application's: PlantIo::set_loop_period_us()
// (called when a LoopConfig is applied) reaches set_period_us().
#include <cstdint>

namespace phalanx::board {

class AppLoop {
 public:
  using Hook = void (*)(void* ctx);
  enum class Pacing : std::uint8_t { back_to_back, timer };

  /// Hooks, priorities, icount timer; nothing runs yet.
  static void install(void* ctx, Hook sample, Hook control, Pacing pacing);
  /// The loop period (from the application's LoopConfig); with Pacing::timer
  /// the SysTick reload follows (started by the first call).
  static void set_period_us(std::uint32_t us);
  /// One period: back_to_back: sample + control now; timer: waits (spinning)
  /// until the next control step has run. Returns after the control step.
  static void run_period();
  static void stop();

  [[nodiscard]] static std::uint32_t samples();
  [[nodiscard]] static std::uint32_t control_steps();
  /// Samples taken while a control step was still pending (an overrun).
  [[nodiscard]] static std::uint32_t overruns();
  [[nodiscard]] static std::uint32_t period_us();
};

}  // namespace phalanx::board
