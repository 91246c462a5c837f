#include "control/pd/pd_controller.hpp"

#include <algorithm>
#include <cmath>

#include "typed_scalar.hpp"

using namespace phalanx::control;
using namespace phalanx::test;

template <class T>
class Pd : public ::testing::Test {};
TYPED_TEST_SUITE(Pd, Scalars, ScalarNames);

TEST(PdConfig, FromBandwidth) {
  const PdConfig c = PdConfig::from_bandwidth(2.0e-3F, 50.0F);
  EXPECT_NEAR(static_cast<double>(c.kp), 5.0, 1e-6);  // In w^2
  EXPECT_NEAR(static_cast<double>(c.kd), 0.2, 1e-7);  // 2 In w
  const PdConfig d{};
  EXPECT_NEAR(static_cast<double>(d.kp), static_cast<double>(c.kp), 1e-6);
  EXPECT_NEAR(static_cast<double>(d.kd), static_cast<double>(c.kd), 1e-7);
  EXPECT_TRUE(c.validate().ok());
}

TEST(PdConfig, Validation) {
  PdConfig c{};
  c.kp = -1.0F;
  EXPECT_EQ(c.validate().field, "kp");
  c = {};
  c.kd = 101.0F;
  EXPECT_EQ(c.validate().field, "kd");
  EXPECT_FALSE(PdConfig::from_bandwidth(-2.0e-3F, 50.0F).validate().ok());
}

TYPED_TEST(Pd, Values) {
  using T = TypeParam;
  PdController<T> pd;
  ASSERT_TRUE(pd.configure(PdConfig{5.0F, 0.2F}).ok());
  const double e = tol<T>(1e-6, 1.5e-4);  // Q16: input rounding (2 x 0.5 LSB) times kp = 5
  EXPECT_NEAR(D(pd.update(S<T>(0.1), S<T>(0.5), S<T>(0.05), S<T>(0.2))), 5.0 * 0.05 + 0.2 * 0.3, e);
  EXPECT_NEAR(D(pd.update(S<T>(-0.1), T(0), S<T>(0.1), S<T>(1.0))), -1.0 - 0.2, e);
  EXPECT_EQ(pd.update(S<T>(0.3), S<T>(0.7), S<T>(0.3), S<T>(0.7)), T(0));
}

TYPED_TEST(Pd, FailedConfigureKeepsGains) {
  using T = TypeParam;
  PdController<T> pd;
  ASSERT_TRUE(pd.configure(PdConfig{2.0F, 0.1F}).ok());
  EXPECT_FALSE(pd.configure(PdConfig{-2.0F, 0.1F}).ok());
  EXPECT_EQ(pd.kp(), S<T>(2.0));
  EXPECT_EQ(pd.kd(), S<T>(0.1));
}

// The rule's promise: In qddot = tau closed with from_bandwidth(In, w) has a
// critically damped double pole: q(t) = 1 - (1 + w t) exp(-w t), no overshoot.
TYPED_TEST(Pd, BandwidthRuleGivesCriticalDamping) {
  using T = TypeParam;
  constexpr double In = 2.0e-3, w = 50.0, dt = 2.0e-5;
  PdController<T> pd;
  ASSERT_TRUE(pd.configure(PdConfig::from_bandwidth(static_cast<float>(In), static_cast<float>(w))).ok());
  double q = 0.0, qd = 0.0, peak = 0.0, worst = 0.0;
  for (int k = 1; k <= 10000; ++k) {  // 0.2 s = 10 time constants
    const double tau = D(pd.update(T(1), T(0), S<T>(q), S<T>(qd)));
    qd += dt * tau / In;
    q += dt * qd;
    const double t = k * dt;
    worst = std::max(worst, std::fabs(q - (1.0 - (1.0 + w * t) * std::exp(-w * t))));
    peak = std::max(peak, q);
  }
  EXPECT_LT(worst, tol<T>(3e-3, 3e-3));
  EXPECT_LT(peak, 1.0 + tol<T>(1e-4, 2e-4));
}
