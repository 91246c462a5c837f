#include "control/admittance/admittance.hpp"

#include <cmath>

#include "typed_scalar.hpp"

using namespace phalanx::control;
using namespace phalanx::test;

namespace {
AdmittanceConfig cfg() {
  AdmittanceConfig c{};
  c.enabled = true;
  c.stiffness_dist = 4.0F;
  c.stiffness_abd = 5.0F;
  c.stiffness_flex = 10.0F;
  c.torque_cutoff = 50.0F;
  c.damping = 0.0F;  // the fixed cut-off (the damping has its own tests)
  c.sample_period = 1.0e-3F;
  c.max_deflection = 0.35F;
  return c;
}
}  // namespace

template <class T>
class AdmittanceTest : public ::testing::Test {
 protected:
  static Admittance<T> make(const AdmittanceConfig& c = cfg()) {
    Admittance<T> a;
    EXPECT_TRUE(a.configure(c).ok());
    return a;
  }
};
TYPED_TEST_SUITE(AdmittanceTest, Scalars, ScalarNames);

// eq 3.28/3.29: in steady state the reference moves by tau / k, per joint.
TYPED_TEST(AdmittanceTest, StaticDeflectionIsTorqueOverStiffness) {
  using T = TypeParam;
  auto a = this->make();
  const Vec3<T> ref(S<T>(0.5), S<T>(0.1), S<T>(0.8));
  const Vec3<T> tau(S<T>(0.2), S<T>(-0.5), S<T>(1.0));
  Vec3<T> out = ref;
  for (int k = 0; k < 500; ++k) out = a.update(ref, tau);  // 25 filter time constants
  const double e = tol<T>(1e-5, 3e-4);
  EXPECT_NEAR(D(out(0)), 0.5 - 0.2 / 4.0, e);
  EXPECT_NEAR(D(out(1)), 0.1 + 0.5 / 5.0, e);
  EXPECT_NEAR(D(out(2)), 0.8 - 1.0 / 10.0, e);
}

TYPED_TEST(AdmittanceTest, TorqueFilterIsFirstOrder) {
  using T = TypeParam;
  auto a = this->make();
  const Vec3<T> ref = Vec3<T>::Zero();
  const Vec3<T> tau(T(0), T(0), S<T>(1.0));
  const double alpha = 1.0 - std::exp(-50.0 * 1.0e-3);
  for (int k = 1; k <= 40; ++k) {
    const Vec3<T> out = a.update(ref, tau);
    const double filt = 1.0 - std::pow(1.0 - alpha, k);
    ASSERT_NEAR(D(a.filtered_torque()(2)), filt, tol<T>(1e-6, 2e-4)) << k;
    ASSERT_NEAR(D(out(2)), -filt / 10.0, tol<T>(1e-6, 5e-5)) << k;
    ASSERT_EQ(out(0), T(0));
  }
}

TYPED_TEST(AdmittanceTest, DeflectionIsClamped) {
  using T = TypeParam;
  auto a = this->make();
  const Vec3<T> ref(S<T>(0.5), T(0), S<T>(0.5));
  const Vec3<T> tau(S<T>(-5.0), S<T>(5.0), S<T>(10.0));  // 1.25, 1.0, 1.0 rad unclamped
  a.reset(tau);
  const Vec3<T> out = a.update(ref, tau);
  const double e = tol<T>(1e-6, 3e-5);
  EXPECT_NEAR(D(out(0)), 0.5 + 0.35, e);
  EXPECT_NEAR(D(out(1)), -0.35, e);
  EXPECT_NEAR(D(out(2)), 0.5 - 0.35, e);
}

TYPED_TEST(AdmittanceTest, DisabledPassesTheReferenceButKeepsFiltering) {
  using T = TypeParam;
  auto c = cfg();
  c.enabled = false;
  auto a = this->make(c);
  const Vec3<T> ref(S<T>(0.5), S<T>(0.1), S<T>(0.8));
  const Vec3<T> tau(S<T>(0.2), S<T>(-0.5), S<T>(1.0));
  for (int k = 0; k < 500; ++k) ASSERT_EQ(a.update(ref, tau), ref);
  EXPECT_NEAR(D(a.filtered_torque()(2)), 1.0, tol<T>(1e-5, 3e-4));
  // Enabling: no stale filter, the full deflection at once.
  ASSERT_TRUE(a.configure(cfg()).ok());
  EXPECT_NEAR(D(a.update(ref, tau)(2)), 0.7, tol<T>(1e-5, 3e-4));
}

TYPED_TEST(AdmittanceTest, ResetClearsTheFilter) {
  using T = TypeParam;
  auto a = this->make();
  const Vec3<T> ref = Vec3<T>::Zero();
  const Vec3<T> tau(S<T>(1.0), S<T>(1.0), S<T>(1.0));
  for (int k = 0; k < 50; ++k) (void)a.update(ref, tau);
  a.reset();
  EXPECT_EQ(a.filtered_torque(), Vec3<T>::Zero());
  const Vec3<T> out = a.update(ref, Vec3<T>::Zero());
  EXPECT_EQ(out, Vec3<T>::Zero());
}

// The virtual damping D (issue 9): joint i's filter has the cut-off
// min(k_i / D, torque_cutoff), i.e. the deflection x obeys D xdot + k x = tau
// until the noise cut-off takes over.
TYPED_TEST(AdmittanceTest, DampingSetsEachJointsCutoff) {
  using T = TypeParam;
  auto c = cfg();            // k = 4 (dist), 5 (abd), 10 (flex)
  c.damping = 0.4F;          // cut-offs 10, 12.5 and 25 rad/s
  c.stiffness_flex = 40.0F;  // 100 rad/s: capped at torque_cutoff, 50 rad/s
  auto a = this->make(c);
  const Vec3<T> ref = Vec3<T>::Zero();
  const Vec3<T> tau(S<T>(1.0), S<T>(1.0), S<T>(1.0));
  const double w[3] = {10.0, 12.5, 50.0};
  for (int k = 1; k <= 200; ++k) {
    (void)a.update(ref, tau);
    for (int i = 0; i < 3; ++i) {
      const double filt = 1.0 - std::exp(-w[i] * 1.0e-3 * k);
      ASSERT_NEAR(D(a.filtered_torque()(i)), filt, tol<T>(1e-5, 3e-3)) << "joint " << i << " step " << k;
    }
  }
  // The same torque with the fixed cut-off is filtered at 50 rad/s on every joint.
  c.damping = 0.0F;
  ASSERT_TRUE(a.configure(c).ok());
  a.reset();
  (void)a.update(ref, tau);
  EXPECT_NEAR(D(a.filtered_torque()(0)), 1.0 - std::exp(-0.05), tol<T>(1e-6, 1e-4));
}

TEST(AdmittanceConfig, Validation) {
  EXPECT_TRUE(AdmittanceConfig{}.validate().ok());
  AdmittanceConfig c = cfg();
  c.stiffness_abd = 0.0F;
  EXPECT_EQ(c.validate().field, "stiffness_abd");
  c = cfg();
  c.stiffness_flex = -3.0F;
  EXPECT_EQ(c.validate().field, "stiffness_flex");
  c = cfg();
  c.torque_cutoff = 2000.0F;  // w_c ts = 2
  EXPECT_EQ(c.validate().field, "torque_cutoff");
  c = cfg();
  c.max_deflection = -0.1F;
  EXPECT_EQ(c.validate().field, "max_deflection");
  c = cfg();
  c.torque_cutoff = 0.2F;  // a = 2e-4 (13 raw steps): fine in float, not within 2 % in Q16
  Admittance<float> af;
  Admittance<Q16> aq;
  EXPECT_TRUE(af.configure(c).ok());
  EXPECT_EQ(aq.configure(c).field, "torque_cutoff");
  c = cfg();
  c.damping = -0.1F;
  EXPECT_EQ(c.validate().field, "damping");
  // k / D = 0.21 rad/s: a = 2.1e-4 holds in float, not within 2 % in Q16;
  // the refusal names the joint's stiffness, and nothing changes.
  c = cfg();
  c.damping = 0.7F;
  c.stiffness_abd = 0.15F;
  EXPECT_TRUE(af.configure(c).ok());
  const AdmittanceConfig before = cfg();
  ASSERT_TRUE(aq.configure(before).ok());
  EXPECT_EQ(aq.configure(c).field, "stiffness_abd");
  c.stiffness_abd = 1.0F;  // 1.43 rad/s: fits
  EXPECT_TRUE(aq.configure(c).ok());
  // The defaults at a 10 kHz loop: 7.1 rad/s, a = 7.1e-4 (47 raw steps) fits.
  c = AdmittanceConfig{};
  c.sample_period = 1.0e-4F;
  EXPECT_TRUE(aq.configure(c).ok());
}
