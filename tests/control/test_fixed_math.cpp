// Integer-only abs/sqrt/exp/tanh of Fixed<F>, swept against <cmath> with the
// error bounds stated in control/fixed/fixed_math.hpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "control/fixed/fixed_math.hpp"
#include "control/scalar/math.hpp"

namespace {

using phalanx::fixed::Fixed;
using phalanx::fixed::Q16;
namespace pm = phalanx::math;

using i32 = std::int32_t;
using i64 = std::int64_t;
constexpr i32 kMax = std::numeric_limits<i32>::max();
constexpr i32 kMin = std::numeric_limits<i32>::min();

// constexpr evaluation
static_assert(pm::abs(Q16(-2.5)) == Q16(2.5));
static_assert(pm::abs(Q16::lowest()) == Q16::max());
static_assert(pm::sqrt(Q16(4)) == Q16(2));
static_assert(pm::sqrt(Q16(2)).raw() == 92682);  // sqrt(2) * 65536 = 92681.9
static_assert(pm::sqrt(Q16(-1)) == Q16(0));
static_assert(pm::exp(Q16(0)) == Q16(1));
static_assert(pm::exp(Q16(1)).raw() == 178145);  // e * 65536 = 178145.32
static_assert(pm::exp(Q16(-1)).raw() == 24109);  // e^-1 * 65536 = 24109.35
static_assert(pm::exp(Q16(11)) == Q16::max());
static_assert(pm::exp(Q16(-20)) == Q16(0));
static_assert(pm::tanh(Q16(0)) == Q16(0));
static_assert(pm::tanh(Q16(1)).raw() == 49912);  // 0.7615942 * 65536 = 49911.83
static_assert(pm::tanh(Q16(-1)).raw() == -49912);
static_assert(pm::tanh(Q16(100)) == Q16(1));
static_assert(pm::exp(Fixed<24>(0)) == Fixed<24>(1));
static_assert(pm::sqrt(Fixed<8>(9)) == Fixed<8>(3));

struct Rng {
  std::uint64_t s = 0x2545f4914f6cdd1dULL;
  std::uint64_t next() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return s;
  }
};

template <int F>
double lsb() {
  return std::ldexp(1.0, -F);
}

/// |result - reference| in LSB, with the reference clipped to the range
/// (saturation is the specified result there).
template <int F>
double err_lsb(Fixed<F> got, double ref) {
  const double scaled = std::ldexp(ref, F);
  const double clipped = std::fmin(std::fmax(scaled, static_cast<double>(kMin)), static_cast<double>(kMax));
  return std::fabs(static_cast<double>(got.raw()) - clipped);
}

// ---------------------------------------------------------------------------
// abs
// ---------------------------------------------------------------------------
TEST(FixedMathAbs, ExactAndSaturating) {
  Rng rng;
  for (int i = 0; i < 200000; ++i) {
    const auto r = static_cast<i32>(static_cast<std::uint32_t>(rng.next()));
    const Q16 a = pm::abs(Q16::from_raw(r));
    if (r == kMin) {
      ASSERT_EQ(a, Q16::max());
    } else {
      ASSERT_EQ(a.raw(), r < 0 ? -r : r);
    }
  }
  EXPECT_EQ(pm::abs(Q16::lowest()), Q16::max());
  EXPECT_EQ(pm::abs(Q16::max()), Q16::max());
  EXPECT_EQ(pm::abs(Q16(0)), Q16(0));
  EXPECT_EQ(pm::abs(Fixed<24>(-1.5)), Fixed<24>(1.5));
}

// ---------------------------------------------------------------------------
// sqrt: correctly rounded, <= 0.5 LSB
// ---------------------------------------------------------------------------
template <int F>
double sweep_sqrt() {
  using T = Fixed<F>;
  double max_err = 0;
  auto check = [&](i32 r) {
    const T s = pm::sqrt(T::from_raw(r));
    if (r <= 0) {
      ASSERT_EQ(s.raw(), 0) << r;
      return;
    }
    // Integer-exact rounding check: (2s-1)^2 <= 4n <= (2s+1)^2, n = r * 2^F.
    const auto n = static_cast<std::uint64_t>(r) << F;
    const auto q = static_cast<std::uint64_t>(s.raw());
    ASSERT_LE((2 * q - 1) * (2 * q - 1), 4 * n) << r;
    ASSERT_GE((2 * q + 1) * (2 * q + 1), 4 * n) << r;
    const double e = err_lsb<F>(s, std::sqrt(T::from_raw(r).to_double()));
    ASSERT_LE(e, 0.5 + 1e-6) << r;
    if (e > max_err) max_err = e;
  };
  for (i32 r = -16; r < 1 << 16; ++r) check(r);                            // every small value
  for (i64 r = 1 << 16; r <= kMax; r += 4093) check(static_cast<i32>(r));  // strided over the range
  for (i64 k = 1; k * k <= kMax; k += 7) {                                 // squares and neighbours
    for (i64 d = -1; d <= 1; ++d) {
      const i64 v = k * k + d;
      if (v > 0 && v <= kMax) check(static_cast<i32>(v));
    }
  }
  check(kMax);
  check(kMin);
  return max_err;
}
TEST(FixedMathSqrt, Q16CorrectlyRounded) {
  const double e = sweep_sqrt<16>();
  std::printf("sqrt Q16: max |err| = %.6f LSB\n", e);
  EXPECT_LE(e, 0.5 + 1e-6);
  EXPECT_EQ(pm::sqrt(Q16(1)), Q16(1));
  EXPECT_EQ(pm::sqrt(Q16(16384)), Q16(128));
  EXPECT_EQ(pm::sqrt(Q16(0.25)), Q16(0.5));
  EXPECT_EQ(pm::sqrt(Q16::lowest()), Q16(0));
  EXPECT_EQ(pm::sqrt(Q16::epsilon()), Q16::from_raw(256));  // sqrt(2^-16) = 2^-8
}
TEST(FixedMathSqrt, OtherFormats) {
  const double e24 = sweep_sqrt<24>(), e8 = sweep_sqrt<8>(), e30 = sweep_sqrt<30>(), e1 = sweep_sqrt<1>();
  std::printf("sqrt Q24 %.6f, Q8 %.6f, Q30 %.6f, Q1 %.6f LSB\n", e24, e8, e30, e1);
  EXPECT_LE(e24, 0.5 + 1e-6);
  EXPECT_LE(e8, 0.5 + 1e-6);
  EXPECT_LE(e30, 0.5 + 1e-6);
  EXPECT_LE(e1, 0.5 + 1e-6);
}

// ---------------------------------------------------------------------------
// exp: <= 0.5 LSB + 2^-34 relative, saturating / flushing at the ends
// ---------------------------------------------------------------------------
template <int F>
double exp_bound_lsb(double ref) {
  return 0.5 + std::ldexp(std::fmin(ref, std::ldexp(1.0, 31 - F)), F - 34) + 1e-6;
}

template <int F>
double sweep_exp() {
  using T = Fixed<F>;
  double max_err = 0;
  i32 prev_out = -1;
  i64 prev_in = std::numeric_limits<i64>::min();
  auto check = [&](i32 r) {
    const T x = T::from_raw(r);
    const T y = pm::exp(x);
    const double ref = std::exp(x.to_double());
    const double e = err_lsb<F>(y, ref);
    ASSERT_LE(e, exp_bound_lsb<F>(ref)) << "x = " << x.to_double();
    ASSERT_GE(y.raw(), 0);
    if (r > prev_in) {  // inputs are visited in increasing order: exp is monotonic
      ASSERT_GE(y.raw(), prev_out) << "x = " << x.to_double();
    }
    prev_in = r;
    prev_out = y.raw();
    if (e > max_err) max_err = e;
  };
  // Dense over the interesting interval [underflow - 1, overflow + 1], then the rest strided.
  const double lo = -(F + 2) * 0.6931471805599453 - 1.0;
  const double hi = (31 - F) * 0.6931471805599453 + 1.0;
  const i64 rlo = std::max<i64>(kMin, static_cast<i64>(std::ldexp(lo, F)));
  const i64 rhi = std::min<i64>(kMax, static_cast<i64>(std::ldexp(hi, F)));
  const i64 step = std::max<i64>(1, (rhi - rlo) / 3000000);
  check(kMin);
  for (i64 r = kMin; r < rlo; r += (rlo - kMin) / 1000 + 1) check(static_cast<i32>(r));
  for (i64 r = rlo; r <= rhi; r += step) check(static_cast<i32>(r));
  for (i64 r = rhi; r < kMax; r += (kMax - rhi) / 1000 + 1) check(static_cast<i32>(r));
  check(kMax);
  // Every raw value around 0 (the tie-sensitive region of the table lookup).
  prev_in = std::numeric_limits<i64>::min();
  prev_out = -1;
  for (i32 r = -5000; r <= 5000; ++r) check(r);
  return max_err;
}
TEST(FixedMathExp, Q16WithinBound) {
  const double e = sweep_exp<16>();
  std::printf("exp Q16: max |err| = %.6f LSB (bound 0.625)\n", e);
  EXPECT_LE(e, 0.625);
  EXPECT_EQ(pm::exp(Q16::max()), Q16::max());
  // ln(32768) * 65536 = 681391.4: the last raw input below it still fits.
  EXPECT_EQ(pm::exp(Q16::from_raw(681391)).raw(), 2147470397);  // 2147470397.39
  EXPECT_EQ(pm::exp(Q16::from_raw(681392)), Q16::max());
  EXPECT_EQ(pm::exp(Q16(10.5)), Q16::max());
  EXPECT_EQ(pm::exp(Q16::lowest()), Q16(0));
  EXPECT_EQ(pm::exp(Q16(-11.8)), Q16(0));          // e^-11.8 = 7.5e-6 < 0.5 LSB
  EXPECT_EQ(pm::exp(Q16(-11.0)), Q16::epsilon());  // 1.1 LSB
  EXPECT_EQ(pm::exp(Q16(0)), Q16(1));
}
TEST(FixedMathExp, OtherFormats) {
  const double e24 = sweep_exp<24>(), e8 = sweep_exp<8>(), e30 = sweep_exp<30>(), e1 = sweep_exp<1>();
  std::printf("exp Q24 %.6f, Q8 %.6f, Q30 %.6f, Q1 %.6f LSB\n", e24, e8, e30, e1);
  EXPECT_LE(e24, 0.625);
  EXPECT_LE(e8, 0.625);
  EXPECT_LE(e30, 0.625);
  EXPECT_LE(e1, 0.625);
}

// ---------------------------------------------------------------------------
// tanh: <= 0.5 LSB + 2^(F-31) LSB, odd, |tanh| <= 1
// ---------------------------------------------------------------------------
template <int F>
double sweep_tanh() {
  using T = Fixed<F>;
  const double bound = 0.5 + std::ldexp(1.0, F - 31) + 1e-6;
  const T one(1);
  double max_err = 0;
  i32 prev_out = kMin;
  auto check = [&](i32 r) {
    const T x = T::from_raw(r);
    const T y = pm::tanh(x);
    const double e = err_lsb<F>(y, std::tanh(x.to_double()));
    ASSERT_LE(e, bound) << "x = " << x.to_double();
    ASSERT_LE(y, one);
    ASSERT_GE(y, -one);
    if (r != kMin) {
      ASSERT_EQ(pm::tanh(-x), -y) << "odd symmetry, x = " << x.to_double();
    }
    ASSERT_GE(y.raw(), prev_out) << "monotonic, x = " << x.to_double();
    prev_out = y.raw();
    if (e > max_err) max_err = e;
  };
  const i64 rlo = std::max<i64>(kMin, i64{-20} << F);
  const i64 rhi = std::min<i64>(kMax, i64{20} << F);
  const i64 step = std::max<i64>(1, (rhi - rlo) / 3000000);
  for (i64 r = kMin; r < rlo; r += (rlo - kMin) / 1000 + 1) check(static_cast<i32>(r));
  for (i64 r = rlo; r <= rhi; r += step) check(static_cast<i32>(r));
  for (i64 r = rhi; r < kMax; r += (kMax - rhi) / 1000 + 1) check(static_cast<i32>(r));
  check(kMax);
  prev_out = kMin;
  for (i32 r = -5000; r <= 5000; ++r) check(r);  // every raw value near 0
  return max_err;
}
TEST(FixedMathTanh, Q16WithinBound) {
  const double e = sweep_tanh<16>();
  std::printf("tanh Q16: max |err| = %.6f LSB (bound %.6f)\n", e, 0.5 + std::ldexp(1.0, 16 - 31));
  EXPECT_LE(e, 0.5 + std::ldexp(1.0, 16 - 31) + 1e-6);
  EXPECT_EQ(pm::tanh(Q16::max()), Q16(1));
  EXPECT_EQ(pm::tanh(Q16::lowest()), Q16(-1));
  EXPECT_EQ(pm::tanh(Q16::epsilon()), Q16::epsilon());  // tanh(x) ~ x for tiny x
  EXPECT_EQ(pm::tanh(-Q16::epsilon()), -Q16::epsilon());
}
TEST(FixedMathTanh, OtherFormats) {
  const double e24 = sweep_tanh<24>(), e8 = sweep_tanh<8>(), e30 = sweep_tanh<30>(), e1 = sweep_tanh<1>();
  std::printf("tanh Q24 %.6f, Q8 %.6f, Q30 %.6f, Q1 %.6f LSB\n", e24, e8, e30, e1);
  EXPECT_LE(e24, 0.5 + std::ldexp(1.0, 24 - 31) + 1e-6);
  EXPECT_LE(e8, 0.5 + std::ldexp(1.0, 8 - 31) + 1e-6);
  EXPECT_LE(e30, 0.5 + std::ldexp(1.0, 30 - 31) + 1e-6);
  EXPECT_LE(e1, 0.5 + std::ldexp(1.0, 1 - 31) + 1e-6);
}

// ---------------------------------------------------------------------------
// the scalar-generic layer: one call site, float or fixed
// ---------------------------------------------------------------------------
template <typename T>
T generic_use(T x) {
  namespace m = phalanx::math;
  return m::clamp(m::tanh(x) + m::sqrt(m::abs(x)) - m::exp(-m::abs(x)), T(-2), T(2)) * m::sign(x);
}
static_assert(pm::mul_add(Q16(2), Q16(3), Q16(1)) == Q16(7));
TEST(FixedMathGeneric, MulAddOverloads) {
  EXPECT_EQ(pm::mul_add(Q16(200), Q16(200), Q16(-10000)), Q16(30000));  // no intermediate clip
  EXPECT_EQ(pm::mul_add(2.0f, 3.0f, 1.0f), 7.0f);
  EXPECT_EQ(pm::mul_add(Fixed<24>(0.5), Fixed<24>(0.5), Fixed<24>(0.25)), Fixed<24>(0.5));
}
TEST(FixedMathGeneric, SameSourceFloatAndFixed) {
  for (int i = -400; i <= 400; ++i) {
    const float xf = static_cast<float>(i) / 50.0f;
    const float rf = generic_use(xf);
    const Q16 rq = generic_use(Q16(xf));
    ASSERT_NEAR(rq.to_double(), static_cast<double>(rf), 1e-4) << xf;
  }
}

}  // namespace
