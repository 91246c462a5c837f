// control/friction models on target: float against the formula, Q16 against float.
#include "control/fixed/fixed.hpp"
#include "control/friction/friction_models.hpp"
#include "tests/target/harness/ttest.hpp"

namespace pc = phalanx::control;
using phalanx::fixed::Q16;

TEST(coulomb_viscous_float_and_q16) {
  volatile float v = -0.8F;
  const float f = pc::coulomb_viscous(static_cast<float>(v), 0.01F, 0.02F);
  ASSERT_NEAR(f, 0.01 * -0.8 - 0.02, 1e-7);
  const Q16 q = pc::coulomb_viscous(Q16(static_cast<float>(v)), Q16(0.01F), Q16(0.02F));
  ASSERT_NEAR(q, f, 3.0 / 65536.0);
  ASSERT_EQ(pc::coulomb_viscous(0.0F, 0.01F, 0.02F), 0.0F);  // sign(0) = 0
}

TEST(stribeck_float_and_q16) {
  volatile float v = 0.3F;
  const float f = pc::stribeck(static_cast<float>(v), 0.01F, 0.02F, 0.05F, 2.0F);
  // b v + c + (tau_s - c) exp(-c_w v) = 0.003 + 0.02 + 0.03 exp(-0.6)
  ASSERT_NEAR(f, 0.003 + 0.02 + 0.03 * 0.54881164, 1e-6);
  const Q16 q = pc::stribeck(Q16(static_cast<float>(v)), Q16(0.01F), Q16(0.02F), Q16(0.05F), Q16(2.0F));
  ASSERT_NEAR(q, f, 4.0 / 65536.0);
}
