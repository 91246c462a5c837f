#pragma once
// The closed loop of one run, the one loop that the SPEC §5 experiment
// (host_tools/experiment/closed_loop.cpp) and the closed-loop scenario that
// also runs on the emulated boards (closed_loop_scenario.hpp) share (issue 9
// clean-up). Per period k (t = k dt):
//   before(t)                       e.g. the hand's external torque on the plant
//   reference(t, theta, theta_dot)  the joint reference (dist, abd, flex), rad, rad/s
//   cmd = controller.step(ref, measure(plant))
//   sample(k, t, theta_ref, cmd)    what the run records, BEFORE the plant's step
//                                   (plant.truth() is the state the controller saw)
//   plant.step(cmd.pwm, dt)
// The controller is configured and reset (bumpless, from measure(plant)) by
// the caller; nothing waits for a clock, the periods run back to back.
//
// Target-safe: no heap, no exceptions; the callables are the caller's.
#include <Eigen/Core>

#include "board/sim/finger_plant.hpp"
#include "control/finger/finger_controller.hpp"

namespace phalanx::sim {

/// What the controller reads from the simulated finger, in its scalar.
template <typename T>
[[nodiscard]] control::FingerMeasurement<T> measure(const FingerPlant& plant) {
  const Sensors s = plant.sense();
  const auto to_t = [](const Eigen::Vector3d& v) { return control::Vec3<T>(T(v(0)), T(v(1)), T(v(2))); };
  control::FingerMeasurement<T> m;
  m.q = to_t(s.q);
  m.qdot = to_t(s.qdot);
  m.tau_joint = to_t(s.tau_joint);
  return m;
}

template <typename T, class Before, class Reference, class Sample>
void run_closed_loop(control::FingerController<T>& controller, FingerPlant& plant, long n, double dt, Before&& before,
                     Reference&& reference, Sample&& sample) {
  const auto to_t = [](const Eigen::Vector3d& v) { return control::Vec3<T>(T(v(0)), T(v(1)), T(v(2))); };
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    before(t);
    Eigen::Vector3d theta_ref;
    Eigen::Vector3d theta_ref_dot;
    reference(t, theta_ref, theta_ref_dot);
    control::FingerReference<T> ref;
    ref.theta = to_t(theta_ref);
    ref.theta_dot = to_t(theta_ref_dot);
    const control::FingerCommand<T> cmd = controller.step(ref, measure<T>(plant));
    sample(k, t, theta_ref, cmd);
    plant.step(Eigen::Vector3d(static_cast<double>(cmd.pwm(0)), static_cast<double>(cmd.pwm(1)),
                               static_cast<double>(cmd.pwm(2))),
               dt);
  }
}

}  // namespace phalanx::sim
