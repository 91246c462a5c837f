// control/fixed on target: every result computed at run time on the ARM
// core (inputs laundered through volatile so that nothing is folded) must
// equal the same expression evaluated at compile time (constexpr), which is
// what the host tests check against. Both ends use the same source; what
// can differ is the code the target compiler emits for 64-bit products,
// shifts, divisions and float conversions (soft-float on the M3).
#include "control/fixed/fixed.hpp"
#include "control/scalar/math.hpp"
#include "tests/target/harness/ttest.hpp"

using phalanx::fixed::Fixed;
using phalanx::fixed::Q16;

namespace {
// The optimiser cannot see through these: the arithmetic runs on the target.
template <typename T>
T opaque(T v) {
  volatile T tmp = v;
  return tmp;
}
Q16 q(double v) { return Q16::from_raw(opaque(Q16(v).raw())); }
}  // namespace

TEST(fixed_add_sub_match_constexpr) {
  constexpr auto sum = (Q16(1.25) + Q16(-3.5)).raw();
  constexpr auto diff = (Q16(1.25) - Q16(-3.5)).raw();
  ASSERT_EQ((q(1.25) + q(-3.5)).raw(), sum);
  ASSERT_EQ((q(1.25) - q(-3.5)).raw(), diff);
  ASSERT_EQ(sum, Q16(-2.25).raw());
}

TEST(fixed_mul_rounds_like_constexpr) {
  constexpr auto p1 = (Q16(1.5) * Q16(2.0)).raw();
  constexpr auto p2 = (Q16::from_raw(3) * Q16::from_raw(0x8000)).raw();   // 1.5 raw: tie, away from zero
  constexpr auto p3 = (Q16::from_raw(-3) * Q16::from_raw(0x8000)).raw();  // -1.5 raw
  constexpr auto p4 = (Q16(-123.456) * Q16(7.89)).raw();
  ASSERT_EQ((q(1.5) * q(2.0)).raw(), p1);
  ASSERT_EQ((Q16::from_raw(opaque(3)) * Q16::from_raw(opaque(0x8000))).raw(), p2);
  ASSERT_EQ((Q16::from_raw(opaque(-3)) * Q16::from_raw(opaque(0x8000))).raw(), p3);
  ASSERT_EQ((q(-123.456) * q(7.89)).raw(), p4);
  ASSERT_EQ(p2, 2);
  ASSERT_EQ(p3, -2);
}

TEST(fixed_div_truncates_and_saturates_like_constexpr) {
  constexpr auto d1 = (Q16(1.0) / Q16(3.0)).raw();
  constexpr auto d2 = (Q16(-7.25) / Q16(0.5)).raw();
  constexpr auto d_pos0 = (Q16(2.0) / Q16(0.0)).raw();
  constexpr auto d_neg0 = (Q16(-2.0) / Q16(0.0)).raw();
  constexpr auto d_00 = (Q16(0.0) / Q16(0.0)).raw();
  ASSERT_EQ((q(1.0) / q(3.0)).raw(), d1);
  ASSERT_EQ((q(-7.25) / q(0.5)).raw(), d2);
  ASSERT_EQ((q(2.0) / q(0.0)).raw(), d_pos0);
  ASSERT_EQ((q(-2.0) / q(0.0)).raw(), d_neg0);
  ASSERT_EQ((q(0.0) / q(0.0)).raw(), d_00);
  ASSERT_EQ(d_pos0, Q16::max().raw());
}

TEST(fixed_saturates_instead_of_wrapping) {
  constexpr auto add_hi = (Q16::max() + Q16(1)).raw();
  constexpr auto mul_hi = (Q16(30000.0) * Q16(30000.0)).raw();
  constexpr auto mul_lo = (Q16(-30000.0) * Q16(30000.0)).raw();
  constexpr auto neg_lo = (-Q16::lowest()).raw();
  ASSERT_EQ((Q16::from_raw(opaque(Q16::max().raw())) + q(1.0)).raw(), add_hi);
  ASSERT_EQ((q(30000.0) * q(30000.0)).raw(), mul_hi);
  ASSERT_EQ((q(-30000.0) * q(30000.0)).raw(), mul_lo);
  ASSERT_EQ((-Q16::from_raw(opaque(Q16::lowest().raw()))).raw(), neg_lo);
  ASSERT_EQ(mul_hi, Q16::max().raw());
  ASSERT_EQ(mul_lo, Q16::lowest().raw());
}

TEST(fixed_float_conversions_match_constexpr) {
  // float -> Q16 runs through the FPU on the M4 and libgcc's soft-float on the M3.
  constexpr auto from_f = Q16(0.1F).raw();
  constexpr auto from_neg = Q16(-2.71828F).raw();
  constexpr auto from_big = Q16(1.0e6F).raw();
  ASSERT_EQ(Q16(opaque(0.1F)).raw(), from_f);
  ASSERT_EQ(Q16(opaque(-2.71828F)).raw(), from_neg);
  ASSERT_EQ(Q16(opaque(1.0e6F)).raw(), from_big);
  ASSERT_EQ(from_big, Q16::max().raw());
  constexpr float back = Q16(-2.71828).to_float();
  ASSERT_EQ(q(-2.71828).to_float(), back);
  ASSERT_NEAR(q(-2.71828), -2.71828, 1.0 / 65536.0);
}

TEST(fixed_integer_conversion_and_compare) {
  constexpr auto i1 = Q16(-17).raw();
  constexpr auto i_big = Q16(100000).raw();
  ASSERT_EQ(Q16(opaque(-17)).raw(), i1);
  ASSERT_EQ(Q16(opaque(100000)).raw(), i_big);
  ASSERT_TRUE(q(0.5) < q(0.75));
  ASSERT_FALSE(q(-0.5) > q(0.25));
  ASSERT_TRUE(q(1.0) == Q16(1));
}

TEST(fixed_other_formats) {
  using Q24 = Fixed<24>;
  constexpr auto p = (Q24(0.333) * Q24(-1.5)).raw();
  ASSERT_EQ((Q24::from_raw(opaque(Q24(0.333).raw())) * Q24::from_raw(opaque(Q24(-1.5).raw()))).raw(), p);
}

TEST(scalar_math_generic_on_q16) {
  namespace math = phalanx::math;
  constexpr auto c = math::clamp(Q16(5.5), Q16(-1.0), Q16(2.0)).raw();
  constexpr auto s = math::sign(Q16(-0.001)).raw();
  constexpr auto a = math::abs(Q16(-3.25)).raw();
  ASSERT_EQ(math::clamp(q(5.5), q(-1.0), q(2.0)).raw(), c);
  ASSERT_EQ(math::sign(q(-0.001)).raw(), s);
  ASSERT_EQ(math::abs(q(-3.25)).raw(), a);
  ASSERT_NEAR(math::sqrt(q(2.0)), 1.41421356, 2.0 / 65536.0);
}

TEST(scalar_math_float) {
  namespace math = phalanx::math;
  ASSERT_NEAR(math::sqrt(opaque(2.0F)), 1.41421356, 1e-6);
  ASSERT_NEAR(math::tanh(opaque(0.5F)), 0.46211716, 1e-6);
  ASSERT_NEAR(math::exp(opaque(-1.0F)), 0.36787944, 1e-6);
  ASSERT_EQ(math::clamp(opaque(3.0F), -1.0F, 1.0F), 1.0F);
}
