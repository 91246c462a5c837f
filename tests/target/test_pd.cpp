// control/pd on target, float and Q16: the law kp e + kd edot.
#include "control/fixed/fixed.hpp"
#include "control/pd/pd_controller.hpp"
#include "tests/target/harness/ttest.hpp"

using phalanx::control::PdConfig;
using phalanx::control::PdController;
using phalanx::fixed::Q16;

namespace {
template <typename T>
double pd_out(float kp, float kd, float qr, float qdr, float q, float qd) {
  PdController<T> pd;
  if (!pd.configure(PdConfig{kp, kd}).ok()) return -1.0e9;
  volatile float v[4] = {qr, qdr, q, qd};
  return static_cast<double>(pd.update(T(v[0]), T(v[1]), T(v[2]), T(v[3])));
}
}  // namespace

TEST(pd_float_matches_the_law) {
  const double expected = 5.0 * (0.3 - 0.1) + 0.2 * (0.0 - 1.5);
  ASSERT_NEAR(pd_out<float>(5.0F, 0.2F, 0.3F, 0.0F, 0.1F, 1.5F), expected, 1e-6);
}

TEST(pd_q16_matches_float_within_lsb) {
  const double f = pd_out<float>(7.2F, 0.08F, -0.4F, 0.5F, 0.25F, -2.0F);
  const double q = pd_out<Q16>(7.2F, 0.08F, -0.4F, 0.5F, 0.25F, -2.0F);
  ASSERT_NEAR(q, f, 8.0 / 65536.0);  // gains and inputs each quantised to 1/2 LSB
}

TEST(pd_refuses_negative_gain) {
  PdController<float> pd;
  ASSERT_FALSE(pd.configure(PdConfig{-1.0F, 0.2F}).ok());
  ASSERT_EQ(pd.kp(), 5.0F);  // unchanged: the default
}
