#include "control/observer/disturbance_observer.hpp"

#include <algorithm>
#include <cmath>

#include "typed_scalar.hpp"

using namespace phalanx::control;
using namespace phalanx::test;

namespace {
constexpr double g = 200.0;
constexpr double In = 2.0e-3;
constexpr double ts = 1.0e-3;

// Exact discretisation of N sdot = u - d for u and d constant over a period.
struct Plant {
  double n;
  double s;
  void step(double u, double d) { s += ts / n * (u - d); }
};

// An input that does not depend on the estimate: the observer must not care.
double some_input(int k) { return 0.4 * std::sin(0.013 * k) + 0.2 * std::cos(0.071 * k) + 0.05; }
}  // namespace

template <class T>
class Dob : public ::testing::Test {
 protected:
  static DisturbanceObserver<T> make(double nominal = In, double cutoff = g) {
    DisturbanceObserverConfig c{};
    c.cutoff = static_cast<float>(cutoff);
    c.nominal = static_cast<float>(nominal);
    c.sample_period = static_cast<float>(ts);
    DisturbanceObserver<T> dob;
    EXPECT_TRUE(dob.configure(c).ok());
    return dob;
  }
};
TYPED_TEST_SUITE(Dob, Scalars, ScalarNames);

TYPED_TEST(Dob, Coefficients) {
  using T = TypeParam;
  const auto dob = this->make();
  const double alpha = 1.0 - std::exp(-g * ts);
  EXPECT_NEAR(D(dob.alpha()), alpha, tol<T>(1e-7, 1e-5));
  EXPECT_NEAR(D(dob.gain()), In * alpha / ts, tol<T>(1e-7, 1e-5));  // 0.3625, not g N = 0.4
}

// Disturbance step at t = 0 on the exact plant, with an arbitrary input:
// d_hat[k] = d (1 - exp(-g k ts)).
TYPED_TEST(Dob, StepResponseIsFirstOrder) {
  using T = TypeParam;
  for (double d : {0.3, -0.8}) {
    auto dob = this->make();
    Plant p{In, 0.5};
    dob.reset(S<T>(p.s));
    double u_prev = 0.0;
    double worst = 0.0;
    for (int k = 1; k <= 100; ++k) {
      p.step(u_prev, d);
      const double est = D(dob.update(S<T>(u_prev), S<T>(p.s)));
      const double want = d * (1.0 - std::exp(-g * k * ts));
      worst = std::max(worst, std::fabs(est - want));
      u_prev = some_input(k);
    }
    EXPECT_LT(worst, tol<T>(2e-5, 3e-4)) << d;
    EXPECT_NEAR(D(dob.estimate()), d, tol<T>(2e-5, 3e-4));
  }
}

TYPED_TEST(Dob, EstimateIsOnePeriodBehind) {
  using T = TypeParam;
  auto dob = this->make();
  Plant p{In, 0.0};
  dob.reset(T(0));
  p.step(0.0, 1.0);
  // After the first period: (1 - a) d.
  EXPECT_NEAR(D(dob.update(T(0), S<T>(p.s))), 1.0 - std::exp(-g * ts), tol<T>(1e-6, 1e-4));
  // 63 % after one time constant (5 periods).
  for (int k = 2; k <= 5; ++k) {
    p.step(0.0, 1.0);
    (void)dob.update(T(0), S<T>(p.s));
  }
  EXPECT_NEAR(D(dob.estimate()), 1.0 - std::exp(-1.0), tol<T>(1e-5, 2e-4));
}

TYPED_TEST(Dob, ZeroDisturbanceStaysZero) {
  using T = TypeParam;
  auto dob = this->make();
  Plant p{In, -1.0};
  dob.reset(S<T>(p.s));
  double u_prev = 0.0;
  double worst = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    p.step(u_prev, 0.0);
    worst = std::max(worst, std::fabs(D(dob.update(S<T>(u_prev), S<T>(p.s)))));
    u_prev = some_input(k);
  }
  EXPECT_LT(worst, tol<T>(2e-5, 3e-4));
}

TYPED_TEST(Dob, ResetToAKnownDisturbanceHoldsIt) {
  using T = TypeParam;
  auto dob = this->make();
  Plant p{In, 2.0};
  dob.reset(S<T>(p.s), S<T>(0.25));
  EXPECT_EQ(dob.estimate(), S<T>(0.25));
  for (int k = 1; k <= 200; ++k) {
    p.step(0.1, 0.25);
    (void)dob.update(S<T>(0.1), S<T>(p.s));
    ASSERT_NEAR(D(dob.estimate()), 0.25, tol<T>(2e-5, 3e-4)) << k;
  }
}

// Virtual plant of the FRS controller: N = 1, K = (1 - a)/ts = 181 /s. With s
// near 200 the product K s (36000) is out of the Q15.16 range: the observer's
// increment form must not care.
TYPED_TEST(Dob, VirtualPlantWithLargeStateKeepsRange) {
  using T = TypeParam;
  auto dob = this->make(1.0);
  Plant p{1.0, 200.0};
  dob.reset(S<T>(p.s));
  const double d = 3.0;
  double u_prev = 0.0;
  for (int k = 1; k <= 100; ++k) {
    p.step(u_prev, d);
    const double est = D(dob.update(S<T>(u_prev), S<T>(p.s)));
    ASSERT_NEAR(est, d * (1.0 - std::exp(-g * k * ts)), tol<T>(5e-3, 1e-2)) << k;  // ~K x resolution of s
    u_prev = 10.0 * some_input(k);
  }
}

// A closed loop (velocity P control plus disturbance feedback) against a
// sinusoidal load: Q16 follows the float instantiation.
TEST(DobFixed, TracksFloat) {
  DisturbanceObserverConfig c{};
  DisturbanceObserver<float> df;
  DisturbanceObserver<Q16> dq;
  ASSERT_TRUE(df.configure(c).ok());
  ASSERT_TRUE(dq.configure(c).ok());
  Plant pf{In, 0.0};
  Plant pq{In, 0.0};
  df.reset(0.0F);
  dq.reset(Q16(0));
  double uf = 0.0;
  double uq = 0.0;
  double worst = 0.0;
  for (int k = 1; k <= 5000; ++k) {
    const double t = k * ts;
    const double d = 0.3 * std::sin(2.0 * 3.14159265358979 * 2.0 * t) + 0.1;
    pf.step(uf, d);
    pq.step(uq, d);
    const double ef = static_cast<double>(df.update(static_cast<float>(uf), static_cast<float>(pf.s)));
    const double eq = dq.update(S<Q16>(uq), S<Q16>(pq.s)).to_double();
    worst = std::max(worst, std::fabs(ef - eq));
    const double v_ref = 2.0 * std::sin(3.0 * t);
    uf = 0.05 * (v_ref - pf.s) + ef;
    uq = 0.05 * (v_ref - pq.s) + eq;
  }
  EXPECT_LT(worst, 5e-4);
}

TEST(DobConfig, Validation) {
  DisturbanceObserverConfig c{};
  EXPECT_TRUE(c.validate().ok());
  c.cutoff = 0.0F;
  EXPECT_EQ(c.validate().field, "cutoff");
  c = {};
  c.cutoff = 2000.0F;  // g ts = 2
  EXPECT_EQ(c.validate().field, "cutoff");
  c = {};
  c.nominal = -1.0F;
  EXPECT_EQ(c.validate().field, "nominal");
  c = {};
  c.sample_period = 0.0F;
  EXPECT_EQ(c.validate().field, "sample_period");
}

TEST(DobConfig, FixedPointRefusesCoefficientsItCannotResolve) {
  DisturbanceObserverConfig c{};
  c.nominal = 1.0e-5F;  // K = 1e-5 * 0.0488 / 1e-3 = 4.9e-4: 32 raw steps in Q16
  c.cutoff = 50.0F;
  DisturbanceObserver<float> df;
  DisturbanceObserver<Q16> dq;
  EXPECT_TRUE(df.configure(c).ok());
  EXPECT_EQ(dq.configure(c).field, "nominal");
  c = {};
  c.cutoff = 1.0F;  // 1 - a = 1e-3
  EXPECT_TRUE(df.configure(c).ok());
  EXPECT_EQ(dq.configure(c).field, "cutoff");
  // A refused set leaves the previous coefficients.
  EXPECT_NEAR(dq.alpha().to_double(), 1.0 - std::exp(-0.2), 1e-5);
}
