// control/kinematics on target: the motor <-> joint maps invert each other
// (float exactly for these values, Q16 to the LSB).
#include "control/finger/finger_types.hpp"
#include "control/fixed/eigen_support.hpp"
#include "control/kinematics/finger_kinematics.hpp"
#include "tests/target/harness/ttest.hpp"

namespace pc = phalanx::control;
using phalanx::fixed::Q16;

TEST(kinematics_round_trip_float) {
  volatile float a = 0.25F, b = -0.5F, c = 1.0F;
  const pc::Vec3<float> q(static_cast<float>(a), static_cast<float>(b), static_cast<float>(c));
  const pc::Vec3<float> back = pc::joint_to_motor(pc::motor_to_joint(q));
  for (int i = 0; i < 3; ++i) ASSERT_NEAR(back(i), q(i), 1e-6);
  const pc::Vec3<float> theta = pc::motor_to_joint(q);
  ASSERT_NEAR(theta(1), 0.5 * (-0.5 - 1.0), 1e-6);
  ASSERT_NEAR(theta(2), 0.5 * (-0.5 + 1.0), 1e-6);
}

TEST(kinematics_round_trip_q16) {
  volatile std::int32_t r[3] = {Q16(0.25).raw(), Q16(-0.5).raw(), Q16(1.0).raw()};
  const pc::Vec3<Q16> q(Q16::from_raw(r[0]), Q16::from_raw(r[1]), Q16::from_raw(r[2]));
  const pc::Vec3<Q16> back = pc::joint_to_motor(pc::motor_to_joint(q));
  for (int i = 0; i < 3; ++i) ASSERT_NEAR(back(i), q(i), 2.0 / 65536.0);
}
