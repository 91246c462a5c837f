// The FRS base-joint controller's pieces against analytic expectations, in
// float and Q16 with the same expectations (per-type tolerance).
#include <gtest/gtest.h>

#include <cmath>

#include "control/frs/base_joint_controller.hpp"
#include "control/frs/function_transform.hpp"
#include "control/frs/virtual_plant_controller.hpp"
#include "tests/control/typed_scalar.hpp"

namespace {

using namespace phalanx::control;
using phalanx::test::D;
using phalanx::test::S;
using phalanx::test::tol;

template <class T>
class Frs : public ::testing::Test {};
TYPED_TEST_SUITE(Frs, phalanx::test::Scalars, phalanx::test::ScalarNames);

TYPED_TEST(Frs, TransformTimesInverseIsIdentityExactly) {
  using T = TypeParam;
  const Mat2<T> p = FunctionTransform<T>::forward() * FunctionTransform<T>::inverse();
  EXPECT_EQ(D(p(0, 0)), 1.0);
  EXPECT_EQ(D(p(0, 1)), 0.0);
  EXPECT_EQ(D(p(1, 0)), 0.0);
  EXPECT_EQ(D(p(1, 1)), 1.0);
}

TYPED_TEST(Frs, FunctionsAreSynchronisationAndFlexionErrors) {
  using T = TypeParam;
  // q2 = flex + abd, q3 = flex - abd on target: both functions vanish.
  const Vec2<T> q(S<T>(0.6), S<T>(0.4));  // abd 0.1, flex 0.5
  const Vec2<T> ref(S<T>(0.1), S<T>(0.5));
  const Vec2<T> f = FunctionTransform<T>::functions(q, ref);
  EXPECT_NEAR(D(f(0)), 0.0, tol<T>(1e-6, 4e-5));
  EXPECT_NEAR(D(f(1)), 0.0, tol<T>(1e-6, 4e-5));
  // Motor 3 lagging by 0.02 rad: f_abd = +0.02, f_flex = -0.02.
  const Vec2<T> lag(S<T>(0.6), S<T>(0.38));
  const Vec2<T> g = FunctionTransform<T>::functions(lag, ref);
  EXPECT_NEAR(D(g(0)), 0.02, tol<T>(1e-6, 4e-5));
  EXPECT_NEAR(D(g(1)), -0.02, tol<T>(1e-6, 4e-5));
}

/// Closes one virtual plant around an exact discrete double integrator
/// fddot = fddot_des - disturbance (ZOH over ts), returns f after `steps`.
template <class T>
struct IdealFunctionLoop {
  VirtualPlantController<T> vp;
  double f = 0, fdot = 0, ts = 1e-3;
  double max_f = -1e9;

  explicit IdealFunctionLoop(const VirtualPlantConfig& cfg, double f0) : f(f0) {
    EXPECT_TRUE(vp.configure(cfg, static_cast<float>(ts)).ok());
    vp.reset(S<T>(f), S<T>(fdot));
  }
  double run(int steps, double disturbance = 0.0, double accel_limit = 1e9, bool anti_windup = true) {
    for (int k = 0; k < steps; ++k) {
      const double a_des = D(vp.update(S<T>(f), S<T>(fdot)));
      const double a = std::clamp(a_des, -accel_limit, accel_limit);
      if (anti_windup) vp.apply_saturation(S<T>(a));
      const double acc = a - disturbance;
      f += fdot * ts + 0.5 * acc * ts * ts;
      fdot += acc * ts;
      max_f = std::max(max_f, f);
    }
    return f;
  }
};

VirtualPlantConfig tuned(double omega, double g) {
  VirtualPlantConfig c;
  c.w_velocity = 1.0F;
  c.w_position = static_cast<float>(omega);
  c.gain = static_cast<float>(omega);
  c.dob_cutoff = static_cast<float>(g);
  c.position_deadband = 0.0F;  // these loops have exact sensors; the dead band has its own tests
  return c;
}

TYPED_TEST(Frs, NominalResponseApproachesTheDoublePole) {
  using T = TypeParam;
  // With g >> omega the loop behaves as the nominal design: a double pole at
  // -omega, f(t) = f0 (1 + omega t) exp(-omega t).
  const double omega = 30.0, f0 = -0.1;
  IdealFunctionLoop<T> loop(tuned(omega, 600.0), f0);
  for (int ms : {20, 50, 100, 200}) {
    IdealFunctionLoop<T> l(tuned(omega, 600.0), f0);
    const double t = ms * 1e-3;
    const double expected = f0 * (1.0 + omega * t) * std::exp(-omega * t);
    EXPECT_NEAR(l.run(ms), expected, 0.1 * std::abs(f0)) << "t = " << t;
  }
}

TYPED_TEST(Frs, ConstantDisturbanceIsRejected) {
  using T = TypeParam;
  // 50 rad/s^2 of unknown acceleration (e.g. friction left over): the DOB
  // removes it, the function settles at zero.
  IdealFunctionLoop<T> loop(tuned(60.0, 480.0), 0.0);
  EXPECT_NEAR(loop.run(1500, 50.0), 0.0, tol<T>(1e-5, 1e-4));
  // And without the DOB's estimate the same loop would sit at d / (k w2):
  // the bound above is 100x tighter than 50 / 3600 = 0.014.
}

TYPED_TEST(Frs, TheDeadBandStopsIntegrationOnAResidueAndBoundsTheError) {
  using T = TypeParam;
  // A finger held by stiction 3e-5 rad from target (below what the encoder
  // and Q15.16 resolve): without a dead band the DOB ramps the output every
  // period; with a 4.8e-5 rad band it stays at zero.
  for (const float band : {0.0F, 4.8e-5F}) {
    VirtualPlantConfig c = tuned(120.0, 800.0);
    c.position_deadband = band;
    VirtualPlantController<T> vp;
    ASSERT_TRUE(vp.configure(c, 1e-3F).ok());
    vp.reset(S<T>(3e-5), T(0));
    double u = 0;
    for (int k = 0; k < 500; ++k) u = D(vp.update(S<T>(3e-5), T(0)));  // stuck: nothing moves
    if (band == 0.0F) {
      EXPECT_LT(u, -50.0) << "no band: the output winds up on the residue";
    } else {
      EXPECT_EQ(u, 0.0) << "inside the band: nothing is integrated";
    }
  }
  // A constant disturbance: the loop settles at the band's edge, not beyond.
  VirtualPlantConfig c = tuned(60.0, 480.0);
  c.position_deadband = 4.8e-5F;
  IdealFunctionLoop<T> loop(c, 0.0);
  EXPECT_NEAR(loop.run(1500, 50.0), -4.8e-5, tol<T>(1e-6, 2e-5));
}

TYPED_TEST(Frs, AntiWindupKeepsTheOvershootSmallUnderSaturation) {
  using T = TypeParam;
  const double f0 = -0.2, limit = 100.0;  // rad, rad/s^2: saturates for a long time
  IdealFunctionLoop<T> with(tuned(60.0, 480.0), f0);
  with.run(2000, 0.0, limit, true);
  IdealFunctionLoop<T> without(tuned(60.0, 480.0), f0);
  without.run(2000, 0.0, limit, false);
  EXPECT_LT(with.max_f, 0.05 * std::abs(f0));                  // < 5 % overshoot
  EXPECT_GT(without.max_f, 2.0 * std::max(with.max_f, 1e-4));  // the switch matters
  EXPECT_NEAR(with.f, 0.0, 1e-3);
}

TYPED_TEST(Frs, BaseJointSynchronisesMotorsWithDifferentFriction) {
  using T = TypeParam;
  // Two decoupled motors In qddot = tau - d_j with very different constant
  // load torques: the base joint ends on target with no abduction error.
  FrsBaseJointConfig cfg;  // (tuned(): no dead band)
  cfg.abduction = tuned(60.0, 480.0);
  cfg.flexion = tuned(60.0, 480.0);
  FrsBaseJointController<T> c;
  ASSERT_TRUE(c.configure(cfg, 1e-3F).ok());
  double q[2] = {0.5, 0.5}, v[2] = {0, 0};
  const double load[2] = {0.3, 0.55}, in = 2e-3, ts = 1e-3;
  const Vec2<T> ref(S<T>(0.0), S<T>(0.55));  // abd 0, flex +0.05 rad
  c.reset(Vec2<T>(S<T>(q[0]), S<T>(q[1])), Vec2<T>(T(0), T(0)), Vec2<T>(T(0), S<T>(0.5)), Vec2<T>(T(0), T(0)));
  for (int k = 0; k < 2000; ++k) {
    const Vec2<T> tau =
        c.update(Vec2<T>(S<T>(q[0]), S<T>(q[1])), Vec2<T>(S<T>(v[0]), S<T>(v[1])), ref, Vec2<T>(T(0), T(0)));
    for (int j = 0; j < 2; ++j) {
      const double acc = (D(tau(j)) - load[j]) / in;
      q[j] += v[j] * ts + 0.5 * acc * ts * ts;
      v[j] += acc * ts;
    }
  }
  EXPECT_NEAR((q[0] - q[1]) / 2.0, 0.0, tol<T>(1e-5, 1e-4));   // abduction
  EXPECT_NEAR((q[0] + q[1]) / 2.0, 0.55, tol<T>(1e-5, 1e-4));  // flexion
}

TEST(FrsConfig, RefusesOutOfRangeWithTheFieldName) {
  VirtualPlantConfig c;
  c.w_velocity = 0.0F;
  const Validation v = c.validate();
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.field, "w_velocity");
}

}  // namespace
