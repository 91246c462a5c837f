#pragma once
// Compliance by admittance (thesis eq 3.28/3.29, SPEC §4): the joint
// references are moved away from the measured joint torque,
//   theta_cmd_i = theta_ref_i - clamp(tau_f_i / k_i, +-max_deflection)
// per joint (dist, abd, flex), with tau_f the measured joint torque through a
// first-order low-pass (cut-off w_i, exact ZOH: tau_f += (1 - exp(-w_i ts))
// (tau - tau_f)). In steady state the finger behaves as a spring of stiffness
// k_i about theta_ref_i (if the position loop is stiff).
//
// Virtual damping (issue 9). The deflection x_i = tau_f_i / k_i obeys
// (k_i / w_i) xdot_i + k_i x_i = tau_i: the low-pass IS a spring-damper
// admittance with damping k_i / w_i. With one fixed cut-off the damping
// shrinks with k (50 rad/s: 0.02 N m s/rad at k = 1), and then the outer
// loop through a gripping hand (stiffness k_e) has the gain k_e / |k + j w D|,
// crossing 1 near w = k_e / D: far above the position loop's bandwidth (120
// rad/s), whose lag (plus a period of drive delay) makes it oscillate. The
// measured symptom on the default finger with a 50 N m/rad grip: a limit
// cycle near the Nyquist rate (joint velocity 1 rad/s RMS, the drive
// saturated) that pumps energy into the hand's damper for k <= 10, with or
// without sensor noise or friction compensation. So the cut-off is
//   w_i = min(k_i / damping, torque_cutoff):
// a fixed virtual damping D keeps the crossover against a grip k_e at about
// k_e / D whatever k is, and torque_cutoff stays the noise filter of the
// stiff settings (from k = D x torque_cutoff up nothing changes). Measured
// on the default finger (realistic drive, 0.005 N m torque noise, 50 N m/rad
// grip, k = 0.5 .. 100): D = 0.25 oscillates for k <= 5, 0.35 is marginal
// (the noise-driven motion returns a few mJ to the hand), 0.5 and up are
// passive; the default 0.7 N m s/rad is twice the onset. A stiffer
// environment needs D in proportion (the crossover is k_e / D).
// damping = 0 gives the fixed cut-off of before.
// The price: a soft setting settles in free space with the time constant
// D / k (0.7 s at k = 1), as a real spring-damper of those values would.
//
// Low stiffness amplifies torque-sensor noise into the reference: noise
// sigma_tau gives a position reference noise of sigma_tau / k times the
// filter's noise bandwidth factor sqrt((1 - a) / (1 + a)) ~ sqrt(w_c ts / 2)
// (at 50 rad/s, 1 kHz: 0.16; with the damping, w_i = k / D, the reference
// noise is sigma_tau sqrt(ts / (2 D k))). Report the range that the hand tolerates; the
// parameter range here (0.05 .. 1000 N m/rad) only bounds the arithmetic.
//
// With the admittance disabled the filter still runs (so enabling it does not
// start from a stale torque) and update() returns theta_ref unchanged.
// Fixed point: 1/k <= 20 rad/(N m); the deflection error is about
// |tau| * 2^-17 rad from the rounding of 1/k, plus one LSB. The filter
// coefficient 1 - exp(-w_i ts) must hold within 2 % (alpha_rel_tol): its
// rounding is an error of the same size in the rendered damping D (or the
// noise cut-off), which is chosen with a factor of 2 of margin; it does not
// touch the stiffness k (the static deflection is tau / k whatever the
// coefficient). In Q15.16 that is w_i ts >= 3.8e-4: at 1 kHz k >= 0.27 N m/rad
// at the default damping, at 10 kHz k >= 2.7 (the default 5 fits; float has
// no such bound). A small coefficient also leaves a quantisation dead band of
// 2^-17 / (w_i ts) N m on the filtered torque (0.01 N m at 10 kHz, k = 5),
// which the sensor noise dithers.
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
  float torque_cutoff = 50.0F;    // rad/s, low-pass on the measured torque (the most it may be)
  float damping = 0.7F;           // N m s/rad, virtual damping: cut-off min(k / damping, torque_cutoff)
  float sample_period = 1.0e-3F;  // s; not a parameter in a finger: the finger's sample_period is given at configure
  float max_deflection = 0.35F;   // rad

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"enabled", "", 0.0F, 1.0F, "admittance (compliance) on"}, self.enabled);
    v(ParamMeta{"stiffness_abd", "N m/rad", 0.05F, 1000.0F, "virtual stiffness, abduction"}, self.stiffness_abd);
    v(ParamMeta{"stiffness_flex", "N m/rad", 0.05F, 1000.0F, "virtual stiffness, flexion"}, self.stiffness_flex);
    v(ParamMeta{"stiffness_dist", "N m/rad", 0.05F, 1000.0F, "virtual stiffness, distal joints"}, self.stiffness_dist);
    v(ParamMeta{"torque_cutoff", "rad/s", 0.1F, 1.0e4F, "cut-off of the low-pass on the measured joint torque"},
      self.torque_cutoff);
    v(ParamMeta{"max_deflection", "rad", 0.0F, 1.0F, "largest reference deflection per joint"}, self.max_deflection);
    // (Schema 6: sample_period is no longer in the set, it was the finger's own.)
    v(ParamMeta{"damping", "N m s/rad", 0.0F, 100.0F, "virtual damping per joint (0: the cut-off is torque_cutoff)"},
      self.damping);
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

  /// Relative tolerance of the filter coefficient (see the top of the file).
  static constexpr float alpha_rel_tol = 2.0e-2F;

  /// The cut-off of joint i's filter (rad/s): min(k / damping, torque_cutoff).
  [[nodiscard]] static float cutoff(const AdmittanceConfig& cfg, float stiffness) {
    return cfg.damping > 0.0F ? math::min(stiffness / cfg.damping, cfg.torque_cutoff) : cfg.torque_cutoff;
  }

  /// Coefficients only; the filter state is kept. On failure nothing changes.
  Validation configure(const AdmittanceConfig& cfg) {
    const Validation r = cfg.validate();
    if (!r.ok()) return r;
    const float k[3] = {cfg.stiffness_dist, cfg.stiffness_abd, cfg.stiffness_flex};
    constexpr const char* k_name[3] = {"stiffness_dist", "stiffness_abd", "stiffness_flex"};
    Vec3<T> alpha;
    for (int i = 0; i < 3; ++i) {
      const float wi = cutoff(cfg, k[i]);
      const float a = -std::expm1(-wi * cfg.sample_period);
      if (!detail::representable<T>(a, alpha_rel_tol)) {
        if (wi < cfg.torque_cutoff) {
          return Validation::fail(k_name[i],
                                  "stiffness / damping * sample_period too small for the fixed-point format (raise "
                                  "the stiffness or lower damping)");
        }
        return Validation::fail("torque_cutoff", "torque_cutoff * sample_period too small for the fixed-point format");
      }
      alpha(i) = T(a);
    }
    enabled_ = cfg.enabled;
    alpha_ = alpha;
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
      tau_f_(i) = tau_f_(i) + alpha_(i) * (tau_joint_measured(i) - tau_f_(i));
      if (enabled_) out(i) = theta_ref(i) - math::clamp(T(tau_f_(i) * compliance_(i)), lo, max_deflection_);
    }
    return out;
  }

  [[nodiscard]] const Vec3<T>& filtered_torque() const { return tau_f_; }
  [[nodiscard]] bool enabled() const { return enabled_; }

 private:
  bool enabled_ = false;
  Vec3<T> alpha_ = Vec3<T>::Zero();       // per joint (dist, abd, flex)
  Vec3<T> compliance_ = Vec3<T>::Zero();  // 1/k per joint (dist, abd, flex)
  T max_deflection_ = T(0);
  Vec3<T> tau_f_ = Vec3<T>::Zero();
};

}  // namespace phalanx::control
