#pragma once
// What the application needs from a board (the seam; no virtual calls).
//
// An Io type for FingerApp<Scalar, Io> supplies:
//
//   RawSensors<Scalar> sample();           // top-priority interrupt context:
//                                          // read encoders, velocity estimate,
//                                          // torque ADCs, temperatures
//   void write_pwm(const control::Vec3<Scalar>& duty);  // enable the bridges
//                                          // and set the duties (normalised, signed)
//   void disable_outputs();                // the safe state: duties 0, bridges off
//   std::uint32_t now_us();                // free-running microseconds (wraps)
//   void set_loop_period_us(std::uint32_t);// change the loop timer's period
//
// The board calls FingerApp::on_sample() from its top-priority loop
// interrupt and FingerApp::on_control() from a lower-priority one (PendSV on
// the finger board) after each sample; commands and parameter commits come
// from thread mode / the CAN handler through submit() and parameters().
#include <concepts>
#include <cstdint>

#include "control/finger/finger_types.hpp"

namespace phalanx::firmware {

template <typename Scalar>
struct RawSensors {
  control::FingerMeasurement<Scalar> m;                               // q, qdot (motor), tau_joint
  control::Vec3<Scalar> temperature = control::Vec3<Scalar>::Zero();  // motor temperatures, degC
};

template <class Io, typename Scalar>
concept FingerIo = requires(Io& io, const control::Vec3<Scalar>& duty, std::uint32_t us) {
  { io.sample() } -> std::same_as<RawSensors<Scalar>>;
  io.write_pwm(duty);
  io.disable_outputs();
  { io.now_us() } -> std::convertible_to<std::uint32_t>;
  io.set_loop_period_us(us);
};

}  // namespace phalanx::firmware
