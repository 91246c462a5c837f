#pragma once
// Finger kinematics: motor <-> joint maps (thesis eq 1.1-1.3) and fingertip
// forward kinematics.
//
// Motor order (q1, q2, q3), joint order (dist, abd, flex), see
// control/finger/finger_types.hpp. With r = motor1_ratio (1 on the thesis hand):
//   theta_dist = r q1,   theta_abd = (q2 - q3)/2,   theta_flex = (q2 + q3)/2
//   q1 = theta_dist / r, q2 = theta_flex + theta_abd, q3 = theta_flex - theta_abd
// J = d theta / d q = [[r,0,0],[0,1/2,-1/2],[0,1/2,1/2]], and by virtual work
// (tau_q . qdot = tau_theta . theta_dot):
//   tau_motor = J^T tau_joint:    tau_q1 = r tau_dist,
//                                 tau_q2 = (tau_abd + tau_flex)/2,
//                                 tau_q3 = (tau_flex - tau_abd)/2
//   tau_joint = J^-T tau_motor:   tau_dist = tau_q1 / r,
//                                 tau_abd = tau_q2 - tau_q3,
//                                 tau_flex = tau_q2 + tau_q3
//
// Two ratios, both parameters, both 1 by default:
//  - motor1_ratio: theta_dist per rad of q1 (output side), eq 1.1;
//  - distal_coupling: theta_DIP / theta_PIP of the tendon-coupled outer joints
//    (the URDF's 1:1 coupling); used by the fingertip kinematics only, where
//    the PIP angle is `dist` and the DIP angle distal_coupling * dist.
//
// Fingertip frame (base frame): origin at the base (MCP) joint centre; x along
// the extended finger; z along the abduction axis, pointing out of the back of
// the hand (dorsal); y = z cross x. Abduction rotates about z (positive turns
// the finger from x towards +y); flexion rotates about the y axis after
// abduction (positive bends towards the palm, -z); the PIP and DIP joints are
// parallel to the flexion axis. With planar reach rho and depth h,
//   rho = L1 cos(fl) + L2 cos(fl + d) + L3 cos(fl + d + c d)
//   h   = L1 sin(fl) + L2 sin(fl + d) + L3 sin(fl + d + c d)
//   p   = (rho cos(abd), rho sin(abd), -h)
#include <cmath>
#include <concepts>

#include "control/finger/finger_types.hpp"
#include "control/params/param.hpp"

namespace phalanx::control {

struct FingerGeometryConfig {
  float proximal = 0.055F;       // m, base (MCP) to PIP
  float medial = 0.025F;         // m, PIP to DIP
  float distal = 0.025F;         // m, DIP to fingertip
  float distal_coupling = 1.0F;  // theta_DIP / theta_PIP
  float motor1_ratio = 1.0F;     // theta_dist / q1

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"proximal", "m", 0.001F, 0.5F, "proximal link length"}, self.proximal);
    v(ParamMeta{"medial", "m", 0.001F, 0.5F, "medial link length"}, self.medial);
    v(ParamMeta{"distal", "m", 0.001F, 0.5F, "distal link length (to the fingertip)"}, self.distal);
    v(ParamMeta{"distal_coupling", "", 0.0F, 2.0F, "DIP angle per PIP angle (tendon coupling)"}, self.distal_coupling);
    v(ParamMeta{"motor1_ratio", "", 0.1F, 10.0F, "distal joint angle per motor-1 angle"}, self.motor1_ratio);
  }

  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

// --- motor <-> joint, ratio 1 (the thesis hand) -----------------------------

template <typename T>
[[nodiscard]] Vec3<T> motor_to_joint(const Vec3<T>& q) {
  const T half = T(0.5F);
  return Vec3<T>(q(0), half * (q(1) - q(2)), half * (q(1) + q(2)));
}

template <typename T>
[[nodiscard]] Vec3<T> joint_to_motor(const Vec3<T>& theta) {
  return Vec3<T>(theta(0), theta(2) + theta(1), theta(2) - theta(1));
}

/// tau_motor = J^T tau_joint.
template <typename T>
[[nodiscard]] Vec3<T> joint_torque_to_motor(const Vec3<T>& tau_joint) {
  const T half = T(0.5F);
  return Vec3<T>(tau_joint(0), half * (tau_joint(1) + tau_joint(2)), half * (tau_joint(2) - tau_joint(1)));
}

/// tau_joint = J^-T tau_motor.
template <typename T>
[[nodiscard]] Vec3<T> motor_torque_to_joint(const Vec3<T>& tau_motor) {
  return Vec3<T>(tau_motor(0), tau_motor(1) - tau_motor(2), tau_motor(1) + tau_motor(2));
}

// --- motor <-> joint with the motor-1 ratio as a parameter --------------------

template <typename T>
class FingerKinematics {
 public:
  FingerKinematics() { (void)configure(FingerGeometryConfig{}); }

  /// On failure nothing changes.
  Validation configure(const FingerGeometryConfig& cfg) {
    const Validation r = cfg.validate();
    if (!r.ok()) return r;
    ratio_ = T(cfg.motor1_ratio);
    inv_ratio_ = T(1.0F / cfg.motor1_ratio);
    return Validation::pass();
  }

  [[nodiscard]] Vec3<T> motor_to_joint(const Vec3<T>& q) const {
    Vec3<T> theta = control::motor_to_joint(q);
    theta(0) = ratio_ * q(0);
    return theta;
  }
  [[nodiscard]] Vec3<T> joint_to_motor(const Vec3<T>& theta) const {
    Vec3<T> q = control::joint_to_motor(theta);
    q(0) = inv_ratio_ * theta(0);
    return q;
  }
  [[nodiscard]] Vec3<T> joint_torque_to_motor(const Vec3<T>& tau_joint) const {
    Vec3<T> tau = control::joint_torque_to_motor(tau_joint);
    tau(0) = ratio_ * tau_joint(0);
    return tau;
  }
  [[nodiscard]] Vec3<T> motor_torque_to_joint(const Vec3<T>& tau_motor) const {
    Vec3<T> tau = control::motor_torque_to_joint(tau_motor);
    tau(0) = inv_ratio_ * tau_motor(0);
    return tau;
  }

  [[nodiscard]] T motor1_ratio() const { return ratio_; }

 private:
  T ratio_ = T(1);
  T inv_ratio_ = T(1);
};

// --- fingertip forward kinematics (floating point; host / glove work) ---------

/// Fingertip position (m) in the base frame (see the file comment) for
/// abduction, flexion and the PIP angle dist (rad).
template <std::floating_point F>
[[nodiscard]] Eigen::Matrix<F, 3, 1> fingertip_position(const FingerGeometryConfig& cfg, F abd, F flex, F dist) {
  const F l1 = static_cast<F>(cfg.proximal);
  const F l2 = static_cast<F>(cfg.medial);
  const F l3 = static_cast<F>(cfg.distal);
  const F a2 = flex + dist;
  const F a3 = a2 + static_cast<F>(cfg.distal_coupling) * dist;
  const F rho = l1 * std::cos(flex) + l2 * std::cos(a2) + l3 * std::cos(a3);
  const F h = l1 * std::sin(flex) + l2 * std::sin(a2) + l3 * std::sin(a3);
  return Eigen::Matrix<F, 3, 1>(rho * std::cos(abd), rho * std::sin(abd), -h);
}

/// d p / d (abd, flex, dist): column j is the derivative by the j-th argument.
template <std::floating_point F>
[[nodiscard]] Eigen::Matrix<F, 3, 3> fingertip_jacobian(const FingerGeometryConfig& cfg, F abd, F flex, F dist) {
  const F l1 = static_cast<F>(cfg.proximal);
  const F l2 = static_cast<F>(cfg.medial);
  const F l3 = static_cast<F>(cfg.distal);
  const F c = static_cast<F>(cfg.distal_coupling);
  const F a2 = flex + dist;
  const F a3 = a2 + c * dist;
  const F rho = l1 * std::cos(flex) + l2 * std::cos(a2) + l3 * std::cos(a3);
  const F h = l1 * std::sin(flex) + l2 * std::sin(a2) + l3 * std::sin(a3);
  // d rho/d flex = -h, d h/d flex = rho; by dist (a2' = 1, a3' = 1 + c):
  const F one_c = F(1) + c;
  const F rho_d = -(l2 * std::sin(a2) + one_c * l3 * std::sin(a3));
  const F h_d = l2 * std::cos(a2) + one_c * l3 * std::cos(a3);
  const F ca = std::cos(abd);
  const F sa = std::sin(abd);
  Eigen::Matrix<F, 3, 3> j;
  j << -rho * sa, -h * ca, rho_d * ca,  //
      rho * ca, -h * sa, rho_d * sa,    //
      F(0), -rho, -h_d;
  return j;
}

}  // namespace phalanx::control
