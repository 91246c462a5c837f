#pragma once
// Does a finger's parameter set survive the conversion to the scalar T? (issue 9)
//
// The units check their own filter coefficients (observer alpha and k, the
// friction ramp, the admittance filter, the trajectory's reciprocals, at
// detail::coefficient_rel_tol). This checks the rest: every constant that
// FingerController, its FRS loops and its PD loops derive from the set and
// hold in T: the nominal inertias and their reciprocals, the FRS weights and
// gains and 1/w1, the PD gains, kt, 1/kt, the duty limit and the torque limit.
// A value that does not fit is refused with the parameter's name.
//
// Tolerance: these are model values and gains, not filter coefficients. A
// relative error of 1 % in a nominal inertia or a gain is far inside what the
// loop tolerates (the family of plants of issue 9 spans 0.6-1.8 x the nominal
// inertia), so the bound is kModelRelTol = 1 %: in Q15.16 a magnitude of at
// least 50 raw steps (7.6e-4), and at most 32768. The thumb's nominal inertia
// 2e-3 kg m^2 is 131 raw steps (worst-case rounding 0.4 %: it passes here and
// would fail the 0.2 % coefficient tolerance; it is not a filter coefficient).
// The controllers multiply by the inertias through FineFactor (2^-30 steps,
// control/scalar/fine_factor.hpp), so the 0.4 % rounding no longer reaches the
// torques; the bound still guards the reciprocals and the torque DOB's nominal.
// Zero always fits (a zero gain is a switched-off term). For float everything fits.
#include "control/finger/finger_controller_config.hpp"
#include "control/limits/representable.hpp"
#include "control/scalar/math.hpp"

namespace phalanx::control {

inline constexpr float kModelRelTol = 1.0e-2F;

namespace detail {

/// value and, when `with_reciprocal`, 1/value must fit (value != 0 then).
template <typename T>
[[nodiscard]] inline bool fits(float value, bool with_reciprocal) {
  if (!representable<T>(value, kModelRelTol)) return false;
  if (!with_reciprocal) return true;
  return value != 0.0F && representable<T>(1.0F / value, kModelRelTol);
}

}  // namespace detail

/// Pass, or the first parameter (its full name in the parameter file) whose
/// derived constant does not fit T. Call after cfg.validate() passed.
template <typename T>
[[nodiscard]] Validation check_representable(const FingerControllerConfig& cfg) {
  constexpr const char* too_fine = "value or its reciprocal does not fit the fixed-point format (within 1 %)";
  using detail::fits;
  if (!fits<T>(cfg.frs_base.nominal_inertia_2, true)) return Validation::fail("frs_base.nominal_inertia_2", too_fine);
  if (!fits<T>(cfg.frs_base.nominal_inertia_3, true)) return Validation::fail("frs_base.nominal_inertia_3", too_fine);
  if (!fits<T>(cfg.frs_distal.nominal_inertia_1, true)) {
    return Validation::fail("frs_distal.nominal_inertia_1", too_fine);
  }
  struct Named {
    const VirtualPlantConfig& f;
    const char* w1;
    const char* w2;
    const char* k;
  };
  const Named functions[] = {
      {cfg.frs_base.abduction, "frs_base.abduction.w_velocity", "frs_base.abduction.w_position",
       "frs_base.abduction.gain"},
      {cfg.frs_base.flexion, "frs_base.flexion.w_velocity", "frs_base.flexion.w_position", "frs_base.flexion.gain"},
      {cfg.frs_distal.function, "frs_distal.function.w_velocity", "frs_distal.function.w_position",
       "frs_distal.function.gain"},
  };
  for (const Named& n : functions) {
    if (!fits<T>(n.f.w_velocity, true)) return Validation::fail(n.w1, too_fine);
    if (!fits<T>(n.f.w_position, false)) return Validation::fail(n.w2, too_fine);
    if (!fits<T>(n.f.gain, false)) return Validation::fail(n.k, too_fine);
  }
  if (!fits<T>(cfg.pd.base.kp, false)) return Validation::fail("pd.base.kp", too_fine);
  if (!fits<T>(cfg.pd.base.kd, false)) return Validation::fail("pd.base.kd", too_fine);
  if (!fits<T>(cfg.pd.distal.kp, false)) return Validation::fail("pd.distal.kp", too_fine);
  if (!fits<T>(cfg.pd.distal.kd, false)) return Validation::fail("pd.distal.kd", too_fine);
  if (!fits<T>(cfg.actuator.kt, true)) return Validation::fail("actuator.kt", too_fine);
  if (!fits<T>(cfg.actuator.pwm_max, false)) return Validation::fail("actuator.pwm_max", too_fine);
  if (!fits<T>(math::min(cfg.limits.torque_max, cfg.actuator.kt * cfg.actuator.pwm_max), false)) {
    return Validation::fail("limits.torque_max", too_fine);
  }
  return Validation::pass();
}

}  // namespace phalanx::control
