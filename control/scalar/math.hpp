#pragma once
// Scalar-generic math for control/: one call site, float or fixed point.
// control/ code calls math::abs(x), math::clamp(x, lo, hi) ... never std::
// directly, so that a Q-format instantiation compiles from the same source.
#include <cmath>

#include "control/fixed/fixed.hpp"
#include "control/fixed/fixed_math.hpp"

namespace phalanx::math {

inline float abs(float x) { return std::fabs(x); }
inline float sqrt(float x) { return std::sqrt(x); }
inline float exp(float x) { return std::exp(x); }
inline float tanh(float x) { return std::tanh(x); }
/// a * b + c; for Fixed<F> the overload in fixed_math.hpp rounds once.
inline float mul_add(float a, float b, float c) { return a * b + c; }

template <typename T>
constexpr T min(T a, T b) {
  return b < a ? b : a;
}
template <typename T>
constexpr T max(T a, T b) {
  return a < b ? b : a;
}
template <typename T>
constexpr T clamp(T x, T lo, T hi) {
  return x < lo ? lo : (hi < x ? hi : x);
}
/// sign(0) = 0.
template <typename T>
constexpr T sign(T x) {
  return x > T(0) ? T(1) : (x < T(0) ? T(-1) : T(0));
}

}  // namespace phalanx::math
