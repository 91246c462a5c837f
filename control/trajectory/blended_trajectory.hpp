#pragma once
// Blended trajectory: trapezoidal velocity profile (thesis Fig 5.9, B.1).
//
// From p0 at t0 to p1 at t0 + T (T = duration), with D = p1 - p0, a
// fraction f of T spent accelerating and the same fraction decelerating.
// In normalised time u = (t - t0) / T in [0, 1] the position is
//   p = p0 + D s(u),
//   s(u) = u^2 / (2 f (1-f))                   0 <= u < f      (constant acceleration)
//        = (u - f/2) / (1 - f)                 f <= u <= 1-f   (cruise)
//        = 1 - (1-u)^2 / (2 f (1-f))           1-f < u <= 1    (constant deceleration)
// s, s' are continuous at u = f and u = 1-f, s(0) = 0, s(1) = 1, s'(0) = s'(1) = 0.
// Peak velocity  v_max = D / ((1 - f) T),  acceleration  a = +-D / (f (1 - f) T^2).
// Before t0 the sample is p0 at rest; from t0 + T on it is exactly p1 at rest.
//
// All reciprocals are formed at configure()/start(): sample() multiplies and
// adds only. Q15.16: the coefficients are at most 1/T <= 100 /s and
// 1/(f(1-f)T) <= 10101 /s within the parameter ranges; the acceleration
// D / (f (1-f) T^2) saturates at +-32768 rad/s^2 (far beyond any real move).
// Keep t relative (Q15.16 time covers +-32768 s at 15 us resolution).
#include "control/limits/representable.hpp"
#include "control/params/param.hpp"
#include "control/scalar/math.hpp"
#include "control/trajectory/trajectory_sample.hpp"

namespace phalanx::control {

struct BlendedTrajectoryConfig {
  float duration = 1.0F;         // s
  float accel_fraction = 0.25F;  // of duration spent accelerating, in (0, 0.5]

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"duration", "s", 0.01F, 60.0F, "time from start to end of the move"}, self.duration);
    v(ParamMeta{"accel_fraction", "", 0.01F, 0.5F, "fraction of the duration spent accelerating (same decelerating)"},
      self.accel_fraction);
  }

  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

template <typename T>
class BlendedTrajectory {
 public:
  BlendedTrajectory() { (void)configure(BlendedTrajectoryConfig{}); }

  /// Applies to the move in progress too (its start and end points are kept).
  /// On failure nothing changes.
  Validation configure(const BlendedTrajectoryConfig& cfg) {
    const Validation r = cfg.validate();
    if (!r.ok()) return r;
    const float f = cfg.accel_fraction;
    const float inv_duration = 1.0F / cfg.duration;
    const float k_acc = 1.0F / (2.0F * f * (1.0F - f));
    const float k_cruise = 1.0F / (1.0F - f);
    const float acc_per_velocity = 2.0F * k_acc * inv_duration;  // 1 / (f (1-f) T)
    if (!detail::representable<T>(inv_duration) || !detail::representable<T>(acc_per_velocity)) {
      return Validation::fail("duration", "out of the fixed-point range");
    }
    duration_ = T(cfg.duration);
    inv_duration_ = T(inv_duration);
    f_ = T(f);
    one_minus_f_ = T(1.0F - f);
    half_f_ = T(0.5F * f);
    k_acc_ = T(k_acc);
    two_k_acc_ = T(2.0F * k_acc);
    k_cruise_ = T(k_cruise);
    acc_per_velocity_ = T(acc_per_velocity);
    rescale();
    return Validation::pass();
  }

  void start(T p0, T p1, T t0) {
    p0_ = p0;
    p1_ = p1;
    t0_ = t0;
    rescale();
  }

  [[nodiscard]] TrajectorySample<T> sample(T t) const {
    const T tau = t - t0_;
    if (!(T(0) < tau)) return TrajectorySample<T>{p0_, T(0), T(0)};
    if (duration_ <= tau) return TrajectorySample<T>{p1_, T(0), T(0)};
    const T u = math::min(T(tau * inv_duration_), T(1));
    if (u < f_) {
      return TrajectorySample<T>{p0_ + d_ * (k_acc_ * u * u), velocity_scale_ * (two_k_acc_ * u), acc_peak_};
    }
    if (u <= one_minus_f_) {
      return TrajectorySample<T>{p0_ + d_ * ((u - half_f_) * k_cruise_), velocity_scale_ * k_cruise_, T(0)};
    }
    const T w = T(1) - u;
    return TrajectorySample<T>{p1_ - d_ * (k_acc_ * w * w), velocity_scale_ * (two_k_acc_ * w), T(-acc_peak_)};
  }

  /// D / ((1 - f) T): the cruise velocity of the current move.
  [[nodiscard]] T peak_velocity() const { return velocity_scale_ * k_cruise_; }
  /// D / (f (1 - f) T^2): the magnitude-signed acceleration of the current move.
  [[nodiscard]] T peak_acceleration() const { return acc_peak_; }

 private:
  void rescale() {
    d_ = p1_ - p0_;
    velocity_scale_ = d_ * inv_duration_;
    acc_peak_ = velocity_scale_ * acc_per_velocity_;
  }

  // configuration
  T duration_ = T(1);
  T inv_duration_ = T(1);
  T f_ = T(0);
  T one_minus_f_ = T(1);
  T half_f_ = T(0);
  T k_acc_ = T(0);
  T two_k_acc_ = T(0);
  T k_cruise_ = T(0);
  T acc_per_velocity_ = T(0);
  // current move
  T p0_ = T(0);
  T p1_ = T(0);
  T t0_ = T(0);
  T d_ = T(0);
  T velocity_scale_ = T(0);
  T acc_peak_ = T(0);
};

}  // namespace phalanx::control
