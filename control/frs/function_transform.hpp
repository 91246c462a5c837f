#pragma once
// The base joint's function transform (thesis eq 3.23-3.25, 3.27).
//
// Motors 2 and 3 drive abduction and flexion through a bevel-gear
// differential, theta_abd = (q2 - q3)/2 and theta_flex = (q2 + q3)/2. The
// functionally related systems view controls the two *functions*
//
//   f = T q - 2 theta_ref,   T = [[1, -1], [1, 1]],   f = (f_abd, f_flex)
//
// so that f_flex -> 0 is flexion tracking and f_abd -> 0 is the
// synchronisation requirement (q2 and q3 moving together during flexion).
// Desired function accelerations return to motor space through
// T^-1 = 1/2 [[1, 1], [-1, 1]].
#include "control/finger/finger_types.hpp"
#include "control/fixed/eigen_support.hpp"

namespace phalanx::control {

template <typename T>
struct FunctionTransform {
  /// T = [[1, -1], [1, 1]]
  [[nodiscard]] static Mat2<T> forward() {
    Mat2<T> m;
    m << T(1), T(-1), T(1), T(1);
    return m;
  }
  /// T^-1 = 1/2 [[1, 1], [-1, 1]] (exact in every binary format).
  [[nodiscard]] static Mat2<T> inverse() {
    Mat2<T> m;
    m << T(0.5F), T(0.5F), T(-0.5F), T(0.5F);
    return m;
  }
  /// f = T q - 2 theta_ref, with q = (q2, q3) and theta_ref = (abd, flex).
  [[nodiscard]] static Vec2<T> functions(const Vec2<T>& q, const Vec2<T>& theta_ref) {
    return forward() * q - T(2) * theta_ref;
  }
};

}  // namespace phalanx::control
