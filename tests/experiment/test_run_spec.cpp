#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "host_tools/experiment/run_spec.hpp"

namespace ex = phalanx::experiment;

TEST(RunSpec, NamesRoundTrip) {
  for (const auto c : ex::kAllControllers) EXPECT_EQ(ex::from_string<ex::Controller>(ex::to_string(c)), c);
  for (const auto d : ex::kAllDirections) EXPECT_EQ(ex::from_string<ex::Direction>(ex::to_string(d)), d);
  for (const auto r : ex::kAllReferences) EXPECT_EQ(ex::from_string<ex::Reference>(ex::to_string(r)), r);
  for (const auto s : ex::kAllScalars) EXPECT_EQ(ex::from_string<ex::Scalar>(ex::to_string(s)), s);
  EXPECT_EQ(ex::to_string(ex::Controller::pd_fc), "pd_fc");
  EXPECT_EQ(ex::to_string(ex::Scalar::float32), "float");
  EXPECT_EQ(ex::to_string(ex::Scalar::fixed), "fixed");
  EXPECT_EQ(ex::to_string(ex::Reference::blended), "blended");
  EXPECT_EQ(ex::to_string(ex::Direction::h), "h");
}

TEST(RunSpec, UnknownNamesAreRefused) {
  EXPECT_FALSE(ex::from_string<ex::Controller>("PD").has_value());
  EXPECT_FALSE(ex::from_string<ex::Controller>("").has_value());
  EXPECT_FALSE(ex::from_string<ex::Direction>("i").has_value());
  EXPECT_FALSE(ex::from_string<ex::Scalar>("float32").has_value());
  EXPECT_FALSE(ex::from_string<ex::Reference>("ramp").has_value());
}

TEST(RunSpec, DirectionsAreUnitAndCrossIsOrthogonalPlus90) {
  for (const auto d : ex::kAllDirections) {
    const Eigen::Vector2d u = ex::direction_unit(d);
    const Eigen::Vector2d c = ex::cross_unit(d);
    EXPECT_NEAR(u.norm(), 1.0, 1e-15);
    EXPECT_NEAR(c.norm(), 1.0, 1e-15);
    EXPECT_NEAR(u.dot(c), 0.0, 1e-15);
    EXPECT_NEAR(u.x() * c.y() - u.y() * c.x(), 1.0, 1e-15);  // counter-clockwise: +90 deg
  }
}

TEST(RunSpec, Fig518Geometry) {
  // (abd, flex); q2 = flex + abd, q3 = flex - abd.
  auto q = [](ex::Direction d) {
    const Eigen::Vector2d u = ex::direction_unit(d);
    return Eigen::Vector2d(u.y() + u.x(), u.y() - u.x());
  };
  EXPECT_GT(ex::direction_unit(ex::Direction::a).y(), 0.99);   // flexion
  EXPECT_LT(ex::direction_unit(ex::Direction::b).y(), -0.99);  // extension
  EXPECT_GT(ex::direction_unit(ex::Direction::c).x(), 0.99);   // abduction
  EXPECT_LT(ex::direction_unit(ex::Direction::d).x(), -0.99);  // adduction
  EXPECT_NEAR(q(ex::Direction::e)(1), 0.0, 1e-15);             // q3 fixed
  EXPECT_GT(q(ex::Direction::e)(0), 0.0);                      // motor 2 forwards
  EXPECT_NEAR(q(ex::Direction::f)(1), 0.0, 1e-15);
  EXPECT_LT(q(ex::Direction::f)(0), 0.0);
  EXPECT_NEAR(q(ex::Direction::g)(0), 0.0, 1e-15);  // q2 fixed
  EXPECT_GT(q(ex::Direction::g)(1), 0.0);           // motor 3 forwards
  EXPECT_NEAR(q(ex::Direction::h)(0), 0.0, 1e-15);
  EXPECT_LT(q(ex::Direction::h)(1), 0.0);
  // A pure flexion command's cross axis is abduction (sign: rotate +90 deg).
  EXPECT_NEAR(ex::cross_unit(ex::Direction::a).x(), -1.0, 1e-15);
}

TEST(RunSpec, CommandedDisplacementAndNames) {
  ex::RunSpec s;
  s.direction = ex::Direction::e;
  s.amplitude_deg = 5;
  s.bandwidth_rad_s = 60;
  const Eigen::Vector2d d = ex::commanded_displacement_rad(s);
  EXPECT_NEAR(d.norm(), 5.0 * M_PI / 180.0, 1e-15);
  EXPECT_EQ(ex::run_name(s), "frs_fc-e-step-float-bw60-amp5");
  std::set<std::string> names;
  for (const auto c : ex::kAllControllers)
    for (const auto dir : ex::kAllDirections)
      for (const auto r : ex::kAllReferences)
        for (const auto sc : ex::kAllScalars) {
          ex::RunSpec k;
          k.controller = c;
          k.direction = dir;
          k.reference = r;
          k.scalar = sc;
          names.insert(ex::run_name(k));
        }
  EXPECT_EQ(names.size(), 128U);
}

TEST(RunSpec, HandTorqueIsASpringDamperFromTheHandPosition) {
  ex::RunSpec s;
  s.scenario = ex::Scenario::external_torque;
  s.hand_stiffness_nm_per_rad = 50.0;
  s.hand_damping_nms_per_rad = 0.5;
  s.hand_amplitude_deg = 5.0;
  s.hand_frequency_hz = 0.5;
  s.move_start_s = 0.5;
  // t = 1.0 s: a quarter period after the start, the hand is at +5 deg = 0.0872665 rad.
  EXPECT_NEAR(ex::hand_position_rad(s, 1.0), 0.0872665, 1e-6);
  // Finger at 0.02 rad moving at 0.1 rad/s: 50 (0.0872665 - 0.02) - 0.5 x 0.1 = 3.313325 N m.
  EXPECT_NEAR(ex::hand_torque_nm(s, 1.0, 0.02, 0.1), 3.313325, 1e-5);
  // Before the hand grips, and in the tracking scenario: no torque.
  EXPECT_EQ(ex::hand_torque_nm(s, 0.4, 0.02, 0.1), 0.0);
  s.scenario = ex::Scenario::tracking;
  EXPECT_EQ(ex::hand_torque_nm(s, 1.0, 0.02, 0.1), 0.0);
}
