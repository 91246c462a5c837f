#include "control/trajectory/step_trajectory.hpp"

#include "typed_scalar.hpp"

using namespace phalanx::control;
using namespace phalanx::test;

template <class T>
class StepTraj : public ::testing::Test {};
TYPED_TEST_SUITE(StepTraj, Scalars, ScalarNames);

TYPED_TEST(StepTraj, JumpsAtT0) {
  using T = TypeParam;
  StepTrajectory<T> s;
  const T p0 = S<T>(0.2), p1 = S<T>(0.2 + 0.0872665), t0 = S<T>(0.5);
  s.start(p0, p1, t0);
  EXPECT_EQ(s.sample(T(0)).position, p0);
  EXPECT_EQ(s.sample(S<T>(0.499)).position, p0);
  EXPECT_EQ(s.sample(t0).position, p1);  // t >= t0
  EXPECT_EQ(s.sample(S<T>(0.501)).position, p1);
  EXPECT_EQ(s.sample(S<T>(100.0)).position, p1);
  for (double t : {0.0, 0.4999, 0.5, 0.6, 5.0}) {
    EXPECT_EQ(s.sample(S<T>(t)).velocity, T(0));
    EXPECT_EQ(s.sample(S<T>(t)).acceleration, T(0));
  }
}

TYPED_TEST(StepTraj, RestartAndNegativeStep) {
  using T = TypeParam;
  StepTrajectory<T> s;
  s.start(S<T>(1.0), S<T>(-0.5), S<T>(2.0));
  EXPECT_EQ(s.sample(S<T>(1.9)).position, S<T>(1.0));
  EXPECT_EQ(s.sample(S<T>(2.0)).position, S<T>(-0.5));
  s.start(S<T>(-0.5), S<T>(0.0), S<T>(3.0));
  EXPECT_EQ(s.sample(S<T>(2.5)).position, S<T>(-0.5));
  EXPECT_EQ(s.sample(S<T>(3.5)).position, T(0));
}

TYPED_TEST(StepTraj, DefaultIsAtRestAtZero) {
  using T = TypeParam;
  const StepTrajectory<T> s;
  EXPECT_EQ(s.sample(S<T>(1.0)).position, T(0));
}
