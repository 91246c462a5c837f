// The reference rate limiter (issue 9): a far reference is approached at
// velocity_max with that velocity as feed-forward; a reachable one passes
// through with its own feed-forward; bad settings are refused by name.
#include <gtest/gtest.h>

#include "control/trajectory/reference_rate_limiter.hpp"
#include "typed_scalar.hpp"

using namespace phalanx::control;
using namespace phalanx::test;

template <class T>
class RateLimiter : public ::testing::Test {};
TYPED_TEST_SUITE(RateLimiter, Scalars, ScalarNames);

TYPED_TEST(RateLimiter, FarReferenceIsApproachedAtTheLimitThenPassedThrough) {
  using T = TypeParam;
  ReferenceRateLimiter<T> lim;
  ReferenceRateLimiterConfig c;
  c.velocity_max = 2.0F;
  c.sample_period = 1.0e-3F;
  ASSERT_TRUE(lim.configure(c).ok());
  lim.reset(Vec3<T>(S<T>(0.1), S<T>(0.0), S<T>(0.5)));
  FingerReference<T> ref;
  ref.theta = Vec3<T>(S<T>(0.1), S<T>(-0.01), S<T>(0.6));  // abd 10 mrad down, flex 100 mrad up
  FingerReference<T> out;
  int steps = 0;
  for (; steps < 100; ++steps) {
    out = lim.update(ref);
    if (D(out.theta(2)) >= 0.6 - 1e-9) break;
    EXPECT_NEAR(D(out.theta_dot(2)), 2.0, tol<T>(1e-6, 1e-3));
  }
  EXPECT_NEAR(steps, 49, 1);  // 0.1 rad at 2 mrad per period: the 50th update arrives (+-1 for rounding)
  EXPECT_NEAR(D(out.theta(2)), 0.6, tol<T>(1e-6, 1e-3));
  EXPECT_NEAR(D(out.theta(1)), -0.01, tol<T>(1e-6, 1e-4));  // 5 periods at -2 mrad, then there
  EXPECT_NEAR(D(out.theta(0)), 0.1, tol<T>(1e-6, 1e-4));
  // Arrived: the requested reference and its own feed-forward pass unchanged.
  ref.theta(2) = S<T>(0.6005);
  ref.theta_dot(2) = S<T>(0.5);
  ref.theta_ddot(2) = S<T>(3.0);
  out = lim.update(ref);
  EXPECT_EQ(D(out.theta(2)), D(ref.theta(2)));
  EXPECT_EQ(D(out.theta_dot(2)), D(ref.theta_dot(2)));
  EXPECT_EQ(D(out.theta_ddot(2)), D(ref.theta_ddot(2)));
}

TYPED_TEST(RateLimiter, BadSettingsAreRefusedAndChangeNothing) {
  using T = TypeParam;
  ReferenceRateLimiter<T> lim;
  ReferenceRateLimiterConfig c;
  c.velocity_max = 0.0F;
  const Validation v = lim.configure(c);
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.field, "velocity_max");
  c = {};
  c.sample_period = 1.0F;
  EXPECT_EQ(lim.configure(c).field, "sample_period");
  // Still the defaults (6.3 rad/s, 1 ms): one period moves 6.3 mrad.
  lim.reset(Vec3<T>::Zero());
  FingerReference<T> ref;
  ref.theta = Vec3<T>(S<T>(1.0), S<T>(0.0), S<T>(0.0));
  EXPECT_NEAR(D(lim.update(ref).theta(0)), 6.3e-3, tol<T>(1e-7, 2e-5));
}

TEST(RateLimiterQ16, ReachTooFineIsRefused) {
  ReferenceRateLimiter<phalanx::fixed::Q16> lim;
  ReferenceRateLimiterConfig c;
  c.velocity_max = 0.02F;  // 2e-5 rad per period: about 1.3 raw steps
  EXPECT_EQ(lim.configure(c).field, "velocity_max");
  ReferenceRateLimiter<float> f;
  EXPECT_TRUE(f.configure(c).ok());
}

// The reach is rounded towards zero: the limited reference is never faster
// than velocity_max (the safety monitor trips at a tolerance above it), at
// most 5 % slower. At 10 kHz the default 6.3 rad/s is 41.3 raw steps per
// period in Q15.16: accepted (it was refused by a 1 % nearest-rounding rule,
// which would have failed the whole parameter set of a Q16 finger at 10 kHz).
TEST(RateLimiterQ16, ReachIsRoundedTowardsZero) {
  using Q16 = phalanx::fixed::Q16;
  for (const float period : {1.0e-3F, 1.0e-4F}) {
    ReferenceRateLimiter<Q16> lim;
    ReferenceRateLimiterConfig c;
    c.sample_period = period;
    ASSERT_TRUE(lim.configure(c).ok()) << period;
    lim.reset(Vec3<Q16>::Zero());
    FingerReference<Q16> ref;
    ref.theta = Vec3<Q16>(Q16(1.0F), Q16(-1.0F), Q16(0.0F));
    const FingerReference<Q16> out = lim.update(ref);
    const double reach = static_cast<double>(c.velocity_max) * static_cast<double>(period);
    EXPECT_LE(D(out.theta(0)), reach) << period;
    EXPECT_GE(D(out.theta(0)), 0.95 * reach) << period;
    EXPECT_GT(D(out.theta(0)), reach - std::ldexp(1.0, -16)) << period;  // one raw step at most
    EXPECT_EQ(out.theta(1), -out.theta(0));
  }
  // 20 raw steps per period is the finest accepted: 3.0 rad/s at 10 kHz is 19.7.
  ReferenceRateLimiter<Q16> lim;
  ReferenceRateLimiterConfig c;
  c.sample_period = 1.0e-4F;
  c.velocity_max = 3.0F;
  EXPECT_EQ(lim.configure(c).field, "velocity_max");
  c.velocity_max = 3.2F;
  EXPECT_TRUE(lim.configure(c).ok());
}
