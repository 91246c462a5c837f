#pragma once
// Eigen support for phalanx::fixed::Fixed<F>: fixed-size matrices of Q-format
// numbers (Eigen::Matrix<Q16, 3, 1>, <Q16, 2, 2> ...).
//
// What Eigen needs from a custom scalar, and where it is provided:
//  - Eigen::NumTraits<Fixed<F>> (below): real, signed, non-integer, no complex
//    part, no initialisation required (Fixed is trivially copyable, 4 bytes).
//  - Scalar(0), Scalar(1): Fixed's explicit integer constructor.
//  - +, -, *, /, <, == : Fixed's own (saturating) operators.
//  - numext::abs / sqrt / isfinite / isnan / isinf, and std::-style calls in
//    Eigen's internals (`using std::abs; abs(x);`): the functions in
//    namespace phalanx::fixed below, found by argument-dependent lookup.
//  - numext::real / imag / conj / abs2: Eigen's defaults for IsComplex == 0
//    (x, 0, x, x*x); real/imag/conj/abs2 are also provided for ADL callers.
// No packet (SIMD) path exists for Fixed, so Eigen evaluates coefficient-wise.
//
// Every product of Fixed saturates and rounds; a matrix product is a sum of
// rounded products, so each entry of A*B carries at most n/2 LSB of rounding
// (n = inner dimension) plus the error of the inputs. Sums saturate at each
// partial step, so an intermediate overflow clips even if the exact sum fits.
//
// No heap, no exceptions: nothing here allocates; fixed-size Eigen objects
// live on the stack.
#include <Eigen/Core>
#include <type_traits>

#include "control/fixed/fixed.hpp"
#include "control/fixed/fixed_math.hpp"

namespace phalanx::fixed {

template <typename T>
struct is_fixed : std::false_type {};
template <int F>
struct is_fixed<Fixed<F>> : std::true_type {};
template <typename T>
concept FixedPoint = is_fixed<T>::value;

// ADL entry points for Eigen (and for any generic code that writes
// `using std::abs; abs(x);`). They are constrained templates on purpose: an
// unqualified call that sees both these and phalanx::math's overloads picks
// the more specialised phalanx::math one instead of being ambiguous.
template <FixedPoint T>
[[nodiscard]] constexpr T abs(T x) {
  return math::abs(x);
}
template <FixedPoint T>
[[nodiscard]] constexpr T sqrt(T x) {
  return math::sqrt(x);
}
template <FixedPoint T>
[[nodiscard]] constexpr T exp(T x) {
  return math::exp(x);
}
template <FixedPoint T>
[[nodiscard]] constexpr T tanh(T x) {
  return math::tanh(x);
}
template <FixedPoint T>
[[nodiscard]] constexpr T abs2(T x) {
  return x * x;
}
template <FixedPoint T>
[[nodiscard]] constexpr T real(T x) {
  return x;
}
template <FixedPoint T>
[[nodiscard]] constexpr T imag(T) {
  return T{};
}
template <FixedPoint T>
[[nodiscard]] constexpr T conj(T x) {
  return x;
}
// A fixed-point value is always finite: overflow saturates, NaN converts to 0.
template <FixedPoint T>
[[nodiscard]] constexpr bool isfinite(T) {
  return true;
}
template <FixedPoint T>
[[nodiscard]] constexpr bool isnan(T) {
  return false;
}
template <FixedPoint T>
[[nodiscard]] constexpr bool isinf(T) {
  return false;
}

}  // namespace phalanx::fixed

namespace Eigen {

template <int F>
struct NumTraits<phalanx::fixed::Fixed<F>> {
  using Scalar = phalanx::fixed::Fixed<F>;
  using Real = Scalar;
  using NonInteger = Scalar;
  using Literal = Scalar;
  using Nested = Scalar;

  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 0,
    ReadCost = 1,
    AddCost = 2,  // 64-bit add + saturation compare
    MulCost = 4,  // 32x32->64 multiply, rounding, saturation
  };

  /// One LSB, 2^-F.
  static constexpr Real epsilon() { return Scalar::epsilon(); }
  /// Tolerance of isApprox()/isZero() etc.: 16 LSB (Q16: 2.4e-4). Fixed point
  /// has an absolute, not a relative, resolution; a few products of rounded
  /// values accumulate a few LSB.
  static constexpr Real dummy_precision() { return Scalar::from_raw(16); }
  static constexpr Scalar highest() { return Scalar::max(); }
  static constexpr Scalar lowest() { return Scalar::lowest(); }
  /// There is no infinity: saturation stands in for it.
  static constexpr Scalar infinity() { return Scalar::max(); }
  /// There is no NaN: NaN converts to 0.
  static constexpr Scalar quiet_NaN() { return Scalar{}; }
  /// Radix digits of the value, as for the int32 it is built on: 31.
  static constexpr int digits() { return 31; }
  /// Decimal digits representable without change: floor(31 log10 2) = 9
  /// (Eigen uses it as the print precision).
  static constexpr int digits10() { return 9; }
  /// Not a floating type: exponent range degenerates to the fixed scale.
  static constexpr int min_exponent() { return -F; }
  static constexpr int max_exponent() { return 31 - F; }
};

}  // namespace Eigen
