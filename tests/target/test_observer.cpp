// control/observer on target: a constant disturbance on a pure inertia is
// estimated: with this sign convention the DOB converges to -d (the torque
// that cancels it), in float and in Q16.
#include "control/fixed/fixed.hpp"
#include "control/observer/disturbance_observer.hpp"
#include "tests/target/harness/ttest.hpp"

namespace pc = phalanx::control;
using phalanx::fixed::Q16;

namespace {
// Plant J qddot = u + d, u = 0: qdot grows by d ts / J each period.
template <typename T>
double estimate_after(int periods) {
  pc::DisturbanceObserver<T> dob;
  pc::DisturbanceObserverConfig cfg;  // g 200 rad/s, J 2e-3, ts 1 ms
  if (!dob.configure(cfg).ok()) return -1.0e9;
  const double d = 0.01;
  double qdot = 0.0;
  dob.reset(T(0.0F));
  for (int k = 0; k < periods; ++k) {
    qdot += d * 1.0e-3 / 2.0e-3;
    (void)dob.update(T(0.0F), T(static_cast<float>(qdot)));
  }
  return static_cast<double>(dob.estimate());
}
}  // namespace

TEST(dob_converges_float) { ASSERT_NEAR(estimate_after<float>(100), -0.01, 1e-4); }

TEST(dob_q16_follows_float) { ASSERT_NEAR(estimate_after<Q16>(100), estimate_after<float>(100), 2e-3); }
