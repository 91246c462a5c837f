#pragma once
// The per-finger controller's inputs and outputs. Motor order is (q1, q2, q3):
// motor 1 drives the coupled distal joints, motors 2 and 3 the base joint
// through the bevel-gear differential. Joint order is (dist, abd, flex).
// All motor quantities are on the output side of the gears (rad, rad/s, N m).
#include <Eigen/Core>

namespace phalanx::control {

template <typename T>
using Vec2 = Eigen::Matrix<T, 2, 1>;
template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat2 = Eigen::Matrix<T, 2, 2>;

enum class MotorIndex : int { distal = 0, base_a = 1, base_b = 2 };  // q1, q2, q3
enum class JointIndex : int { dist = 0, abd = 1, flex = 2 };

/// What the loop samples every cycle.
template <typename T>
struct FingerMeasurement {
  Vec3<T> q = Vec3<T>::Zero();          // motor positions (rad)
  Vec3<T> qdot = Vec3<T>::Zero();       // motor velocity estimates (rad/s)
  Vec3<T> tau_joint = Vec3<T>::Zero();  // joint torque sensors (dist, abd, flex) (N m)
};

/// Joint-space reference: position, velocity and acceleration (dist, abd, flex).
template <typename T>
struct FingerReference {
  Vec3<T> theta = Vec3<T>::Zero();       // rad
  Vec3<T> theta_dot = Vec3<T>::Zero();   // rad/s
  Vec3<T> theta_ddot = Vec3<T>::Zero();  // rad/s^2
};

/// What one step produces: duty per motor plus what telemetry wants to see.
template <typename T>
struct FingerCommand {
  Vec3<T> pwm = Vec3<T>::Zero();              // normalised duty, [-pwm_max, pwm_max]
  Vec3<T> tau_cmd = Vec3<T>::Zero();          // torque actually commanded after saturation (N m)
  Vec3<T> tau_friction = Vec3<T>::Zero();     // friction-compensation part of it (N m)
  Vec3<T> tau_disturbance = Vec3<T>::Zero();  // disturbance estimate mapped to motor torque (N m)
  bool saturated[3] = {false, false, false};  // output limited this step
};

}  // namespace phalanx::control
