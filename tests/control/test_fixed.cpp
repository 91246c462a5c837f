// Fixed<F>: arithmetic swept against exact integer references and double,
// saturation at the edges, rounding symmetry, conversions, constexpr.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "control/fixed/fixed.hpp"

namespace {

using phalanx::fixed::Fixed;
using phalanx::fixed::Q16;

using i32 = std::int32_t;
using i64 = std::int64_t;
constexpr i32 kMax = std::numeric_limits<i32>::max();
constexpr i32 kMin = std::numeric_limits<i32>::min();

// ---------------------------------------------------------------------------
// compile-time evidence: everything is constexpr
// ---------------------------------------------------------------------------
static_assert(sizeof(Q16) == 4);
static_assert(std::is_trivially_copyable_v<Q16>);
static_assert(std::is_standard_layout_v<Q16>);
static_assert(!std::is_convertible_v<double, Q16>, "float -> fixed must be explicit");
static_assert(!std::is_convertible_v<int, Q16>, "int -> fixed must be explicit");
static_assert(!std::is_convertible_v<Q16, double>, "fixed -> float must be explicit");
static_assert(!std::is_constructible_v<Q16, bool>, "Q16(flag) is rejected");
static_assert(std::is_constructible_v<Q16, char> && std::is_constructible_v<Q16, unsigned long long>);
static_assert(Q16().raw() == 0);
static_assert(Q16(1).raw() == 65536);
static_assert(Q16(1.5) * Q16(2) == Q16(3));
static_assert(Q16(1) / Q16(4) == Q16(0.25));
static_assert(Q16(-2.5) + Q16(1) == Q16(-1.5));
static_assert(Q16(1) - Q16(3) == Q16(-2));
static_assert(-Q16::lowest() == Q16::max());
static_assert(Q16::max() + Q16::epsilon() == Q16::max());
static_assert(Q16::lowest() - Q16::epsilon() == Q16::lowest());
static_assert(Q16::max() * Q16::max() == Q16::max());
static_assert(Q16(1) / Q16(0) == Q16::max());
static_assert(Q16::from_ratio(1, 3).raw() == 21845);    // 65536/3 = 21845.33
static_assert(Q16::from_ratio(2, 3).raw() == 43691);    // 43690.67
static_assert(Q16::from_ratio(-2, 3).raw() == -43691);  // symmetric
static_assert(mul_add(Q16(2), Q16(3), Q16(-1)) == Q16(5));
static_assert(Q16(0.5) < Q16(1) && Q16(-1) < Q16(0.5) && Q16(2) >= Q16(2));
static_assert(Q16(std::numeric_limits<double>::quiet_NaN()) == Q16());
static_assert(Q16(std::numeric_limits<double>::infinity()) == Q16::max());
static_assert(Q16(1.25).to_double() == 1.25);
static_assert(Fixed<24>(0.5) * Fixed<24>(0.5) == Fixed<24>(0.25));
static_assert(Fixed<8>(100) * Fixed<8>(100) == Fixed<8>(10000));
static_assert(Fixed<30>(1).raw() == (1 << 30));
static_assert(Fixed<1>(0.5).raw() == 1);

// ---------------------------------------------------------------------------
// test inputs: edges plus a deterministic, log-uniform random sample
// ---------------------------------------------------------------------------
struct Rng {
  std::uint64_t s = 0x9e3779b97f4a7c15ULL;
  std::uint64_t next() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return s;
  }
  /// Raw value with a magnitude spread over all 32 bit lengths.
  i32 raw() {
    const std::uint64_t r = next();
    const auto v = static_cast<i32>(static_cast<std::uint32_t>(r));
    const auto sh = static_cast<int>((r >> 32) % 32);
    return v >> sh;
  }
};

template <int F>
std::vector<i32> edge_raws() {
  constexpr i32 one = i32{1} << F;
  std::vector<i32> v = {0,        1,        -1,      2,        -2,       one,      -one,   one - 1,  -one + 1,
                        one + 1,  -one - 1, one / 2, -one / 2, kMax,     kMax - 1, kMin,   kMin + 1, kMax / 2,
                        kMin / 2, 46341,    -46341,  0x10000,  -0x10000, 0x7fff,   -0x8000};
  return v;
}

constexpr int kRandomPairs = 1 << 19;

template <int F, typename Check>
void for_pairs(Check check) {
  const auto edges = edge_raws<F>();
  for (i32 a : edges)
    for (i32 b : edges) check(a, b);
  Rng rng;
  for (int i = 0; i < kRandomPairs; ++i) check(rng.raw(), rng.raw());
}

i32 sat(i64 v) { return v > kMax ? kMax : (v < kMin ? kMin : static_cast<i32>(v)); }

// ---------------------------------------------------------------------------
// + and -: exact (then saturated)
// ---------------------------------------------------------------------------
template <int F>
void sweep_add_sub() {
  using T = Fixed<F>;
  long n = 0;
  for_pairs<F>([&](i32 a, i32 b) {
    const T x = T::from_raw(a), y = T::from_raw(b);
    ASSERT_EQ((x + y).raw(), sat(i64{a} + i64{b})) << a << " + " << b;
    ASSERT_EQ((x - y).raw(), sat(i64{a} - i64{b})) << a << " - " << b;
    // Against double: to_double is exact, the double sum of two such values is exact.
    const double ds = x.to_double() + y.to_double();
    if (ds < T::max().to_double() && ds > T::lowest().to_double()) {
      ASSERT_EQ((x + y).to_double(), ds);
    }
    T z = x;
    z += y;
    ASSERT_EQ(z, x + y);
    z = x;
    z -= y;
    ASSERT_EQ(z, x - y);
    ++n;
  });
  EXPECT_GT(n, kRandomPairs);
}
TEST(FixedAddSub, SweepQ16ExactOrSaturated) { sweep_add_sub<16>(); }
TEST(FixedAddSub, SweepQ24) { sweep_add_sub<24>(); }
TEST(FixedAddSub, SweepQ8) { sweep_add_sub<8>(); }

// ---------------------------------------------------------------------------
// *: error <= 0.5 LSB, ties away from zero, then saturated
// ---------------------------------------------------------------------------
template <int F>
double sweep_mul() {
  using T = Fixed<F>;
  double max_err_lsb = 0;
  for_pairs<F>([&](i32 a, i32 b) {
    const T x = T::from_raw(a), y = T::from_raw(b);
    const i64 p = i64{a} * i64{b};  // exact product, scaled by 2^(2F)
    const i32 r = (x * y).raw();
    // Exact value in LSB: p / 2^F. Rounded reference, ties away from zero.
    const i64 half = i64{1} << (F - 1);
    const i64 ref = p >= 0 ? (p + half) >> F : -((-p + half) >> F);
    if (ref > kMax || ref < kMin) {
      ASSERT_EQ(r, sat(ref)) << a << " * " << b;
      return;
    }
    const i64 diff = i64{r} * (i64{1} << F) - p;  // (result - exact) * 2^F, exact
    const double err = std::fabs(static_cast<double>(diff)) / static_cast<double>(i64{1} << F);
    ASSERT_LE(std::llabs(diff), half) << a << " * " << b;  // <= 0.5 LSB, integer-exact
    if (std::llabs(diff) == half) {
      ASSERT_EQ(r, ref) << "tie must round away from zero";
    }
    // Against double (the double product of the two values, rounded once).
    const double dref = x.to_double() * y.to_double();
    ASSERT_LE(std::fabs((x * y).to_double() - dref),
              0.5 * T::epsilon().to_double() + std::fabs(dref) * std::ldexp(1.0, -52));
    if (err > max_err_lsb) max_err_lsb = err;
  });
  return max_err_lsb;
}
TEST(FixedMul, SweepQ16HalfLsb) {
  const double e = sweep_mul<16>();
  RecordProperty("max_err_lsb", std::to_string(e));
  std::printf("Q16 *: max |err| = %.6f LSB\n", e);
  EXPECT_LE(e, 0.5);
}
TEST(FixedMul, SweepQ24) { EXPECT_LE(sweep_mul<24>(), 0.5); }
TEST(FixedMul, SweepQ8) { EXPECT_LE(sweep_mul<8>(), 0.5); }

// ---------------------------------------------------------------------------
// /: truncation toward zero, error < 1 LSB, then saturated
// ---------------------------------------------------------------------------
template <int F>
double sweep_div() {
  using T = Fixed<F>;
  double max_err_lsb = 0;
  for_pairs<F>([&](i32 a, i32 b) {
    const T x = T::from_raw(a), y = T::from_raw(b);
    const i32 r = (x / y).raw();
    if (b == 0) {
      ASSERT_EQ(r, a > 0 ? kMax : (a < 0 ? kMin : 0));
      return;
    }
    const i64 n = i64{a} * (i64{1} << F);
    const i64 q = n / i64{b};  // truncated exact quotient
    if (q > kMax || q < kMin) {
      ASSERT_EQ(r, sat(q)) << a << " / " << b;
      return;
    }
    ASSERT_EQ(r, q);
    // |r - n/b| < 1  <=>  |r*b - n| < |b|; never away from zero.
    const i64 diff = i64{r} * i64{b} - n;
    ASSERT_LT(std::llabs(diff), std::llabs(i64{b}));
    const double err = static_cast<double>(std::llabs(diff)) / static_cast<double>(std::llabs(i64{b}));
    const double dref = x.to_double() / y.to_double();
    ASSERT_LT(std::fabs((x / y).to_double() - dref), T::epsilon().to_double() + std::fabs(dref) * std::ldexp(1.0, -52));
    ASSERT_LE(std::fabs((x / y).to_double()), std::fabs(dref) * (1 + 1e-15)) << "truncates toward zero";
    if (err > max_err_lsb) max_err_lsb = err;
  });
  return max_err_lsb;
}
TEST(FixedDiv, SweepQ16BelowOneLsb) {
  const double e = sweep_div<16>();
  RecordProperty("max_err_lsb", std::to_string(e));
  std::printf("Q16 /: max |err| = %.6f LSB\n", e);
  EXPECT_LT(e, 1.0);
}
TEST(FixedDiv, SweepQ24) { EXPECT_LT(sweep_div<24>(), 1.0); }
TEST(FixedDiv, SweepQ8) { EXPECT_LT(sweep_div<8>(), 1.0); }

// ---------------------------------------------------------------------------
// mul_add and from_ratio: one rounding, <= 0.5 LSB
// ---------------------------------------------------------------------------
TEST(FixedMulAdd, SingleRoundingSweep) {
  Rng rng;
  for (int i = 0; i < kRandomPairs; ++i) {
    const i32 a = rng.raw(), b = rng.raw(), c = rng.raw();
    const Q16 r = mul_add(Q16::from_raw(a), Q16::from_raw(b), Q16::from_raw(c));
    const i64 exact = i64{a} * i64{b} + i64{c} * 65536;  // scaled by 2^32
    const i64 ref = exact >= 0 ? (exact + 32768) >> 16 : -((-exact + 32768) >> 16);
    ASSERT_EQ(r.raw(), sat(ref)) << a << " " << b << " " << c;
  }
  // Where a*b + c fits, mul_add never differs from (a*b)+c by more than one
  // rounding: with exact c the two agree.
  EXPECT_EQ(mul_add(Q16(1.5), Q16(-2), Q16(0.25)), Q16(1.5) * Q16(-2) + Q16(0.25));
  // An intermediate overflow that the exact result does not have: mul_add
  // returns the exact 30000, the two-step form clips the product first.
  EXPECT_EQ(mul_add(Q16(200), Q16(200), Q16(-10000)), Q16(30000));
  EXPECT_EQ(Q16(200) * Q16(200) + Q16(-10000), Q16::max() - Q16(10000));
}

TEST(FixedFromRatio, MatchesRoundedQuotient) {
  for (i32 num = -300; num <= 300; num += 7) {
    for (i32 den = -97; den <= 97; den += 3) {
      if (den == 0) continue;
      const double exact = static_cast<double>(num) / static_cast<double>(den) * 65536.0;
      const Q16 r = Q16::from_ratio(num, den);
      ASSERT_LE(std::fabs(static_cast<double>(r.raw()) - exact), 0.5) << num << "/" << den;
      ASSERT_EQ(Q16::from_ratio(-num, den), -r);
    }
  }
  EXPECT_EQ(Q16::from_ratio(1, 2), Q16(0.5));
  EXPECT_EQ(Q16::from_ratio(1, 0), Q16::max());
  EXPECT_EQ(Q16::from_ratio(-1, 0), Q16::lowest());
  EXPECT_EQ(Q16::from_ratio(0, 0), Q16());
  EXPECT_EQ(Q16::from_ratio(kMax, 1), Q16::max());
  EXPECT_EQ(Q16::from_ratio(kMin, 1), Q16::lowest());
  EXPECT_EQ(Q16::from_ratio(kMin, -1), Q16::max());
  EXPECT_EQ(Q16::from_ratio(kMin, kMin), Q16(1));
  EXPECT_EQ(Q16::from_ratio(-32768, 1), Q16::lowest());
  EXPECT_EQ(Q16::from_ratio(1, 131072), Q16::epsilon());  // exactly 0.5 LSB: away from zero
  EXPECT_EQ(Q16::from_ratio(-1, 131072), -Q16::epsilon());
}

// ---------------------------------------------------------------------------
// saturation at the edges
// ---------------------------------------------------------------------------
template <int F>
void check_saturation() {
  using T = Fixed<F>;
  const T mx = T::max(), lo = T::lowest(), eps = T::epsilon();
  EXPECT_EQ(mx + eps, mx);
  EXPECT_EQ(lo - eps, lo);
  EXPECT_EQ(mx - lo, mx);
  EXPECT_EQ(lo - mx, lo);
  EXPECT_EQ(lo + lo, lo);
  EXPECT_EQ(mx * mx, mx);
  EXPECT_EQ(lo * lo, mx);
  EXPECT_EQ(mx * lo, lo);
  EXPECT_EQ(lo * T(-1), mx);
  EXPECT_EQ(-lo, mx);
  EXPECT_EQ(-mx, lo + eps);
  EXPECT_EQ(lo / T(-1), mx);
  EXPECT_EQ(mx / eps, mx);
  EXPECT_EQ(lo / eps, lo);
  EXPECT_EQ(mx / -eps, lo);
  EXPECT_EQ(T(1) * mx, mx);
  EXPECT_EQ(T(-1) * lo, mx);
  // Division by zero saturates towards the sign of the dividend; 0/0 = 0.
  EXPECT_EQ(T(3) / T(0), mx);
  EXPECT_EQ(T(-3) / T(0), lo);
  EXPECT_EQ(eps / T(0), mx);
  EXPECT_EQ(T(0) / T(0), T(0));
  T acc = mx;
  acc *= T(2);
  EXPECT_EQ(acc, mx);
  acc /= T(0);
  EXPECT_EQ(acc, mx);
}
TEST(FixedSaturation, Q16Edges) { check_saturation<16>(); }
TEST(FixedSaturation, Q24Edges) { check_saturation<24>(); }
TEST(FixedSaturation, Q8Edges) { check_saturation<8>(); }
TEST(FixedSaturation, Q30AndQ1Edges) {
  check_saturation<30>();
  check_saturation<1>();
}

// ---------------------------------------------------------------------------
// rounding symmetry
// ---------------------------------------------------------------------------
TEST(FixedRounding, ProductAndQuotientAreOdd) {
  for_pairs<16>([](i32 a, i32 b) {
    if (a == kMin || b == kMin) return;  // -lowest saturates: not an odd map there
    const Q16 x = Q16::from_raw(a), y = Q16::from_raw(b);
    ASSERT_EQ(x * y, y * x);
    ASSERT_EQ(x * y, (-x) * (-y));
    const i64 p = i64{a} * i64{b};
    const i64 pr = p >= 0 ? (p + 32768) >> 16 : -((-p + 32768) >> 16);
    const bool mul_saturates = pr > kMax || pr < kMin;
    const i64 q = b == 0 ? 0 : i64{a} * 65536 / i64{b};
    const bool div_saturates = b == 0 || q > kMax || q < kMin;
    if (mul_saturates || div_saturates) {
      // The range is [-2^31, 2^31 - 1] LSB: the clip itself is not odd
      // (-max != lowest), but a clipped result clips on both sides.
      if (mul_saturates) {
        ASSERT_EQ((-x) * y, x * y == Q16::max() ? Q16::lowest() : Q16::max());
      }
      if (b != 0 && div_saturates) {
        ASSERT_EQ((-x) / y, x / y == Q16::max() ? Q16::lowest() : Q16::max());
      }
      if (mul_saturates) return;
    }
    ASSERT_EQ(-(x * y), (-x) * y) << a << " " << b;
    ASSERT_EQ(-(x * y), x * (-y)) << a << " " << b;
    if (!div_saturates) {
      ASSERT_EQ(-(x / y), (-x) / y) << a << " " << b;
      ASSERT_EQ(-(x / y), x / (-y)) << a << " " << b;
    }
  });
}
TEST(FixedRounding, TiesAwayFromZero) {
  const Q16 half_lsb_factor = Q16(0.5);
  EXPECT_EQ((Q16::epsilon() * half_lsb_factor).raw(), 1);  // 0.5 LSB -> 1
  EXPECT_EQ((-Q16::epsilon() * half_lsb_factor).raw(), -1);
  EXPECT_EQ((Q16::from_raw(3) * half_lsb_factor).raw(), 2);  // 1.5 LSB -> 2
  EXPECT_EQ((Q16::from_raw(-3) * half_lsb_factor).raw(), -2);
  EXPECT_EQ((Q16::from_raw(1) * Q16(0.25)).raw(), 0);  // 0.25 LSB -> 0
}

// ---------------------------------------------------------------------------
// conversions
// ---------------------------------------------------------------------------
TEST(FixedConversion, NonFiniteAndHugeFloating) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Q16(nan), Q16());
  EXPECT_EQ(Q16(-nan), Q16());
  EXPECT_EQ(Q16(std::numeric_limits<float>::quiet_NaN()), Q16());
  EXPECT_EQ(Q16(inf), Q16::max());
  EXPECT_EQ(Q16(-inf), Q16::lowest());
  EXPECT_EQ(Q16(std::numeric_limits<float>::infinity()), Q16::max());
  EXPECT_EQ(Q16(-std::numeric_limits<float>::infinity()), Q16::lowest());
  EXPECT_EQ(Q16(1e300), Q16::max());
  EXPECT_EQ(Q16(-1e300), Q16::lowest());
  EXPECT_EQ(Q16(std::numeric_limits<double>::max()), Q16::max());
  EXPECT_EQ(Q16(std::numeric_limits<double>::lowest()), Q16::lowest());
  EXPECT_EQ(Q16(32768.0), Q16::max());
  EXPECT_EQ(Q16(-32768.0), Q16::lowest());
  EXPECT_EQ(Q16(-32769.0), Q16::lowest());
  EXPECT_EQ(Q16(32767.999995), Q16::max());  // rounds to 2^31 LSB, then saturates
  EXPECT_EQ(Q16(32767.999984741211).raw(), kMax);
  EXPECT_EQ(Q16(std::numeric_limits<double>::denorm_min()), Q16());
  EXPECT_EQ(Q16(-std::numeric_limits<double>::denorm_min()), Q16());
  EXPECT_EQ(Q16(-0.0), Q16());
  EXPECT_EQ(Q16(1.0L / 3).raw(), 21845);
  EXPECT_EQ(Q16(1e30L), Q16::max());
}

TEST(FixedConversion, FloatingRoundsToNearestTiesAway) {
  constexpr double lsb = 1.0 / 65536;
  EXPECT_EQ(Q16(0.5 * lsb).raw(), 1);
  EXPECT_EQ(Q16(-0.5 * lsb).raw(), -1);
  EXPECT_EQ(Q16(1.5 * lsb).raw(), 2);
  EXPECT_EQ(Q16(-1.5 * lsb).raw(), -2);
  EXPECT_EQ(Q16(0.49999 * lsb).raw(), 0);
  // The largest double below 0.5: "x + 0.5" rounding would give 1 here.
  EXPECT_EQ(Q16(0.49999999999999994 * lsb).raw(), 0);
  EXPECT_EQ(Q16(-0.49999999999999994 * lsb).raw(), 0);
  // Float inputs between 2^23 and 2^24 LSB: "x + 0.5f" would round to even.
  for (i32 r = (1 << 23) - 5; r < (1 << 23) + 50; ++r) {
    const auto f = static_cast<float>(r) / 65536.0f;  // exact: r < 2^24
    ASSERT_EQ(Q16(f).raw(), r);
    ASSERT_EQ(Q16(-f).raw(), -r);
  }
  EXPECT_EQ(Fixed<8>(0.5f / 256.0f).raw(), 1);
  EXPECT_EQ(Fixed<24>(-1.5 / 16777216.0).raw(), -2);
}

TEST(FixedConversion, RoundTripThroughDoubleAndFloat) {
  Rng rng;
  for (int i = 0; i < kRandomPairs; ++i) {
    const i32 r = rng.raw();
    const Q16 x = Q16::from_raw(r);
    ASSERT_EQ(Q16(x.to_double()).raw(), r);
    ASSERT_EQ(Q16(static_cast<double>(x)).raw(), r);
    ASSERT_EQ(x.to_float(), static_cast<float>(x.to_double()));
    ASSERT_EQ(x.to_double(), static_cast<double>(r) / 65536.0);
    // Float holds 24 bits: the float round trip is exact below 2^24 LSB and
    // within half a float ulp above.
    const Q16 back = Q16(x.to_float());
    if (r > -(1 << 24) && r < (1 << 24)) {
      ASSERT_EQ(back.raw(), r);
    } else {
      ASSERT_LE(std::fabs(back.to_double() - x.to_double()), std::fabs(x.to_double()) * std::ldexp(1.0, -24) + 1e-12);
    }
    const Fixed<24> y = Fixed<24>::from_raw(r);
    ASSERT_EQ(Fixed<24>(y.to_double()).raw(), r);
    const Fixed<8> z = Fixed<8>::from_raw(r);
    ASSERT_EQ(Fixed<8>(z.to_double()).raw(), r);
  }
}

TEST(FixedConversion, IntegersExactOrSaturated) {
  EXPECT_EQ(Q16(0).raw(), 0);
  EXPECT_EQ(Q16(32767).raw(), 32767 * 65536);
  EXPECT_EQ(Q16(-32768).raw(), kMin);
  EXPECT_EQ(Q16(32768), Q16::max());
  EXPECT_EQ(Q16(-32769), Q16::lowest());
  EXPECT_EQ(Q16(std::numeric_limits<i64>::max()), Q16::max());
  EXPECT_EQ(Q16(std::numeric_limits<i64>::min()), Q16::lowest());
  EXPECT_EQ(Q16(std::numeric_limits<std::uint64_t>::max()), Q16::max());
  EXPECT_EQ(Q16(std::numeric_limits<std::uint32_t>::max()), Q16::max());
  EXPECT_EQ(Q16(std::numeric_limits<i32>::min()), Q16::lowest());
  EXPECT_EQ(Q16(32767u).raw(), 32767 * 65536);
  EXPECT_EQ(Q16(32768u), Q16::max());
  EXPECT_EQ(Q16(std::uint8_t{200}).raw(), 200 * 65536);
  EXPECT_EQ(Q16(std::int8_t{-128}).raw(), -128 * 65536);
  EXPECT_EQ(Q16(std::uint16_t{65535}), Q16::max());
  EXPECT_EQ(Q16(short{-300}).raw(), -300 * 65536);
  EXPECT_EQ(Q16('A').raw(), 65 * 65536);
  for (i64 v = -40000; v <= 40000; v += 13) {
    const i64 expect = v > 32767 ? kMax : (v < -32768 ? kMin : v * 65536);
    ASSERT_EQ(Q16(v).raw(), expect) << v;
  }
  EXPECT_EQ(Fixed<8>(8388607).raw(), 8388607 * 256);
  EXPECT_EQ(Fixed<8>(8388608), Fixed<8>::max());
  EXPECT_EQ(Fixed<8>(-8388608), Fixed<8>::lowest());
  EXPECT_EQ(Fixed<24>(127).raw(), 127 << 24);
  EXPECT_EQ(Fixed<24>(128), Fixed<24>::max());
  EXPECT_EQ(Fixed<24>(-128), Fixed<24>::lowest());
  EXPECT_EQ(Fixed<30>(1).raw(), 1 << 30);
  EXPECT_EQ(Fixed<30>(2), Fixed<30>::max());
  EXPECT_EQ(Fixed<30>(-2), Fixed<30>::lowest());
}

TEST(FixedLimits, Values) {
  EXPECT_EQ(Q16::max().raw(), kMax);
  EXPECT_EQ(Q16::lowest().raw(), kMin);
  EXPECT_EQ(Q16::epsilon().raw(), 1);
  EXPECT_DOUBLE_EQ(Q16::max().to_double(), 32768.0 - 1.0 / 65536);
  EXPECT_DOUBLE_EQ(Q16::lowest().to_double(), -32768.0);
  EXPECT_DOUBLE_EQ(Fixed<24>::epsilon().to_double(), std::ldexp(1.0, -24));
  EXPECT_DOUBLE_EQ(Fixed<8>::max().to_double(), 8388608.0 - 1.0 / 256);
}

TEST(FixedCompare, OrderMatchesRaw) {
  Rng rng;
  for (int i = 0; i < 100000; ++i) {
    const i32 a = rng.raw(), b = rng.raw();
    const Q16 x = Q16::from_raw(a), y = Q16::from_raw(b);
    ASSERT_EQ(x < y, a < b);
    ASSERT_EQ(x == y, a == b);
    ASSERT_EQ(x >= y, a >= b);
    ASSERT_EQ(x != y, a != b);
  }
}

}  // namespace
