#pragma once
// Saturation that reports whether it acted (for anti-windup and telemetry).
//
// A value exactly on a bound passes unchanged and is not reported as
// saturated: only values strictly beyond a bound are limited.
#include "control/scalar/math.hpp"

namespace phalanx::control {

template <typename T>
struct Saturated {
  T value;
  bool saturated;
};

/// Limits x to [lo, hi]. Precondition: lo <= hi (otherwise lo wins).
template <typename T>
[[nodiscard]] constexpr Saturated<T> saturate(T x, T lo, T hi) {
  if (x < lo) return {lo, true};
  if (hi < x) return {hi, true};
  return {x, false};
}

/// Symmetric limit: x to [-limit, limit]. Precondition: limit >= 0.
template <typename T>
[[nodiscard]] constexpr Saturated<T> saturate(T x, T limit) {
  return saturate(x, T(-limit), limit);
}

}  // namespace phalanx::control
