#pragma once
// Static friction laws (thesis eq 2.1-2.4), v = qdot (rad/s), torques in N m.
// All are odd in v and give 0 at v = 0 (sign(0) = 0). They describe friction
// (the plant's loss); the compensator in friction_compensator.hpp is what the
// controller adds. These are models for simulation and identification: the
// bare sign() in them is exactly what a compensator must not use (see there).
#include "control/scalar/math.hpp"

namespace phalanx::control {

/// Coulomb: c sign(v) (eq 2.1).
template <typename T>
[[nodiscard]] constexpr T coulomb(T v, T c) {
  return c * math::sign(v);
}

/// Viscous: b v (eq 2.2).
template <typename T>
[[nodiscard]] constexpr T viscous(T v, T b) {
  return b * v;
}

/// Coulomb + viscous: b v + c sign(v) (eq 2.3): the compensation model.
template <typename T>
[[nodiscard]] constexpr T coulomb_viscous(T v, T b, T c) {
  return viscous(v, b) + coulomb(v, c);
}

/// Stribeck, printed form (eq 2.4):
///   b v + c sign(v) + sign(v) (tau_s - c) exp(-c_w |v|)
/// tau_s: static (breakaway) torque, c_w (s/rad): decay rate of the
/// Stribeck bump. At |v| -> 0+ the magnitude is tau_s, for large |v| it tends
/// to b|v| + c.
template <typename T>
[[nodiscard]] T stribeck(T v, T b, T c, T tau_s, T c_w) {
  const T s = math::sign(v);
  return b * v + c * s + s * (tau_s - c) * math::exp(-(c_w * math::abs(v)));
}

/// Stribeck, Gaussian variant: b v + c sign(v) + sign(v) (tau_s - c) exp(-(v/v_s)^2).
/// v_s (rad/s, > 0) is the Stribeck velocity. This one divides per call: it is
/// a model for simulation, not for the control loop.
template <typename T>
[[nodiscard]] T stribeck_gaussian(T v, T b, T c, T tau_s, T v_s) {
  const T s = math::sign(v);
  const T r = v / v_s;
  return b * v + c * s + s * (tau_s - c) * math::exp(-(r * r));
}

}  // namespace phalanx::control
