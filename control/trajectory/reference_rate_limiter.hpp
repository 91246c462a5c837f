#pragma once
// A slew-rate limiter for joint references (issue 9, large moves).
//
// Why: the FRS observers see a reference step as a jump of the auxiliary
// error e = w1 fdot + w2 f, and their update adds K (e[k] - e[k-1]) with
// K = (1 - exp(-g ts)) / ts (control/observer/disturbance_observer.hpp). At
// the default tuning (w2 = 120 rad/s, g = 800 rad/s, K = 551 /s) a flexion
// step of d theta gives f a jump of 2 d theta and the increment is
// K w2 2 d theta = 1.3e5 d theta: 10 deg uses 70 % of Q15.16's +-32768 and
// steps above about 14 deg clip. A teleoperation stream (100-1000 Hz) jumps
// too, by whatever the operator moved since the last sample.
//
// What: each period the limited reference moves towards the requested one by
// at most velocity_max ts per joint. While the requested reference is within
// that reach it is passed through unchanged, with its own velocity and
// acceleration feed-forward (a blended trajectory or a smooth stream is not
// altered); otherwise the output moves at +-velocity_max with that velocity
// as feed-forward and zero acceleration. The worst observer increment is then
// K (w1 2 velocity_max + w2 2 velocity_max ts): at 6.3 rad/s (the joint
// limit's default, ~360 deg/s) 551 x (12.6 + 1.5) = 7.8e3, 24 % of the range,
// whatever the size of the move. The loop's own lag behind the moving
// reference adds to e; at the default tuning the experiment's large-move
// runs measure it (tests/integration/test_large_moves.cpp).
//
// Where: before the controller, by whoever produces references: the
// firmware's run mode after its reference stream (firmware/app/finger_app.hpp,
// "Reference shaping"), and the large-move tests.
// It is not inside FingerController::step, to keep the finger step's M4
// budget (<= 1000 instructions) for the controller proper.
//
// Real-time safe: no heap, no exceptions, bounded work.
#include <type_traits>

#include "control/finger/finger_types.hpp"
#include "control/limits/representable.hpp"
#include "control/params/param.hpp"
#include "control/scalar/math.hpp"

namespace phalanx::control {

inline constexpr float kReachRelTol = 1.0e-2F;
inline constexpr float kMinReachSteps = 20.0F;  // raw steps per period: at most 5 % slow

struct ReferenceRateLimiterConfig {
  float velocity_max = 6.3F;      // rad/s per joint (JointLimitsConfig's default, ~360 deg/s)
  float sample_period = 1.0e-3F;  // s

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"velocity_max", "rad/s", 0.01F, 100.0F, "largest speed of the limited joint reference"},
      self.velocity_max);
    v(ParamMeta{"sample_period", "s", 1.0e-4F, 1.0e-2F, "period of update()"}, self.sample_period);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

template <typename T>
class ReferenceRateLimiter {
 public:
  ReferenceRateLimiter() { (void)configure(ReferenceRateLimiterConfig{}); }

  /// On failure nothing changes.
  Validation configure(const ReferenceRateLimiterConfig& cfg) {
    if (const auto v = cfg.validate(); !v.ok()) return v;
    // The reach per period is a speed limit, not a filter coefficient: it is
    // rounded towards zero, so that the limited reference is never faster
    // than velocity_max (the safety monitor trips at a tolerance above it),
    // and it may be up to one raw step (5 % at kMinReachSteps) slower (a large move takes that much
    // longer; nothing else changes). In Q15.16 that needs at least 20 raw
    // steps per period (0.31 mrad): velocity_max >= 0.31 rad/s at 1 kHz,
    // 3.1 rad/s at 10 kHz (the default 6.3 rad/s there is 41 steps, 0.7 %
    // slow). The velocity feed-forward is held within 1 % (kReachRelTol).
    const float reach = cfg.velocity_max * cfg.sample_period;
    if (!(reach >= kMinReachSteps * resolution()) || !detail::representable<T>(cfg.velocity_max, kReachRelTol)) {
      return Validation::fail(
          "velocity_max", "reach per period too fine for the fixed-point format (under 20 raw steps: over 5 % slow)");
    }
    reach_ = round_towards_zero(reach);
    velocity_max_ = T(cfg.velocity_max);
    return Validation::pass();
  }

  /// Start from here (e.g. the measured joint angles), at rest.
  void reset(const Vec3<T>& theta) { theta_ = theta; }

  /// One period: the limited reference for the requested one.
  [[nodiscard]] FingerReference<T> update(const FingerReference<T>& requested) {
    FingerReference<T> out = requested;
    for (int i = 0; i < 3; ++i) {
      const T d = requested.theta(i) - theta_(i);
      if (reach_ < d) {
        out.theta(i) = theta_(i) + reach_;
        out.theta_dot(i) = velocity_max_;
        out.theta_ddot(i) = T(0);
      } else if (d < T(-reach_)) {
        out.theta(i) = theta_(i) - reach_;
        out.theta_dot(i) = T(-velocity_max_);
        out.theta_ddot(i) = T(0);
      }
    }
    theta_ = out.theta;
    return out;
  }

  [[nodiscard]] const Vec3<T>& position() const { return theta_; }

 private:
  /// The scalar's step (0 for float: any reach fits).
  static float resolution() {
    if constexpr (std::is_floating_point_v<T>) {
      return 0.0F;
    } else {
      return static_cast<float>(T::epsilon());
    }
  }

  /// x in T, never larger in magnitude than x (x >= 0 here).
  static T round_towards_zero(float x) {
    T r = T(x);
    if constexpr (!std::is_floating_point_v<T>) {
      if (static_cast<float>(r) > x) r = r - T::epsilon();
    }
    return r;
  }

  T reach_ = T(0);
  T velocity_max_ = T(0);
  Vec3<T> theta_ = Vec3<T>::Zero();
};

}  // namespace phalanx::control
