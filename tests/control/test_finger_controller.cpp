// The per-finger controller as a whole: configuration is all-or-nothing,
// the PD baseline is the formula, outputs saturate at the duty limit with
// the flag set, references are kept inside the joint ranges, and friction
// compensation is reported always but applied only when enabled.
#include <gtest/gtest.h>

#include "control/finger/bandwidth_tuning.hpp"
#include "control/finger/finger_controller.hpp"
#include "tests/control/typed_scalar.hpp"

namespace {

using namespace phalanx::control;
using phalanx::test::D;
using phalanx::test::S;
using phalanx::test::tol;

template <class T>
class Finger : public ::testing::Test {};
TYPED_TEST_SUITE(Finger, phalanx::test::Scalars, phalanx::test::ScalarNames);

/// A soft tuning (30 rad/s) so that the test inputs stay out of saturation.
BandwidthTuning soft() {
  BandwidthTuning t;
  t.omega = 30.0F;
  return t;
}

FingerControllerConfig pd_config() {
  FingerControllerConfig c = tune_for_bandwidth(FingerControllerConfig{}, soft());
  c.kind = ControllerKind::pd;
  for (auto& f : c.friction) {
    f.enabled = false;
    f.b = 0.4F;
    f.c = 0.3F;
  }
  return c;
}

template <class T>
FingerMeasurement<T> at_rest(double dist, double abd, double flex) {
  FingerMeasurement<T> m;
  m.q = Vec3<T>(S<T>(dist), S<T>(flex + abd), S<T>(flex - abd));
  return m;
}

TYPED_TEST(Finger, PdBaselineIsTheFormulaInMotorSpace) {
  using T = TypeParam;
  const FingerControllerConfig cfg = pd_config();
  FingerController<T> c;
  ASSERT_TRUE(c.configure(cfg).ok());
  const auto m = at_rest<T>(0.3, 0.0, 0.5);
  c.reset(m);
  FingerReference<T> ref;
  ref.theta = Vec3<T>(S<T>(0.31), S<T>(0.01), S<T>(0.52));  // q_ref = (0.31, 0.53, 0.51)
  const auto cmd = c.step(ref, m);
  const double kp = static_cast<double>(cfg.pd.base.kp);
  EXPECT_NEAR(D(cmd.tau_cmd(0)), static_cast<double>(cfg.pd.distal.kp) * 0.01, tol<T>(1e-5, 2e-4));
  EXPECT_NEAR(D(cmd.tau_cmd(1)), kp * 0.03, tol<T>(1e-5, 2e-4));
  EXPECT_NEAR(D(cmd.tau_cmd(2)), kp * 0.01, tol<T>(1e-5, 2e-4));
  EXPECT_NEAR(D(cmd.pwm(1)), kp * 0.03 / static_cast<double>(cfg.actuator.kt), tol<T>(1e-5, 2e-4));
}

TYPED_TEST(Finger, OutputSaturatesAtTheDutyLimitWithTheFlag) {
  using T = TypeParam;
  FingerControllerConfig cfg = pd_config();
  cfg.actuator.pwm_max = 0.2F;
  FingerController<T> c;
  ASSERT_TRUE(c.configure(cfg).ok());
  const auto m = at_rest<T>(0.3, 0.0, 0.5);
  c.reset(m);
  FingerReference<T> ref;
  ref.theta = Vec3<T>(S<T>(0.3), S<T>(0.0), S<T>(1.2));  // 40 deg away in flexion: kp e / kt = 0.42
  const auto cmd = c.step(ref, m);
  EXPECT_NEAR(D(cmd.pwm(1)), 0.2, tol<T>(1e-6, 2e-5));
  EXPECT_NEAR(D(cmd.pwm(2)), 0.2, tol<T>(1e-6, 2e-5));
  EXPECT_TRUE(cmd.saturated[1]);
  EXPECT_TRUE(cmd.saturated[2]);
  EXPECT_FALSE(cmd.saturated[0]);
}

TYPED_TEST(Finger, ReferenceOutsideTheJointRangeIsClamped) {
  using T = TypeParam;
  FingerControllerConfig cfg = pd_config();
  FingerController<T> c;
  ASSERT_TRUE(c.configure(cfg).ok());
  // At the abduction limit already: a reference beyond it commands nothing more.
  const double abd_max = static_cast<double>(cfg.limits.abd_max);
  const auto m = at_rest<T>(0.3, abd_max, 0.5);
  c.reset(m);
  FingerReference<T> ref;
  ref.theta = Vec3<T>(S<T>(0.3), S<T>(abd_max + 0.3), S<T>(0.5));
  const auto cmd = c.step(ref, m);
  EXPECT_NEAR(D(cmd.tau_cmd(1)), 0.0, tol<T>(1e-5, 2e-4));
  EXPECT_NEAR(D(cmd.tau_cmd(2)), 0.0, tol<T>(1e-5, 2e-4));
}

// Issue 9: a reference clamped to a joint limit does not push on through its
// velocity: PD's kd term (and FRS's function velocity) see zero feed-forward
// towards the bound, so the torque is the one of a still reference there.
TYPED_TEST(Finger, ClampedReferenceVelocityDoesNotPushIntoTheLimit) {
  using T = TypeParam;
  for (const ControllerKind kind : {ControllerKind::pd, ControllerKind::frs}) {
    FingerControllerConfig cfg = pd_config();
    cfg.kind = kind;
    const double abd_max = static_cast<double>(cfg.limits.abd_max);
    const auto m = at_rest<T>(0.3, abd_max, 0.5);
    FingerController<T> moving, still;
    ASSERT_TRUE(moving.configure(cfg).ok());
    ASSERT_TRUE(still.configure(cfg).ok());
    moving.reset(m);
    still.reset(m);
    FingerReference<T> ref;
    ref.theta = Vec3<T>(S<T>(0.3), S<T>(abd_max + 0.3), S<T>(0.5));
    FingerReference<T> ref_moving = ref;
    ref_moving.theta_dot = Vec3<T>(S<T>(0.0), S<T>(2.0), S<T>(0.0));  // further out at 2 rad/s
    const auto a = moving.step(ref_moving, m);
    const auto b = still.step(ref, m);
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(D(a.tau_cmd(j)), D(b.tau_cmd(j)), tol<T>(1e-6, 1e-4)) << "motor " << j + 1;
      EXPECT_NEAR(D(a.tau_cmd(j)), 0.0, tol<T>(1e-5, 2e-4)) << "motor " << j + 1;
    }
  }
}

TYPED_TEST(Finger, FrictionIsReportedAlwaysAndAppliedOnlyWhenEnabled) {
  using T = TypeParam;
  FingerControllerConfig cfg = pd_config();
  FingerController<T> off;
  ASSERT_TRUE(off.configure(cfg).ok());
  for (auto& f : cfg.friction) f.enabled = true;
  FingerController<T> on;
  ASSERT_TRUE(on.configure(cfg).ok());

  auto m = at_rest<T>(0.3, 0.0, 0.5);
  off.reset(m);
  on.reset(m);
  m.qdot = Vec3<T>(S<T>(1.0), S<T>(1.0), S<T>(-1.0));  // well above v_full, far from target
  FingerReference<T> ref;
  ref.theta = Vec3<T>(S<T>(0.5), S<T>(0.2), S<T>(0.5));
  const auto a = off.step(ref, m);
  const auto b = on.step(ref, m);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(D(a.tau_friction(j)), D(b.tau_friction(j)), 1e-9) << j;
    EXPECT_GT(std::abs(D(a.tau_friction(j))), 0.3) << j;  // c + b v at full speed
    EXPECT_NEAR(D(b.tau_cmd(j)) - D(a.tau_cmd(j)), D(b.tau_friction(j)), tol<T>(1e-5, 3e-4)) << j;
  }
}

TYPED_TEST(Finger, RefusedConfigurationChangesNothing) {
  using T = TypeParam;
  FingerController<T> c;
  ASSERT_TRUE(c.configure(pd_config()).ok());
  const auto m = at_rest<T>(0.3, 0.0, 0.5);
  FingerReference<T> ref;
  ref.theta = Vec3<T>(S<T>(0.32), S<T>(0.02), S<T>(0.55));
  c.reset(m);
  const auto before = c.step(ref, m);

  FingerControllerConfig bad = pd_config();
  bad.actuator.kt = -1.0F;
  const Validation v = c.configure(bad);
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.field, "kt");

  c.reset(m);
  const auto after = c.step(ref, m);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(D(before.pwm(j)), D(after.pwm(j))) << j;
}

TYPED_TEST(Finger, AFractionalInputDelayIsRefused) {
  // The observers pair an increment with u[k-1] or u[k-2]: 0.4 would be
  // rounded silently, so it is refused by name; 0 and 1 are taken.
  FingerController<TypeParam> c;
  FingerControllerConfig cfg = pd_config();
  for (const float ok : {0.0F, 1.0F}) {
    cfg.actuator.delay_periods = ok;
    EXPECT_TRUE(c.configure(cfg).ok()) << ok;
  }
  cfg.actuator.delay_periods = 0.4F;
  const Validation v = c.configure(cfg);
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.field, "delay_periods");
  EXPECT_EQ(v.reason, "not 0 or 1");
}

TYPED_TEST(Finger, FrsHoldsStillAtRestWithZeroOutput) {
  using T = TypeParam;
  FingerControllerConfig cfg = tune_for_bandwidth(FingerControllerConfig{}, soft());
  FingerController<T> c;
  ASSERT_TRUE(c.configure(cfg).ok());
  const auto m = at_rest<T>(0.3, 0.05, 0.5);
  c.reset(m);
  FingerReference<T> ref;
  ref.theta = Vec3<T>(S<T>(0.3), S<T>(0.05), S<T>(0.5));
  for (int k = 0; k < 100; ++k) {
    const auto cmd = c.step(ref, m);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(D(cmd.pwm(j)), 0.0, tol<T>(1e-5, 1e-3)) << k << " " << j;
  }
}

}  // namespace

// Issue 9: every derived constant must fit the scalar; a set whose nominal
// inertia (or its reciprocal, or a gain) does not fit Q16 is refused by name,
// and nothing changes. The float build accepts the same set.
TEST(FingerRepresentability, Q16RefusesConstantsThatDoNotFitByName) {
  using Q = phalanx::fixed::Q16;
  const FingerControllerConfig good = tune_for_bandwidth(FingerControllerConfig{}, BandwidthTuning{});
  FingerController<Q> q;
  ASSERT_TRUE(q.configure(good).ok());
  EXPECT_TRUE(check_representable<Q>(good).ok());

  struct Case {
    const char* field;
    void (*edit)(FingerControllerConfig&);
  };
  const Case cases[] = {
      // 1e-4 kg m^2 is 6.6 raw steps: 8 % worst-case rounding.
      {"frs_base.nominal_inertia_2", [](FingerControllerConfig& c) { c.frs_base.nominal_inertia_2 = 1.0e-4F; }},
      {"frs_base.nominal_inertia_3", [](FingerControllerConfig& c) { c.frs_base.nominal_inertia_3 = 2.0e-5F; }},
      {"frs_distal.nominal_inertia_1", [](FingerControllerConfig& c) { c.frs_distal.nominal_inertia_1 = 5.0e-5F; }},
      {"pd.base.kd", [](FingerControllerConfig& c) { c.pd.base.kd = 1.0e-4F; }},
      {"pd.distal.kp", [](FingerControllerConfig& c) { c.pd.distal.kp = 2.0e-4F; }},
  };
  for (const Case& k : cases) {
    FingerControllerConfig bad = good;
    k.edit(bad);
    ASSERT_TRUE(bad.validate().ok()) << k.field << ": inside the parameter's range, only the format is the problem";
    const Validation v = q.configure(bad);
    EXPECT_FALSE(v.ok()) << k.field;
    EXPECT_EQ(v.field, k.field);
    FingerController<float> f;
    EXPECT_TRUE(f.configure(bad).ok()) << k.field << " is fine in float";
  }
}
