#include "control/friction/friction_models.hpp"

#include <cmath>

#include "typed_scalar.hpp"

using namespace phalanx::control;
using namespace phalanx::test;

template <class T>
class FrictionModels : public ::testing::Test {};
TYPED_TEST_SUITE(FrictionModels, Scalars, ScalarNames);

namespace {
constexpr double b = 0.3, c = 0.4, ts = 0.6, cw = 5.0, vs = 0.5;
double sgn(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }
double stribeck_ref(double v) { return b * v + c * sgn(v) + sgn(v) * (ts - c) * std::exp(-cw * std::fabs(v)); }
double gauss_ref(double v) { return b * v + c * sgn(v) + sgn(v) * (ts - c) * std::exp(-(v / vs) * (v / vs)); }
const double points[] = {-3.0, -0.5, -0.05, -0.001, 0.0, 0.001, 0.05, 0.2, 0.5, 1.0, 3.0};
}  // namespace

TYPED_TEST(FrictionModels, CoulombViscousAtPoints) {
  using T = TypeParam;
  const double e = tol<T>(1e-6, 5e-5);
  for (double v : points) {
    EXPECT_NEAR(D(coulomb(S<T>(v), S<T>(c))), c * sgn(v), e) << v;
    EXPECT_NEAR(D(viscous(S<T>(v), S<T>(b))), b * v, e) << v;
    EXPECT_NEAR(D(coulomb_viscous(S<T>(v), S<T>(b), S<T>(c))), b * v + c * sgn(v), e) << v;
  }
  EXPECT_EQ(coulomb(T(0), S<T>(c)), T(0));
}

TYPED_TEST(FrictionModels, StribeckAtPoints) {
  using T = TypeParam;
  const double e = tol<T>(1e-6, 1e-4);
  for (double v : points) {
    EXPECT_NEAR(D(stribeck(S<T>(v), S<T>(b), S<T>(c), S<T>(ts), S<T>(cw))), stribeck_ref(v), e) << v;
    EXPECT_NEAR(D(stribeck_gaussian(S<T>(v), S<T>(b), S<T>(c), S<T>(ts), S<T>(vs))), gauss_ref(v), e) << v;
  }
  // Hand-computed: v = 0.5 -> 0.15 + 0.4 + 0.2 exp(-2.5) = 0.5664170
  EXPECT_NEAR(D(stribeck(S<T>(0.5), S<T>(b), S<T>(c), S<T>(ts), S<T>(cw))), 0.5664170, e);
  // Gaussian, v = v_s -> 0.15 + 0.4 + 0.2 exp(-1) = 0.6235759
  EXPECT_NEAR(D(stribeck_gaussian(S<T>(0.5), S<T>(b), S<T>(c), S<T>(ts), S<T>(vs))), 0.6235759, e);
}

TYPED_TEST(FrictionModels, StribeckLimits) {
  using T = TypeParam;
  const double e = tol<T>(1e-5, 2e-4);
  // Just above zero the magnitude is the static torque; far away it is b|v| + c.
  EXPECT_NEAR(D(stribeck(S<T>(1e-4), S<T>(b), S<T>(c), S<T>(ts), S<T>(cw))), ts, 1e-3);
  EXPECT_NEAR(D(stribeck(S<T>(-1e-4), S<T>(b), S<T>(c), S<T>(ts), S<T>(cw))), -ts, 1e-3);
  EXPECT_NEAR(D(stribeck(S<T>(10.0), S<T>(b), S<T>(c), S<T>(ts), S<T>(cw))), 3.0 + c, e);
  EXPECT_NEAR(D(stribeck_gaussian(S<T>(-10.0), S<T>(b), S<T>(c), S<T>(ts), S<T>(vs))), -3.0 - c, e);
  EXPECT_EQ(stribeck(T(0), S<T>(b), S<T>(c), S<T>(ts), S<T>(cw)), T(0));
  EXPECT_EQ(stribeck_gaussian(T(0), S<T>(b), S<T>(c), S<T>(ts), S<T>(vs)), T(0));
}

TYPED_TEST(FrictionModels, OddSymmetry) {
  using T = TypeParam;
  for (double v : points) {
    EXPECT_EQ(coulomb_viscous(S<T>(-v), S<T>(b), S<T>(c)), T(-coulomb_viscous(S<T>(v), S<T>(b), S<T>(c))));
    EXPECT_NEAR(D(stribeck(S<T>(-v), S<T>(b), S<T>(c), S<T>(ts), S<T>(cw))),
                -D(stribeck(S<T>(v), S<T>(b), S<T>(c), S<T>(ts), S<T>(cw))), tol<T>(1e-7, 2e-5));
  }
}
