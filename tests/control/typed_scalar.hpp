#pragma once
// Shared by the typed unit tests of control/: every test runs once with float
// and once with Q15.16, with the same expectations and per-type tolerances.
#include <gtest/gtest.h>

#include <string>
#include <type_traits>

#include "control/fixed/fixed.hpp"

namespace phalanx::test {

using phalanx::fixed::Q16;
using Scalars = ::testing::Types<float, Q16>;

struct ScalarNames {
  template <class T>
  static std::string GetName(int) {
    return std::is_same_v<T, float> ? "float" : "Q16";
  }
};

template <class T>
inline constexpr bool is_float = std::is_same_v<T, float>;

/// double -> T through float (the way a Config value reaches the loop).
template <class T>
T S(double x) {
  return T(static_cast<float>(x));
}
template <class T>
double D(T x) {
  return static_cast<double>(x);
}
/// Tolerance for T: the first for float, the second for Q16.
template <class T>
constexpr double tol(double float_tol, double q16_tol) {
  return is_float<T> ? float_tol : q16_tol;
}

}  // namespace phalanx::test
