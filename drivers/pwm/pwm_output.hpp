#pragma once
// Three-phase PWM output of one BLDC motor, as the firmware's safety sees it.
//
// duty: fraction of the PWM period the high side of a phase is on, 0..1
// (clamped by the implementation to its own limits). disable() is the safe
// state: all six switches off (motor coasts), and it must be callable from
// any context, including the fault path of the highest-priority interrupt.
//
// The per-cycle hot path should use the concrete driver type (templates,
// no virtual call); this interface is for safety and slow paths.
#include <cstdint>

namespace phalanx::drivers {

class PwmOutput {
 public:
  virtual void set_duty(float u, float v, float w) = 0;
  /// Outputs on (after the application decided it is safe to do so).
  virtual void enable() = 0;
  /// Safe state: every gate off. Idempotent.
  virtual void disable() = 0;
  [[nodiscard]] virtual bool enabled() const = 0;

 protected:
  PwmOutput() = default;
  ~PwmOutput() = default;
  PwmOutput(const PwmOutput&) = default;
  PwmOutput& operator=(const PwmOutput&) = default;
};

}  // namespace phalanx::drivers
