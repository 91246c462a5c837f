#pragma once
// First-order disturbance observer (thesis eq 3.1-3.4, SPEC §3).
//
// Plant:  N sdot = u - d        (N: nominal inertia, or 1 for a virtual plant)
// Torque DOB: s = velocity (rad/s), N = In (kg m^2), u = commanded torque,
// d = disturbance torque (N m). FRS virtual plant (SPEC §4): s = e_i, N = 1,
// u = u_i, d = d_i.
//
// Continuous form, Q(s) = g/(s+g):
//   d_hat = Q (u - N sdot)                    needs the derivative sdot;
//         = Q (u + g N s) - g N s             the same (Q s = g - g Q: the
//                                             derivative is absorbed into the
//                                             proper filter), needs only s.
//
// Discretisation (exact zero-order hold, period ts): the loop applies u[k-1]
// constant over (t[k-1], t[k]) and samples s[k]; then, exactly,
//   N (s[k] - s[k-1]) = ts (u[k-1] - dbar[k-1])       (dbar: mean d over the period)
// With a = exp(-g ts) and the discrete gain  K = N (1 - a) / ts  (-> g N as ts -> 0):
//   y[k]     = a y[k-1] + (1 - a) (u[k-1] + K s[k-1])
//   d_hat[k] = y[k] - K s[k]
// Substituting the plant gives  d_hat[k] = a d_hat[k-1] + (1 - a) dbar[k-1]:
// the ZOH image of Q applied to the disturbance, exactly, whatever u is. For a
// disturbance step at t = 0:  d_hat[k] = (1 - exp(-g k ts)) d.
// Note: taking K = g N literally (the continuous coefficient) gives instead
//   d_hat[k] = a d_hat[k-1] + g ts dbar + (1 - a - g ts) u[k-1],
// a steady-state gain g ts / (1 - a) (+10.3 % at g = 200 rad/s, ts = 1 ms) and
// a feed-through of u: that is why K is N (1 - a) / ts here.
//
// Implementation: with y = d_hat + K s the two lines above are, identically,
//   d_hat[k] = d_hat[k-1] + (1 - a) (u[k-1] - d_hat[k-1]) - K (s[k] - s[k-1]).
// This is the form computed: the state is d_hat itself (bounded by the torque
// range), not y = d_hat + K s, which in Q15.16 would overflow for a virtual
// plant with N = 1 (K ~ 181 /s at 200 rad/s, so |s| > 180 would saturate y).
// K (s[k] - s[k-1]) = (1 - a) N (s[k] - s[k-1]) / ts is the filter's own gain
// times the one-period increment: no separate differentiator, no 1/ts noise
// gain beyond the filter's.
//
// Fixed-point ranges (Q15.16, resolution 1.5e-5): the coefficients (1 - a)
// and K must each be resolved to 0.2 % (configure() refuses otherwise): (1-a)
// >= 0.0038 means g ts >= 0.0038 (g >= 3.8 rad/s at 1 kHz); K >= 0.0038
// means N (1-a)/ts >= 0.0038 (default torque DOB: K = 0.363). Rounding in the
// update is bounded by about 1 LSB / (1 - a) (~ 5.5 LSB = 8e-5 at the
// defaults). The resolution of s enters as K x LSB(s) per step: 5.5e-6 N m for
// the default torque DOB, but 2.8e-3 for a virtual plant with N = 1 at
// 200 rad/s (K = 181): there the estimate carries that much quantisation noise.
// u, d_hat and K (s[k] - s[k-1]) must each stay within +-32768.
#include "control/limits/representable.hpp"
#include "control/params/param.hpp"
#include "control/scalar/math.hpp"

namespace phalanx::control {

struct DisturbanceObserverConfig {
  float cutoff = 200.0F;          // g, rad/s
  float nominal = 2.0e-3F;        // N: kg m^2 for a torque DOB, 1 for a virtual plant
  float sample_period = 1.0e-3F;  // ts, s

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"cutoff", "rad/s", 0.1F, 1.0e4F, "observer cut-off g of Q = g/(s+g)"}, self.cutoff);
    v(ParamMeta{"nominal", "", 1.0e-6F, 100.0F, "nominal inertia N of N sdot = u - d (kg m^2, or 1)"}, self.nominal);
    v(ParamMeta{"sample_period", "s", 1.0e-5F, 0.1F, "period of update()"}, self.sample_period);
  }

  [[nodiscard]] Validation validate() const {
    const Validation r = validate_ranges(*this);
    if (!r.ok()) return r;
    if (!(cutoff * sample_period <= 1.0F)) {
      return Validation::fail("cutoff", "must not exceed 1/sample_period (g ts <= 1)");
    }
    return Validation::pass();
  }
};

template <typename T>
class DisturbanceObserver {
 public:
  DisturbanceObserver() { (void)configure(DisturbanceObserverConfig{}); }

  /// Coefficients only; the state (estimate, last sample) is kept, so a new
  /// cut-off takes effect without a jump. On failure nothing changes.
  Validation configure(const DisturbanceObserverConfig& cfg) {
    const Validation r = cfg.validate();
    if (!r.ok()) return r;
    const float alpha = -std::expm1(-cfg.cutoff * cfg.sample_period);  // 1 - a, accurate for small g ts
    const float k = cfg.nominal * alpha / cfg.sample_period;
    if (!detail::representable<T>(alpha)) {
      return Validation::fail("cutoff", "cutoff * sample_period too small for the fixed-point format");
    }
    if (!detail::representable<T>(k)) {
      return Validation::fail("nominal", "nominal * (1 - exp(-g ts)) / ts out of the fixed-point range");
    }
    alpha_ = T(alpha);
    k_ = T(k);
    return Validation::pass();
  }

  /// Starts from the current sample s_now with estimate d_initial.
  void reset(T s_now, T d_initial = T(0)) {
    s_prev_ = s_now;
    d_hat_ = d_initial;
  }

  /// One period: u_applied_prev is the input applied since the previous call
  /// (after saturation: what the plant really got), s_now the new sample.
  /// Returns the new estimate.
  T update(T u_applied_prev, T s_now) {
    d_hat_ = d_hat_ + alpha_ * (u_applied_prev - d_hat_) - k_ * (s_now - s_prev_);
    s_prev_ = s_now;
    return d_hat_;
  }

  [[nodiscard]] T estimate() const { return d_hat_; }
  /// 1 - exp(-g ts) and N (1 - exp(-g ts)) / ts as used (for tests and telemetry).
  [[nodiscard]] T alpha() const { return alpha_; }
  [[nodiscard]] T gain() const { return k_; }

 private:
  T alpha_ = T(0);
  T k_ = T(0);
  T s_prev_ = T(0);
  T d_hat_ = T(0);
};

}  // namespace phalanx::control
