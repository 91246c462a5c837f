#include "control/trajectory/blended_trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "typed_scalar.hpp"

using namespace phalanx::control;
using namespace phalanx::test;

namespace {
constexpr double dur = 0.5, f = 0.25, p0d = 0.1, dp = 0.0872665 /* 5 deg */, t0d = 0.2;
constexpr double vmax = dp / ((1.0 - f) * dur);            // 0.2327 rad/s
constexpr double amax = dp / (f * (1.0 - f) * dur * dur);  // 1.862 rad/s^2
}  // namespace

template <class T>
class Blended : public ::testing::Test {
 protected:
  static BlendedTrajectory<T> make(double p0 = p0d, double p1 = p0d + dp) {
    BlendedTrajectory<T> b;
    BlendedTrajectoryConfig c{};
    c.duration = static_cast<float>(dur);
    c.accel_fraction = static_cast<float>(f);
    EXPECT_TRUE(b.configure(c).ok());
    b.start(S<T>(p0), S<T>(p1), S<T>(t0d));
    return b;
  }
};
TYPED_TEST_SUITE(Blended, Scalars, ScalarNames);

TYPED_TEST(Blended, ExactEndPointsAndRestOutside) {
  using T = TypeParam;
  const auto b = this->make();
  const T p0 = S<T>(p0d), p1 = S<T>(p0d + dp);
  for (double t : {0.0, 0.1, t0d}) {
    const auto s = b.sample(S<T>(t));
    EXPECT_EQ(s.position, p0) << t;
    EXPECT_EQ(s.velocity, T(0));
    EXPECT_EQ(s.acceleration, T(0));
  }
  const T t_end = S<T>(t0d) + S<T>(dur);
  for (T t : {t_end, T(t_end + S<T>(0.001)), S<T>(10.0)}) {
    const auto s = b.sample(t);
    EXPECT_EQ(s.position, p1);
    EXPECT_EQ(s.velocity, T(0));
    EXPECT_EQ(s.acceleration, T(0));
  }
}

TYPED_TEST(Blended, AnalyticValues) {
  using T = TypeParam;
  const auto b = this->make();
  const double ep = tol<T>(1e-6, 3e-5), ev = tol<T>(1e-5, 3e-4), ea = tol<T>(1e-4, 3e-3);
  EXPECT_NEAR(D(b.peak_velocity()), vmax, ev);
  EXPECT_NEAR(D(b.peak_acceleration()), amax, ea);
  // Middle: half way at cruise velocity.
  auto s = b.sample(S<T>(t0d + 0.5 * dur));
  EXPECT_NEAR(D(s.position), p0d + 0.5 * dp, ep);
  EXPECT_NEAR(D(s.velocity), vmax, ev);
  EXPECT_NEAR(D(s.acceleration), 0.0, 1e-9);
  // End of acceleration: s(f) = f / (2 (1 - f)) = 1/6.
  s = b.sample(S<T>(t0d + 0.1));  // u = 0.2, accelerating
  EXPECT_NEAR(D(s.position), p0d + dp * 0.04 / (2.0 * f * (1.0 - f)), ep);
  EXPECT_NEAR(D(s.velocity), amax * 0.1, ev);
  EXPECT_NEAR(D(s.acceleration), amax, ea);
  s = b.sample(S<T>(t0d + 0.45));  // u = 0.9, decelerating
  EXPECT_NEAR(D(s.position), p0d + dp * (1.0 - 0.01 / (2.0 * f * (1.0 - f))), ep);
  EXPECT_NEAR(D(s.velocity), amax * 0.05, ev);
  EXPECT_NEAR(D(s.acceleration), -amax, ea);
}

// No jump in position larger than v_max dt, none in velocity larger than
// a_max dt; the velocity is the derivative of the position.
TYPED_TEST(Blended, ContinuousPositionAndVelocity) {
  using T = TypeParam;
  for (const double sign : {1.0, -1.0}) {
    const auto b = this->make(p0d, p0d + sign * dp);
    const double dt = 1.0e-3;
    auto prev = b.sample(S<T>(t0d - 0.01));
    double worst_dv = 0.0;
    for (int k = 1; k <= 520; ++k) {
      const double t = t0d - 0.01 + k * dt;
      const auto s = b.sample(S<T>(t));
      const double dpos = D(s.position) - D(prev.position);
      const double dvel = D(s.velocity) - D(prev.velocity);
      ASSERT_LE(std::fabs(dpos), vmax * dt + tol<T>(1e-6, 4e-5)) << t;
      ASSERT_LE(std::fabs(dvel), amax * dt + tol<T>(1e-5, 3e-4)) << t;
      ASSERT_LE(std::fabs(D(s.velocity)), vmax + tol<T>(1e-5, 3e-4));
      ASSERT_GE(sign * D(s.velocity), -1e-9);  // never backwards
      const double mean_v = 0.5 * (D(s.velocity) + D(prev.velocity));
      worst_dv = std::max(worst_dv, std::fabs(dpos / dt - mean_v));
      prev = s;
    }
    // Trapezoid rule is exact except where the acceleration jumps.
    EXPECT_LT(worst_dv, amax * dt + tol<T>(1e-3, 4e-2));
    EXPECT_EQ(prev.position, S<T>(p0d + sign * dp));
  }
}

TYPED_TEST(Blended, ZeroLengthMoveStaysPut) {
  using T = TypeParam;
  const auto b = this->make(0.3, 0.3);
  for (double t : {0.0, 0.25, 0.45, 0.7, 1.0}) {
    EXPECT_EQ(b.sample(S<T>(t)).position, S<T>(0.3));
    EXPECT_EQ(b.sample(S<T>(t)).velocity, T(0));
  }
}

TYPED_TEST(Blended, ReconfigureRescalesTheMove) {
  using T = TypeParam;
  auto b = this->make();
  BlendedTrajectoryConfig c{};
  c.duration = 1.0F;
  c.accel_fraction = 0.5F;  // triangular profile
  ASSERT_TRUE(b.configure(c).ok());
  EXPECT_NEAR(D(b.peak_velocity()), 2.0 * dp, tol<T>(1e-5, 3e-4));
  EXPECT_NEAR(D(b.sample(S<T>(t0d + 0.5)).position), p0d + 0.5 * dp, tol<T>(1e-6, 3e-5));
  EXPECT_EQ(b.sample(S<T>(t0d + 1.0)).position, S<T>(p0d + dp));
}

TYPED_TEST(Blended, LongAndShortDurations) {
  using T = TypeParam;
  for (const double d : {0.01, 60.0}) {
    BlendedTrajectory<T> b;
    BlendedTrajectoryConfig c{};
    c.duration = static_cast<float>(d);
    ASSERT_TRUE(b.configure(c).ok()) << d;
    b.start(T(0), T(1), T(0));
    EXPECT_NEAR(D(b.sample(S<T>(0.5 * d)).position), 0.5, tol<T>(1e-5, 3e-3)) << d;
    EXPECT_EQ(b.sample(S<T>(d)).position, T(1));
    EXPECT_NEAR(D(b.peak_velocity()), 1.0 / (0.75 * d), tol<T>(1e-4, 0.1 / d)) << d;
  }
}

TEST(BlendedConfig, Validation) {
  BlendedTrajectoryConfig c{};
  EXPECT_TRUE(c.validate().ok());
  c.accel_fraction = 0.0F;
  EXPECT_EQ(c.validate().field, "accel_fraction");
  c.accel_fraction = 0.6F;
  EXPECT_EQ(c.validate().field, "accel_fraction");
  c = {};
  c.duration = 0.0F;
  EXPECT_EQ(c.validate().field, "duration");
  c.duration = 100.0F;
  EXPECT_EQ(c.validate().field, "duration");
  BlendedTrajectory<float> b;
  EXPECT_FALSE(b.configure(c).ok());
}
