#include "control/friction/friction_compensator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

#include "control/friction/friction_models.hpp"
#include "typed_scalar.hpp"

using namespace phalanx::control;
using namespace phalanx::test;

namespace {

/// A position error far outside the error window: the gate is fully open.
template <class T>
T kFar() {
  return T(1.0F);
}
FrictionCompensatorConfig cfg(VelocitySource src) {
  FrictionCompensatorConfig c{};
  c.b = 0.4F;
  c.c = 0.5F;
  c.v_dead = 0.02F;
  c.v_full = 0.2F;
  c.tau_max = 1.0F;
  c.source = src;
  return c;
}
// c ramp(v) + b v with the ramp of the file comment, in double.
double expected(double v, double b = 0.4, double c = 0.5) {
  const double m = v < 0 ? -v : v;
  double r = m <= 0.02 ? 0.0 : (m >= 0.2 ? 1.0 : (m - 0.02) / 0.18);
  if (v < 0) r = -r;
  return c * r + b * v;
}
}  // namespace

template <class T>
class FrictionComp : public ::testing::Test {
 protected:
  FrictionCompensator<T> make(VelocitySource src) {
    FrictionCompensator<T> f;
    EXPECT_TRUE(f.configure(cfg(src)).ok());
    return f;
  }
  static constexpr double eps = tol<T>(1e-6, 1e-4);
};
TYPED_TEST_SUITE(FrictionComp, Scalars, ScalarNames);

TYPED_TEST(FrictionComp, RampDeadBandLinearAndFull) {
  using T = TypeParam;
  const auto f = this->make(VelocitySource::measured);
  const double e = this->eps;
  EXPECT_EQ(f.ramp(T(0)), T(0));
  EXPECT_EQ(f.ramp(S<T>(0.02)), T(0));  // on the dead-band edge
  EXPECT_EQ(f.ramp(S<T>(-0.02)), T(0));
  EXPECT_EQ(f.ramp(S<T>(0.015)), T(0));
  EXPECT_NEAR(D(f.ramp(S<T>(0.11))), 0.5, e);
  EXPECT_NEAR(D(f.ramp(S<T>(-0.11))), -0.5, e);
  EXPECT_NEAR(D(f.ramp(S<T>(0.065))), 0.25, e);
  EXPECT_EQ(f.ramp(S<T>(0.2)), T(1));
  EXPECT_EQ(f.ramp(S<T>(-0.2)), T(-1));
  EXPECT_EQ(f.ramp(S<T>(5.0)), T(1));
  EXPECT_EQ(f.ramp(S<T>(-5.0)), T(-1));
}

TYPED_TEST(FrictionComp, RampIsMonotoneAndContinuous) {
  using T = TypeParam;
  const auto f = this->make(VelocitySource::measured);
  const double dv = 1e-3;
  const double slope = 1.0 / 0.18;
  double prev = D(f.ramp(S<T>(-0.3)));
  for (int i = -299; i <= 300; ++i) {
    const double v = i * dv;
    const double r = D(f.ramp(S<T>(v)));
    EXPECT_GE(r, prev - 1e-9) << v;
    EXPECT_LE(r - prev, slope * dv + tol<T>(1e-5, 2e-4)) << v;  // no jump
    EXPECT_LE(r, 1.0);
    EXPECT_GE(r, -1.0);
    prev = r;
  }
}

TYPED_TEST(FrictionComp, MeasuredSource) {
  using T = TypeParam;
  const auto f = this->make(VelocitySource::measured);
  const double e = this->eps;
  for (double v : {-0.3, -0.11, -0.05, -0.01, 0.0, 0.01, 0.05, 0.11, 0.3}) {
    EXPECT_NEAR(D(f.update(S<T>(v), S<T>(0.7), kFar<T>())), expected(v), e) << v;
  }
  EXPECT_NEAR(D(f.update(S<T>(0.11), T(0), kFar<T>())), 0.294, e);  // 0.5*0.5 + 0.4*0.11
}

TYPED_TEST(FrictionComp, ReferenceSource) {
  using T = TypeParam;
  const auto f = this->make(VelocitySource::reference);
  const double e = this->eps;
  for (double v : {-0.3, -0.11, -0.05, -0.01, 0.0, 0.01, 0.05, 0.11, 0.3}) {
    EXPECT_NEAR(D(f.update(S<T>(-0.7), S<T>(v), kFar<T>())), expected(v), e) << v;
  }
  EXPECT_NEAR(D(f.update(T(0), S<T>(0.11), kFar<T>())), 0.294, e);
}

TYPED_TEST(FrictionComp, HybridPicksTheLargerRamp) {
  using T = TypeParam;
  const auto f = this->make(VelocitySource::hybrid);
  const double e = this->eps;
  // Reference ramp larger: reference velocity in both terms.
  EXPECT_NEAR(D(f.update(S<T>(0.05), S<T>(0.15), kFar<T>())), expected(0.15), e);
  // Measured ramp larger.
  EXPECT_NEAR(D(f.update(S<T>(0.15), S<T>(0.05), kFar<T>())), expected(0.15), e);
  // Both saturated ramps: tie -> reference, whose viscous term differs.
  EXPECT_NEAR(D(f.update(S<T>(0.3), S<T>(0.25), kFar<T>())), 0.5 + 0.4 * 0.25, e);
  // Measured ramp 1, reference ramp 0.444: measured velocity for the viscous term.
  EXPECT_NEAR(D(f.update(S<T>(0.3), S<T>(0.1), kFar<T>())), 0.5 + 0.4 * 0.3, e);
  // Commanded to rest, noise in the dead band: exactly zero.
  EXPECT_EQ(f.update(S<T>(0.015), T(0), kFar<T>()), T(0));
  EXPECT_EQ(f.update(S<T>(-0.015), T(0), kFar<T>()), T(0));
  // Reversal: equal magnitudes of opposite sign -> reference.
  EXPECT_NEAR(D(f.update(S<T>(0.5), S<T>(-0.5), kFar<T>())), -0.5 - 0.2, e);
  // Moving while the reference is at rest (held finger pushed away): measured.
  EXPECT_NEAR(D(f.update(S<T>(-0.11), T(0), kFar<T>())), expected(-0.11), e);
}

TYPED_TEST(FrictionComp, OutputLimit) {
  using T = TypeParam;
  auto f = this->make(VelocitySource::measured);
  EXPECT_EQ(f.update(S<T>(5.0), T(0), kFar<T>()), S<T>(1.0));  // 0.5 + 2.0 -> 1.0
  EXPECT_EQ(f.update(S<T>(-5.0), T(0), kFar<T>()), S<T>(-1.0));
  auto c = cfg(VelocitySource::measured);
  c.tau_max = 0.3F;
  ASSERT_TRUE(f.configure(c).ok());
  EXPECT_NEAR(D(f.update(S<T>(0.11), T(0), kFar<T>())), 0.294, this->eps);  // below the limit
  EXPECT_EQ(f.update(S<T>(0.2), T(0), kFar<T>()), S<T>(0.3));
  EXPECT_EQ(f.update(S<T>(-0.2), T(0), kFar<T>()), S<T>(-0.3));
}

TYPED_TEST(FrictionComp, DeadBandRemovesChatterThatSignWouldMake) {
  using T = TypeParam;
  const auto f = this->make(VelocitySource::measured);
  double max_comp = 0.0;
  double max_sign = 0.0;
  for (int k = 0; k < 100; ++k) {
    const T v = S<T>((k % 2 == 0 ? 1.0 : -1.0) * 0.015);               // quantisation noise at rest
    const double comp = D(f.update(v, T(0), kFar<T>())) - 0.4 * D(v);  // Coulomb part only
    max_comp = std::max(max_comp, std::fabs(comp));
    max_sign = std::max(max_sign, std::fabs(D(coulomb(v, S<T>(0.5)))));
  }
  EXPECT_LT(max_comp, 1e-4);
  EXPECT_NEAR(max_sign, 0.5, 1e-4);  // the bare model would chatter with +-c
}

TYPED_TEST(FrictionComp, DisabledGivesZero) {
  using T = TypeParam;
  FrictionCompensator<T> f;
  auto c = cfg(VelocitySource::hybrid);
  c.enabled = false;
  ASSERT_TRUE(f.configure(c).ok());
  EXPECT_EQ(f.update(S<T>(1.0), S<T>(1.0), kFar<T>()), T(0));
  EXPECT_FALSE(f.enabled());
}

TYPED_TEST(FrictionComp, FailedConfigureKeepsThePreviousSet) {
  using T = TypeParam;
  auto f = this->make(VelocitySource::measured);
  auto bad = cfg(VelocitySource::measured);
  bad.v_full = 0.01F;  // below v_dead
  const Validation v = f.configure(bad);
  EXPECT_EQ(v.field, "v_full");
  EXPECT_NEAR(D(f.update(S<T>(0.11), T(0), kFar<T>())), 0.294, this->eps);
}

TEST(FrictionCompConfig, Validation) {
  EXPECT_TRUE(FrictionCompensatorConfig{}.validate().ok());
  auto c = cfg(VelocitySource::hybrid);
  EXPECT_TRUE(c.validate().ok());
  c.v_full = c.v_dead;
  EXPECT_EQ(c.validate().field, "v_full");
  c = cfg(VelocitySource::hybrid);
  c.v_full = 0.0205F;  // narrower than 1 mrad/s
  EXPECT_EQ(c.validate().field, "v_full");
  c = cfg(VelocitySource::hybrid);
  c.b = -0.1F;
  EXPECT_EQ(c.validate().field, "b");
  c = cfg(VelocitySource::hybrid);
  c.c = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(c.validate().field, "c");
  c = cfg(VelocitySource::hybrid);
  c.tau_max = 11.0F;
  EXPECT_EQ(c.validate().field, "tau_max");
  c = cfg(VelocitySource::hybrid);
  c.source = static_cast<VelocitySource>(3);
  EXPECT_EQ(c.validate().field, "source");
  EXPECT_EQ(c.validate().reason, "not one of its choices");
}

namespace {
struct MetaCollector {
  int floats = 0, bools = 0, enums = 0;
  ParamMeta source_meta{};
  void operator()(const ParamMeta&, const float&) { ++floats; }
  void operator()(const ParamMeta&, const bool&) { ++bools; }
  void operator()(const ParamMeta& m, const VelocitySource&) {
    ++enums;
    source_meta = m;
  }
};
}  // namespace

TEST(FrictionCompConfig, VisitorSeesEveryFieldAndTheEnumChoices) {
  const FrictionCompensatorConfig c{};
  MetaCollector v;
  FrictionCompensatorConfig::visit_params(c, v);
  EXPECT_EQ(v.floats, 6);
  EXPECT_EQ(v.bools, 1);
  EXPECT_EQ(v.enums, 1);
  EXPECT_EQ(v.source_meta.name, "source");
  ASSERT_EQ(v.source_meta.choice_count, 3);
  ASSERT_NE(v.source_meta.choices, nullptr);
  EXPECT_EQ(v.source_meta.choices[0], "measured");
  EXPECT_EQ(v.source_meta.choices[1], "reference");
  EXPECT_EQ(v.source_meta.choices[2], "hybrid");
  EXPECT_EQ(static_cast<int>(VelocitySource::hybrid), 2);
}

namespace {

TYPED_TEST(FrictionComp, ErrorWindowFadesTheMeasuredBranchOnTarget) {
  using T = TypeParam;
  const auto f = this->make(VelocitySource::hybrid);  // error_window 0.05 rad by default
  const double e = this->eps;
  // Moving fast with no reference velocity: full c far away, half of it
  // half-way into the window; on target the (stationary) reference wins the
  // hybrid choice, so nothing at all is added there.
  EXPECT_NEAR(D(f.update(S<T>(0.5), T(0), S<T>(0.1))), 0.5 + 0.4 * 0.5, e);
  EXPECT_NEAR(D(f.update(S<T>(0.5), T(0), S<T>(-0.025))), 0.25 + 0.4 * 0.5, 10 * e);
  EXPECT_EQ(D(f.update(S<T>(0.5), T(0), T(0))), 0.0);
  // The reference branch is feedforward: not gated.
  EXPECT_NEAR(D(f.update(T(0), S<T>(0.5), T(0))), 0.5 + 0.4 * 0.5, e);
}

TYPED_TEST(FrictionComp, ErrorWindowZeroDisablesTheGate) {
  using T = TypeParam;
  FrictionCompensatorConfig c = cfg(VelocitySource::measured);
  c.error_window = 0.0F;
  FrictionCompensator<T> f;
  ASSERT_TRUE(f.configure(c).ok());
  EXPECT_NEAR(D(f.update(S<T>(0.5), T(0), T(0))), 0.5 + 0.4 * 0.5, this->eps);
}

}  // namespace
