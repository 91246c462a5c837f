#include "control/kinematics/finger_kinematics.hpp"

#include <cmath>

#include "typed_scalar.hpp"

using namespace phalanx::control;
using namespace phalanx::test;

namespace {
constexpr double pi = 3.14159265358979323846;
template <class T>
Vec3<T> v3(double a, double b, double c) {
  return Vec3<T>(S<T>(a), S<T>(b), S<T>(c));
}
template <class T>
void expect_near(const Vec3<T>& a, const Vec3<T>& b, double e) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(D(a(i)), D(b(i)), e) << "component " << i;
}
}  // namespace

template <class T>
class Kinematics : public ::testing::Test {};
TYPED_TEST_SUITE(Kinematics, Scalars, ScalarNames);

TYPED_TEST(Kinematics, MotorToJointEquations) {
  using T = TypeParam;
  const double e = tol<T>(1e-7, 2e-5);
  // eq 1.1-1.3: dist = q1, abd = (q2 - q3)/2, flex = (q2 + q3)/2
  expect_near(motor_to_joint(v3<T>(0.3, 0.5, 0.1)), v3<T>(0.3, 0.2, 0.3), e);
  expect_near(joint_to_motor(v3<T>(0.3, 0.2, 0.3)), v3<T>(0.3, 0.5, 0.1), e);
  // Pure flexion: q2 and q3 move together; pure abduction: opposite.
  expect_near(joint_to_motor(v3<T>(0.0, 0.0, 0.4)), v3<T>(0.0, 0.4, 0.4), e);
  expect_near(joint_to_motor(v3<T>(0.0, 0.1, 0.0)), v3<T>(0.0, 0.1, -0.1), e);
}

TYPED_TEST(Kinematics, RoundTripsAreIdentity) {
  using T = TypeParam;
  const double e = tol<T>(1e-6, 3e-5);
  for (const auto& x : {v3<T>(0.3, 0.5, 0.1), v3<T>(-1.2, 0.7, 2.5), v3<T>(0.0, -0.35, 1.3)}) {
    expect_near(joint_to_motor(motor_to_joint(x)), x, e);
    expect_near(motor_to_joint(joint_to_motor(x)), x, e);
    expect_near(joint_torque_to_motor(motor_torque_to_joint(x)), x, e);
    expect_near(motor_torque_to_joint(joint_torque_to_motor(x)), x, e);
  }
  // T T^-1 = I on the basis: columns of the composed maps are unit vectors.
  for (int i = 0; i < 3; ++i) {
    Vec3<T> u = Vec3<T>::Zero();
    u(i) = T(1);
    expect_near(joint_to_motor(motor_to_joint(u)), u, 1e-9);
    expect_near(motor_torque_to_joint(joint_torque_to_motor(u)), u, 1e-9);
  }
}

TYPED_TEST(Kinematics, TorqueMapsConservePower) {
  using T = TypeParam;
  const Vec3<T> qdot = v3<T>(0.7, -1.1, 0.4);
  const Vec3<T> tau_joint = v3<T>(0.2, 0.5, -0.8);
  const Vec3<T> theta_dot = motor_to_joint(qdot);
  const Vec3<T> tau_motor = joint_torque_to_motor(tau_joint);
  double p_motor = 0.0, p_joint = 0.0;
  for (int i = 0; i < 3; ++i) {
    p_motor += D(tau_motor(i)) * D(qdot(i));
    p_joint += D(tau_joint(i)) * D(theta_dot(i));
  }
  EXPECT_NEAR(p_motor, p_joint, tol<T>(1e-6, 1e-4));
  // Values: tau_q2 = (abd + flex)/2, tau_q3 = (flex - abd)/2.
  expect_near(tau_motor, v3<T>(0.2, -0.15, -0.65), tol<T>(1e-7, 2e-5));
  expect_near(motor_torque_to_joint(v3<T>(0.2, -0.15, -0.65)), tau_joint, tol<T>(1e-7, 3e-5));
}

TYPED_TEST(Kinematics, ClassWithMotorRatio) {
  using T = TypeParam;
  FingerKinematics<T> k;
  const double e = tol<T>(1e-6, 3e-5);
  // Default: ratio 1, same as the free functions.
  expect_near(k.motor_to_joint(v3<T>(0.3, 0.5, 0.1)), v3<T>(0.3, 0.2, 0.3), e);
  FingerGeometryConfig c{};
  c.motor1_ratio = 2.0F;
  ASSERT_TRUE(k.configure(c).ok());
  expect_near(k.motor_to_joint(v3<T>(0.3, 0.5, 0.1)), v3<T>(0.6, 0.2, 0.3), e);
  expect_near(k.joint_to_motor(v3<T>(0.6, 0.2, 0.3)), v3<T>(0.3, 0.5, 0.1), e);
  expect_near(k.joint_torque_to_motor(v3<T>(0.1, 0.0, 0.0)), v3<T>(0.2, 0.0, 0.0), e);
  expect_near(k.motor_torque_to_joint(v3<T>(0.2, 0.0, 0.0)), v3<T>(0.1, 0.0, 0.0), e);
  const Vec3<T> x = v3<T>(-0.4, 0.3, 1.1);
  expect_near(k.joint_to_motor(k.motor_to_joint(x)), x, e);
  expect_near(k.motor_torque_to_joint(k.joint_torque_to_motor(x)), x, e);
  c.motor1_ratio = 0.0F;
  EXPECT_EQ(k.configure(c).field, "motor1_ratio");
  EXPECT_EQ(k.motor1_ratio(), S<T>(2.0));  // refused set changes nothing
}

TEST(FingertipFk, KnownPoses) {
  const FingerGeometryConfig g{};
  const double L = 0.105;
  auto p = fingertip_position(g, 0.0F, 0.0F, 0.0F);
  EXPECT_NEAR(static_cast<double>(p.x()), L, 1e-6);
  EXPECT_NEAR(static_cast<double>(p.y()), 0.0, 1e-7);
  EXPECT_NEAR(static_cast<double>(p.z()), 0.0, 1e-7);
  const auto pd = fingertip_position(g, 0.0, pi / 2, 0.0);  // flexed 90 deg: towards the palm (-z)
  EXPECT_NEAR(pd.x(), 0.0, 1e-9);
  EXPECT_NEAR(pd.z(), -L, 1e-9);
  const auto pa = fingertip_position(g, pi / 2, 0.0, 0.0);  // abducted 90 deg: +y
  EXPECT_NEAR(pa.x(), 0.0, 1e-9);
  EXPECT_NEAR(pa.y(), L, 1e-9);
  // dist 90 deg, coupling 1: PIP at 90, DIP at 180 -> (0.055 - 0.025, 0, -0.025)
  const auto pp = fingertip_position(g, 0.0, 0.0, pi / 2);
  EXPECT_NEAR(pp.x(), 0.03, 1e-7);
  EXPECT_NEAR(pp.z(), -0.025, 1e-7);
  // coupling 0: DIP stays straight -> (0.055, 0, -0.05)
  FingerGeometryConfig g0 = g;
  g0.distal_coupling = 0.0F;
  const auto p0 = fingertip_position(g0, 0.0, 0.0, pi / 2);
  EXPECT_NEAR(p0.x(), 0.055, 1e-7);
  EXPECT_NEAR(p0.z(), -0.05, 1e-7);
  // Abduction only turns the finger: distance from the base is kept.
  EXPECT_NEAR(fingertip_position(g, 0.3, 0.4, 0.5).norm(), fingertip_position(g, 0.0, 0.4, 0.5).norm(), 1e-9);
}

TEST(FingertipFk, JacobianMatchesCentralDifferences) {
  FingerGeometryConfig g{};
  g.distal_coupling = 0.8F;
  const double h = 1e-6;
  for (const auto& x :
       {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.2, 0.5, 0.7), Eigen::Vector3d(-0.3, 1.2, 0.3)}) {
    const Eigen::Matrix3d j = fingertip_jacobian(g, x(0), x(1), x(2));
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d xp = x, xm = x;
      xp(c) += h;
      xm(c) -= h;
      const Eigen::Vector3d col =
          (fingertip_position(g, xp(0), xp(1), xp(2)) - fingertip_position(g, xm(0), xm(1), xm(2))) / (2.0 * h);
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(j(r, c), col(r), 1e-8) << r << "," << c;
    }
    // The float instantiation agrees.
    const Eigen::Matrix3f jf =
        fingertip_jacobian(g, static_cast<float>(x(0)), static_cast<float>(x(1)), static_cast<float>(x(2)));
    EXPECT_LT((jf.cast<double>() - j).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(FingerGeometryConfig, Validation) {
  EXPECT_TRUE(FingerGeometryConfig{}.validate().ok());
  FingerGeometryConfig c{};
  c.proximal = -0.01F;
  EXPECT_EQ(c.validate().field, "proximal");
  c = {};
  c.distal = 0.0F;
  EXPECT_EQ(c.validate().field, "distal");
  c = {};
  c.distal_coupling = 3.0F;
  EXPECT_EQ(c.validate().field, "distal_coupling");
}
