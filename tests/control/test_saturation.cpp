#include "control/limits/saturation.hpp"

#include <cmath>

#include "typed_scalar.hpp"

using namespace phalanx::control;
using namespace phalanx::test;

template <class T>
class Saturation : public ::testing::Test {};
TYPED_TEST_SUITE(Saturation, Scalars, ScalarNames);

template <class T>
T next_up(T x) {
  if constexpr (is_float<T>) {
    return std::nextafter(x, 1.0e9F);
  } else {
    return T::from_raw(x.raw() + 1);
  }
}
template <class T>
T next_down(T x) {
  if constexpr (is_float<T>) {
    return std::nextafter(x, -1.0e9F);
  } else {
    return T::from_raw(x.raw() - 1);
  }
}

TYPED_TEST(Saturation, SymmetricInsideIsUntouched) {
  using T = TypeParam;
  const auto r = saturate(S<T>(0.3), S<T>(1.0));
  EXPECT_EQ(r.value, S<T>(0.3));
  EXPECT_FALSE(r.saturated);
  const auto n = saturate(S<T>(-0.7), S<T>(1.0));
  EXPECT_EQ(n.value, S<T>(-0.7));
  EXPECT_FALSE(n.saturated);
}

TYPED_TEST(Saturation, SymmetricEdges) {
  using T = TypeParam;
  const T lim = S<T>(1.25);
  // On the bound: passes, not reported.
  EXPECT_EQ(saturate(lim, lim).value, lim);
  EXPECT_FALSE(saturate(lim, lim).saturated);
  EXPECT_EQ(saturate(T(-lim), lim).value, T(-lim));
  EXPECT_FALSE(saturate(T(-lim), lim).saturated);
  // One step beyond: limited and reported.
  EXPECT_EQ(saturate(next_up(lim), lim).value, lim);
  EXPECT_TRUE(saturate(next_up(lim), lim).saturated);
  EXPECT_EQ(saturate(next_down(T(-lim)), lim).value, T(-lim));
  EXPECT_TRUE(saturate(next_down(T(-lim)), lim).saturated);
  // One step inside: untouched.
  EXPECT_EQ(saturate(next_down(lim), lim).value, next_down(lim));
  EXPECT_FALSE(saturate(next_down(lim), lim).saturated);
  // Far beyond.
  EXPECT_EQ(saturate(S<T>(1000.0), lim).value, lim);
  EXPECT_EQ(saturate(S<T>(-1000.0), lim).value, T(-lim));
}

TYPED_TEST(Saturation, AsymmetricBounds) {
  using T = TypeParam;
  const T lo = S<T>(-0.5);
  const T hi = S<T>(2.0);
  EXPECT_EQ(saturate(S<T>(-0.6), lo, hi).value, lo);
  EXPECT_TRUE(saturate(S<T>(-0.6), lo, hi).saturated);
  EXPECT_EQ(saturate(S<T>(2.1), lo, hi).value, hi);
  EXPECT_TRUE(saturate(S<T>(2.1), lo, hi).saturated);
  EXPECT_EQ(saturate(lo, lo, hi).value, lo);
  EXPECT_FALSE(saturate(lo, lo, hi).saturated);
  EXPECT_EQ(saturate(hi, lo, hi).value, hi);
  EXPECT_FALSE(saturate(hi, lo, hi).saturated);
  EXPECT_EQ(saturate(S<T>(1.0), lo, hi).value, S<T>(1.0));
  EXPECT_FALSE(saturate(S<T>(1.0), lo, hi).saturated);
}

TYPED_TEST(Saturation, ZeroLimitClampsEverything) {
  using T = TypeParam;
  EXPECT_EQ(saturate(S<T>(0.01), T(0)).value, T(0));
  EXPECT_TRUE(saturate(S<T>(0.01), T(0)).saturated);
  EXPECT_FALSE(saturate(T(0), T(0)).saturated);
}

TEST(SaturationFixed, ExtremesOfTheFormat) {
  const auto r = saturate(Q16::max(), Q16(1));
  EXPECT_EQ(r.value, Q16(1));
  EXPECT_TRUE(r.saturated);
  const auto l = saturate(Q16::lowest(), Q16(1));
  EXPECT_EQ(l.value, Q16(-1));
  EXPECT_TRUE(l.saturated);
}
