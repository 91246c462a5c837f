#pragma once
// Independent PD per motor (the baseline controller, SPEC §4):
//   tau = kp (q_ref - q) + kd (qdot_ref - qdot)
#include "control/params/param.hpp"
#include "control/scalar/math.hpp"

namespace phalanx::control {

struct PdConfig {
  // Defaults = from_bandwidth(2e-3 kg m^2, 50 rad/s).
  float kp = 5.0F;  // N m/rad
  float kd = 0.2F;  // N m s/rad

  /// Gains that put a critically damped double pole at -omega for the plant
  /// In qddot = tau:  In s^2 + kd s + kp = In (s + omega)^2, i.e.
  ///   kp = In omega^2,  kd = 2 In omega.
  /// (In in kg m^2, omega in rad/s.) Validate the result before use.
  [[nodiscard]] static constexpr PdConfig from_bandwidth(float nominal_inertia, float omega) {
    return PdConfig{nominal_inertia * omega * omega, 2.0F * nominal_inertia * omega};
  }

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"kp", "N m/rad", 0.0F, 1000.0F, "proportional gain"}, self.kp);
    v(ParamMeta{"kd", "N m s/rad", 0.0F, 100.0F, "derivative gain"}, self.kd);
  }

  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

template <typename T>
class PdController {
 public:
  PdController() { (void)configure(PdConfig{}); }

  /// On failure nothing changes.
  Validation configure(const PdConfig& cfg) {
    const Validation r = cfg.validate();
    if (!r.ok()) return r;
    kp_ = T(cfg.kp);
    kd_ = T(cfg.kd);
    return Validation::pass();
  }

  [[nodiscard]] T update(T q_ref, T qdot_ref, T q, T qdot) const { return kp_ * (q_ref - q) + kd_ * (qdot_ref - qdot); }

  [[nodiscard]] T kp() const { return kp_; }
  [[nodiscard]] T kd() const { return kd_; }

 private:
  T kp_ = T(0);
  T kd_ = T(0);
};

}  // namespace phalanx::control
