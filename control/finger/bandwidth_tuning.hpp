#pragma once
// The tuning rule that makes the PD baseline and the FRS controller
// comparable: both get the same nominal closed loop, a double pole at
// -omega on the nominal plant In qddot = tau.
//
//   PD:   kp = In omega^2, kd = 2 In omega
//         (In s^2 + kd s + kp = In (s + omega)^2)
//   FRS:  w1 = 1, w2 = omega, k = omega
//         (e decays at k, then f at w2/w1: poles -k and -w2/w1)
//         DOB cut-off g = dob_ratio * omega, at most dob_max. The observer
//         must be faster than the loop it supports; on a plant with
//         stiction it also sets the stiffness that decides how far a
//         breakaway slip carries the motor past its target (slip ~
//         2 (tau_s - c) / K with K ~ In (k w2 + g (k + w2))). The ratio
//         12 was measured at omega = 60 (simulated thumb, FRS+FC, 16 runs):
//         the largest steady-state error was 0.065 deg at g = 4 omega,
//         0.031 deg at g = 8 omega and 0.016 deg at g = 12 omega; the
//         residual hunting also decides how well two builds agree (float
//         and Q16 land on different stick points): largest difference
//         0.028 deg at 8 omega, 0.015 deg at 12 omega. dob_max keeps
//         g ts <= 0.8 at 1 kHz, and at the default omega = 120 it is the
//         cap that decides: g = min(12 x 120, 800) = 800 rad/s, about
//         6.7 omega. That the default still meets the steady-state bound
//         there is shown by the experiment's R1, not by the figures above.
//   distal (motor 1): the same rule with its own inertia.
//
// Friction compensation and limits are left as they are in `base`.
#include "control/finger/finger_controller_config.hpp"
#include "control/scalar/math.hpp"

namespace phalanx::control {

struct BandwidthTuning {
  float omega = 120.0F;     // nominal closed-loop bandwidth (rad/s)
  float dob_ratio = 12.0F;  // g / omega
  float dob_max = 800.0F;   // rad/s: g ts <= 0.8 at 1 kHz

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"omega", "rad/s", 1.0F, 500.0F, "nominal closed-loop bandwidth"}, self.omega);
    v(ParamMeta{"dob_ratio", "", 1.0F, 20.0F, "DOB cut-off over bandwidth"}, self.dob_ratio);
    v(ParamMeta{"dob_max", "rad/s", 10.0F, 3000.0F, "largest DOB cut-off"}, self.dob_max);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

/// The function's gains for the bandwidth; what the bandwidth does not set
/// (the position dead band) is kept from `c`.
[[nodiscard]] inline VirtualPlantConfig frs_function_for_bandwidth(const BandwidthTuning& t,
                                                                   VirtualPlantConfig c = {}) {
  c.w_velocity = 1.0F;
  c.w_position = t.omega;
  c.gain = t.omega;
  c.dob_cutoff = math::min(t.dob_ratio * t.omega, t.dob_max);
  return c;
}

[[nodiscard]] inline FingerControllerConfig tune_for_bandwidth(FingerControllerConfig base, const BandwidthTuning& t) {
  const float w = t.omega;
  base.pd.base = PdConfig::from_bandwidth(base.frs_base.nominal_inertia_2, w);
  base.pd.distal = PdConfig::from_bandwidth(base.frs_distal.nominal_inertia_1, w);
  base.frs_base.abduction = frs_function_for_bandwidth(t, base.frs_base.abduction);
  base.frs_base.flexion = frs_function_for_bandwidth(t, base.frs_base.flexion);
  base.frs_distal.function = frs_function_for_bandwidth(t, base.frs_distal.function);
  return base;
}

}  // namespace phalanx::control
