#pragma once
// Safety supervision that does not depend on the host: it runs in the
// control step of every cycle, on the sample of that cycle, before any
// output is written.
//
// THE SAFE STATE: every PWM duty 0 and the bridge outputs disabled
// (Io::disable_outputs(); on the finger board the timers' main output enable
// is cleared, so all three motors are unpowered and coast; no active
// braking). Entered in the same control step in which a fault is detected,
// and held while the mode is idle, boot or fault.
//
// Checks, and when they count (the finger is "driving" in run and identify):
//
//   check                                   reason                      when      reaction (from the first
//                                                                                 offending sample)
//   no accepted command for heartbeat_timeout heartbeat_timeout         driving   heartbeat_timeout after the
//                                                                                 cycle that took the last one
//   position beyond range +- plausible_margin sensor_position_range     always    debounce_time
//   torque reading beyond torque_sensor_range sensor_torque_range       always    debounce_time
//   temperature outside the sensor's range    sensor_temperature_range  always    debounce_time
//   motor temperature above temperature_max   over_temperature          always    debounce_time
//   high effort, no motion, torque sensors    sensor_position_stuck     driving   stuck_time
//     not loaded (see below)
//   joint beyond range +- range_tolerance     joint_limit               driving   debounce_time
//   joint velocity above vmax * tolerance     velocity_limit            driving   debounce_time
//   measured torque above tmax * tolerance    torque_limit              driving   debounce_time
//     (the joint torque sensors mapped to the motors, J^T tau_joint, against
//     limits.torque_max: the same per-motor limit the controller clamps to)
//
// (The sensor checks come first, so an implausible reading is reported as a
// sensor fault and not as the limit violation it would also look like.)
// "debounce_time" means: the condition must hold in ceil(debounce_time / ts)
// + 1 consecutive samples; the fault is raised in the control step of the
// last of them, i.e. debounce_cycles periods after the first. All times are
// counted in loop cycles (deterministic), converted at configure().
//
// Stuck position: motor j counts as stuck while |duty_j| (last cycle's) >=
// stuck_effort, its position stays within stuck_motion of where the episode
// began, and the joint torque sensors (mapped to motor j) carry less than
// stuck_load_fraction of the commanded torque kt |duty_j| (a motor pushing
// against an object or a stop loads them; a frozen encoder on a free motor
// does not).
//
// Joint, velocity and torque limits are not checked in idle (outputs are
// off; a person may move the finger by hand), so entering idle never faults
// on them.
#include <array>
#include <cstdint>

#include "control/finger/finger_controller_config.hpp"
#include "control/kinematics/finger_kinematics.hpp"
#include "control/limits/joint_limits.hpp"
#include "control/scalar/math.hpp"
#include "firmware/app/commands.hpp"
#include "firmware/app/finger_params.hpp"
#include "firmware/app/io.hpp"

namespace phalanx::firmware {

/// Seconds to whole loop cycles (at least `min_cycles`), rounded up.
[[nodiscard]] constexpr std::uint32_t cycles_for(float seconds, float period_s, std::uint32_t min_cycles = 0) {
  const float c = seconds / period_s;
  auto n = static_cast<std::uint32_t>(c);
  if (static_cast<float>(n) < c - 1.0e-3F) ++n;  // round up, tolerant of float noise
  return n < min_cycles ? min_cycles : n;
}

template <typename T>
class SafetyMonitor {
 public:
  using Vec3 = control::Vec3<T>;

  /// Not real-time. On failure nothing changes.
  control::Validation configure(const SafetyConfig& s, const control::JointLimitsConfig& lim,
                                const control::ActuatorConfig& act, float period_s) {
    if (const auto v = s.validate(); !v.ok()) return v;
    if (const auto v = lim.validate(); !v.ok()) return v;
    const float lo[3] = {lim.dist_min, lim.abd_min, lim.flex_min};
    const float hi[3] = {lim.dist_max, lim.abd_max, lim.flex_max};
    for (int i = 0; i < 3; ++i) {
      range_lo_(i) = T(lo[i] - s.joint_range_tolerance);
      range_hi_(i) = T(hi[i] + s.joint_range_tolerance);
      plaus_lo_(i) = T(lo[i] - s.position_plausible_margin);
      plaus_hi_(i) = T(hi[i] + s.position_plausible_margin);
    }
    velocity_max_ = T(lim.velocity_max * s.velocity_tolerance);
    torque_max_ = T(lim.torque_max * s.torque_tolerance);
    torque_sensor_max_ = T(s.torque_sensor_range);
    temp_max_ = T(s.temperature_max);
    temp_lo_ = T(s.temperature_sensor_min);
    temp_hi_ = T(s.temperature_sensor_max);
    stuck_effort_ = T(s.stuck_effort);
    stuck_motion_ = T(s.stuck_motion);
    stuck_load_ = T(s.stuck_load_fraction * act.kt);
    heartbeat_cycles_ = cycles_for(s.heartbeat_timeout, period_s, 1);
    debounce_cycles_ = cycles_for(s.debounce_time, period_s, 0);
    stuck_cycles_ = cycles_for(s.stuck_time, period_s, 1);
    reset();
    return control::Validation::pass();
  }

  /// Clears every persistence counter and the heartbeat timer (on entering a mode).
  void reset() {
    since_heartbeat_ = 0;
    for (auto& c : persist_) c = 0;
    for (auto& c : stuck_count_) c = 0;
    stuck_anchor_valid_ = false;
  }

  /// An accepted command arrived in this cycle.
  void heartbeat() { since_heartbeat_ = 0; }

  /// One cycle. `last_duty` is what was written in the previous cycle;
  /// `driving` is true in run and identify. Returns none or the reason.
  [[nodiscard]] FaultReason check(const RawSensors<T>& s, const Vec3& last_duty, bool driving) {
    const Vec3 theta = control::motor_to_joint(s.m.q);
    const Vec3 theta_dot = control::motor_to_joint(s.m.qdot);
    const Vec3& tau = s.m.tau_joint;
    const Vec3 tau_motor = control::joint_torque_to_motor(tau);  // the load's share per motor

    bool pos_implausible = false, tau_implausible = false, temp_implausible = false, too_hot = false;
    bool beyond_range = false, too_fast = false, too_much_torque = false;
    for (int i = 0; i < 3; ++i) {
      pos_implausible = pos_implausible || !inside(theta(i), plaus_lo_(i), plaus_hi_(i));
      tau_implausible = tau_implausible || !inside(tau(i), -torque_sensor_max_, torque_sensor_max_);
      temp_implausible = temp_implausible || !inside(s.temperature(i), temp_lo_, temp_hi_);
      too_hot = too_hot || temp_max_ < s.temperature(i);
      beyond_range = beyond_range || !inside(theta(i), range_lo_(i), range_hi_(i));
      too_fast = too_fast || velocity_max_ < math::abs(theta_dot(i));
      too_much_torque = too_much_torque || torque_max_ < math::abs(tau_motor(i));
    }

    // Persistence counters advance in every cycle (so that the debounce is
    // the same whatever the order of the checks); the first reason in the
    // table order wins.
    FaultReason r = FaultReason::none;
    debounce(kPos, pos_implausible, FaultReason::sensor_position_range, r);
    debounce(kTau, tau_implausible, FaultReason::sensor_torque_range, r);
    debounce(kTemp, temp_implausible, FaultReason::sensor_temperature_range, r);
    debounce(kHot, too_hot, FaultReason::over_temperature, r);
    if (!driving) {
      since_heartbeat_ = 0;
      persist_[kRange] = persist_[kVel] = persist_[kTorque] = 0;
      for (auto& c : stuck_count_) c = 0;
      stuck_anchor_valid_ = false;
      return r;
    }
    if (stuck(s, last_duty) && r == FaultReason::none) r = FaultReason::sensor_position_stuck;
    debounce(kRange, beyond_range, FaultReason::joint_limit, r);
    debounce(kVel, too_fast, FaultReason::velocity_limit, r);
    debounce(kTorque, too_much_torque, FaultReason::torque_limit, r);
    ++since_heartbeat_;
    if (since_heartbeat_ > heartbeat_cycles_ && r == FaultReason::none) r = FaultReason::heartbeat_timeout;
    return r;
  }

  [[nodiscard]] std::uint32_t heartbeat_cycles() const { return heartbeat_cycles_; }
  [[nodiscard]] std::uint32_t debounce_cycles() const { return debounce_cycles_; }
  [[nodiscard]] std::uint32_t stuck_cycles() const { return stuck_cycles_; }
  [[nodiscard]] std::uint32_t cycles_since_heartbeat() const { return since_heartbeat_; }

 private:
  enum : int { kPos = 0, kTau, kTemp, kHot, kRange, kVel, kTorque, kChecks };

  static bool inside(T x, T lo, T hi) { return lo <= x && x <= hi; }  // false for NaN

  void debounce(int k, bool violated, FaultReason reason, FaultReason& r) {
    auto& c = persist_[static_cast<std::size_t>(k)];
    c = violated ? c + 1U : 0U;
    if (c > debounce_cycles_ && r == FaultReason::none) r = reason;
  }

  bool stuck(const RawSensors<T>& s, const Vec3& duty) {
    if (!stuck_anchor_valid_) {
      stuck_anchor_ = s.m.q;
      stuck_anchor_valid_ = true;
    }
    const Vec3 tau_motor = control::joint_torque_to_motor(s.m.tau_joint);
    bool any = false;
    for (int j = 0; j < 3; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      const T effort = math::abs(duty(j));
      const bool pushing = stuck_effort_ <= effort;
      const bool still = math::abs(s.m.q(j) - stuck_anchor_(j)) < stuck_motion_;
      const bool unloaded = math::abs(tau_motor(j)) < stuck_load_ * effort;
      if (pushing && still && unloaded) {
        ++stuck_count_[uj];
      } else {
        stuck_count_[uj] = 0;
        stuck_anchor_(j) = s.m.q(j);
      }
      any = any || stuck_count_[uj] >= stuck_cycles_;
    }
    return any;
  }

  Vec3 range_lo_ = Vec3::Zero(), range_hi_ = Vec3::Zero();
  Vec3 plaus_lo_ = Vec3::Zero(), plaus_hi_ = Vec3::Zero();
  T velocity_max_{}, torque_max_{}, torque_sensor_max_{}, temp_max_{}, temp_lo_{}, temp_hi_{};
  T stuck_effort_{}, stuck_motion_{}, stuck_load_{};
  std::uint32_t heartbeat_cycles_ = 1, debounce_cycles_ = 0, stuck_cycles_ = 1;
  std::uint32_t since_heartbeat_ = 0;
  std::array<std::uint32_t, kChecks> persist_{};
  std::array<std::uint32_t, 3> stuck_count_{};
  Vec3 stuck_anchor_ = Vec3::Zero();
  bool stuck_anchor_valid_ = false;
};

}  // namespace phalanx::firmware
