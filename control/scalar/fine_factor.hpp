#pragma once
// A constant factor far below 1, held finer than the scalar T can hold it.
//
// Why: a nominal inertia of 2e-3 kg m^2 is 131 raw steps in Q15.16, so two
// nominal inertias can be rounded 0.4 % apart in opposite directions. In the
// FRS base joint the two motors' torques In * qddot must agree for the
// synchronisation f1 = q2 - q3 to hold: a 0.5 % mismatch between In2 and In3
// puts 0.25 % of a step's large flexion acceleration across the move. On the
// identified thumb (In2 1.996e-3 -> 131 steps, +0.15 %; In3 2.021e-3 -> 132,
// -0.34 %) that gave the Q16 build a 0.02 deg larger cross-axis peak on the
// 5 deg steps than the float build (issue 8/9, R4), gone with exact inertias.
//
// For float: x * c. For Fixed<F>: c is kept with 30 fraction bits (|c| < 2)
// and x * c is one 32x32->64 product, rounded once (to nearest, ties away
// from zero, as Fixed's own product) and saturated: the error is 0.5 LSB of
// the result plus |x| * 2^-31 instead of |x| * 2^-(F+1).
#include <cstdint>
#include <limits>
#include <type_traits>

#include "control/fixed/fixed.hpp"

namespace phalanx::control {

template <typename T>
class FineFactor {
  static_assert(std::is_floating_point_v<T>);

 public:
  FineFactor() = default;
  explicit FineFactor(float c) : c_(static_cast<T>(c)) {}
  /// Every factor of magnitude below 2 is held (float: every factor).
  [[nodiscard]] static bool holds(float /*c*/) { return true; }
  [[nodiscard]] T operator()(T x) const { return x * c_; }

 private:
  T c_ = T(0);
};

template <int F>
class FineFactor<fixed::Fixed<F>> {
  using Q = fixed::Fixed<F>;
  static constexpr int kFracBits = 30;  // of the factor: |c| < 2 in an int32

 public:
  FineFactor() = default;
  /// Call with holds(c) true (configure-time; rounds to nearest).
  explicit FineFactor(float c) {
    const float scaled = c * static_cast<float>(std::int64_t{1} << kFracBits);  // exact: a power of two
    raw_ = static_cast<std::int32_t>(scaled + (scaled < 0.0F ? -0.5F : 0.5F));
  }
  [[nodiscard]] static bool holds(float c) { return -2.0F < c && c < 2.0F; }
  [[nodiscard]] Q operator()(Q x) const {
    constexpr std::int64_t half = std::int64_t{1} << (kFracBits - 1);
    const std::int64_t p = std::int64_t{x.raw()} * std::int64_t{raw_};
    // Ties away from zero: (p + half - 1) >> k for p < 0 is -((-p + half) >> k).
    const std::int64_t q = (p + half + (p >> 63)) >> kFracBits;
    constexpr std::int64_t hi = std::numeric_limits<std::int32_t>::max();
    constexpr std::int64_t lo = std::numeric_limits<std::int32_t>::min();
    return Q::from_raw(static_cast<std::int32_t>(q > hi ? hi : (q < lo ? lo : q)));
  }

 private:
  std::int32_t raw_ = 0;
};

}  // namespace phalanx::control
