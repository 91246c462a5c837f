#pragma once
// Compliance by admittance (thesis eq 3.28/3.29, SPEC §4): the joint
// references are moved away from the measured joint torque,
//   theta_cmd_i = theta_ref_i - clamp(tau_f_i / k_i, +-max_deflection)
// per joint (dist, abd, flex), with tau_f the measured joint torque through a
// first-order low-pass (cut-off w_c, exact ZOH: tau_f += (1 - exp(-w_c ts))
// (tau - tau_f)). In steady state the finger behaves as a spring of stiffness
// k_i about theta_ref_i (if the position loop is stiff).
//
// Low stiffness amplifies torque-sensor noise into the reference: noise
// sigma_tau gives a position reference noise of sigma_tau / k times the
// filter's noise bandwidth factor sqrt((1 - a) / (1 + a)) ~ sqrt(w_c ts / 2)
// (at 50 rad/s, 1 kHz: 0.16). Report the range that the hand tolerates; the
// parameter range here (0.05 .. 1000 N m/rad) only bounds the arithmetic.
//
// With the admittance disabled the filter still runs (so enabling it does not
// start from a stale torque) and update() returns theta_ref unchanged.
// Fixed point: 1/k <= 20 rad/(N m); the deflection error is about
// |tau| * 2^-17 rad from the rounding of 1/k, plus one LSB.
#include "control/finger/finger_types.hpp"
#include "control/limits/representable.hpp"
#include "control/params/param.hpp"
#include "control/scalar/math.hpp"

namespace phalanx::control {

struct AdmittanceConfig {
  bool enabled = false;
  float stiffness_abd = 5.0F;     // N m/rad
  float stiffness_flex = 5.0F;    // N m/rad
  float stiffness_dist = 5.0F;    // N m/rad
  float torque_cutoff = 50.0F;    // rad/s, low-pass on the measured torque
  float sample_period = 1.0e-3F;  // s
  float max_deflection = 0.35F;   // rad

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"enabled", "", 0.0F, 1.0F, "admittance (compliance) on"}, self.enabled);
    v(ParamMeta{"stiffness_abd", "N m/rad", 0.05F, 1000.0F, "virtual stiffness, abduction"}, self.stiffness_abd);
    v(ParamMeta{"stiffness_flex", "N m/rad", 0.05F, 1000.0F, "virtual stiffness, flexion"}, self.stiffness_flex);
    v(ParamMeta{"stiffness_dist", "N m/rad", 0.05F, 1000.0F, "virtual stiffness, distal joints"}, self.stiffness_dist);
    v(ParamMeta{"torque_cutoff", "rad/s", 0.1F, 1.0e4F, "cut-off of the low-pass on the measured joint torque"},
      self.torque_cutoff);
    v(ParamMeta{"sample_period", "s", 1.0e-5F, 0.1F, "period of update()"}, self.sample_period);
    v(ParamMeta{"max_deflection", "rad", 0.0F, 1.0F, "largest reference deflection per joint"}, self.max_deflection);
  }

  [[nodiscard]] Validation validate() const {
    const Validation r = validate_ranges(*this);
    if (!r.ok()) return r;
    if (!(torque_cutoff * sample_period <= 1.0F)) {
      return Validation::fail("torque_cutoff", "must not exceed 1/sample_period (w_c ts <= 1)");
    }
    return Validation::pass();
  }
};

template <typename T>
class Admittance {
 public:
  Admittance() { (void)configure(AdmittanceConfig{}); }

  /// Coefficients only; the filter state is kept. On failure nothing changes.
  Validation configure(const AdmittanceConfig& cfg) {
    const Validation r = cfg.validate();
    if (!r.ok()) return r;
    const float alpha = -std::expm1(-cfg.torque_cutoff * cfg.sample_period);
    if (!detail::representable<T>(alpha)) {
      return Validation::fail("torque_cutoff", "torque_cutoff * sample_period too small for the fixed-point format");
    }
    enabled_ = cfg.enabled;
    alpha_ = T(alpha);
    compliance_ = Vec3<T>(T(1.0F / cfg.stiffness_dist), T(1.0F / cfg.stiffness_abd), T(1.0F / cfg.stiffness_flex));
    max_deflection_ = T(cfg.max_deflection);
    return Validation::pass();
  }

  /// Filtered torque to zero.
  void reset() { tau_f_ = Vec3<T>::Zero(); }
  /// Filtered torque to the given value (bumpless start from a loaded finger).
  void reset(const Vec3<T>& tau_joint) { tau_f_ = tau_joint; }

  /// One period: the compliant joint reference (dist, abd, flex).
  Vec3<T> update(const Vec3<T>& theta_ref, const Vec3<T>& tau_joint_measured) {
    Vec3<T> out = theta_ref;
    const T lo = -max_deflection_;
    for (int i = 0; i < 3; ++i) {
      tau_f_(i) = tau_f_(i) + alpha_ * (tau_joint_measured(i) - tau_f_(i));
      if (enabled_) out(i) = theta_ref(i) - math::clamp(T(tau_f_(i) * compliance_(i)), lo, max_deflection_);
    }
    return out;
  }

  [[nodiscard]] const Vec3<T>& filtered_torque() const { return tau_f_; }
  [[nodiscard]] bool enabled() const { return enabled_; }

 private:
  bool enabled_ = false;
  T alpha_ = T(0);
  Vec3<T> compliance_ = Vec3<T>::Zero();  // 1/k per joint (dist, abd, flex)
  T max_deflection_ = T(0);
  Vec3<T> tau_f_ = Vec3<T>::Zero();
};

}  // namespace phalanx::control
