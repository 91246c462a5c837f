// The admittance study (host_tools/experiment/admittance_study.hpp): its
// criteria on made-up traces (an ideal spring, an oscillating finger, a
// finger that pushes the hand away), and the study in closed loop on the
// default finger (realistic drive on, as the experiment runs it) with the joint
// torque sensor noise on.
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "board/sim/plant_params.hpp"
#include "host_tools/experiment/admittance_study.hpp"
#include "host_tools/experiment/closed_loop.hpp"

namespace ex = phalanx::experiment;

namespace {

constexpr double kDt = 1e-3;

// A finger along flexion whose deflection is x(t) = f(t, hand position).
template <class F>
ex::RunTrace fake_trace(const ex::RunSpec& s, F x_of) {
  ex::RunTrace tr;
  tr.dt = kDt;
  tr.start = Eigen::Vector2d(0.0, 0.5);
  const auto n = static_cast<std::size_t>(std::llround(s.duration_s / kDt));
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * kDt;
    const double x = x_of(t, ex::hand_position_rad(s, t));
    tr.t.push_back(t);
    tr.theta_ref.push_back(tr.start);
    tr.theta.push_back(tr.start + Eigen::Vector2d(0.0, x));
    tr.q.push_back(Eigen::Vector3d::Zero());
    tr.tau_cmd.push_back(Eigen::Vector3d::Zero());
    tr.tau_friction.push_back(Eigen::Vector3d::Zero());
    tr.tau_dob.push_back(Eigen::Vector3d::Zero());
    tr.saturated.push_back(0);
  }
  return tr;
}

}  // namespace

TEST(AdmittanceStudy, AnIdealSpringIsStablePassiveAndExact) {
  // Without the grip's damper: a prescribed x = share h is then exactly the
  // spring's response (with it, the damper's force would move a real spring).
  ex::AdmittanceStudyOptions o;
  o.hand_damping_nms_per_rad = 0.0;
  const double k = 5.0;
  const ex::RunSpec s = ex::admittance_push_spec(o, k, ex::Scalar::float32);
  const double share = o.hand_stiffness_nm_per_rad / (o.hand_stiffness_nm_per_rad + k);
  const ex::AdmittancePoint p = ex::admittance_point(o, s, fake_trace(s, [&](double, double h) { return share * h; }));
  EXPECT_TRUE(p.stable);
  EXPECT_TRUE(p.passive);
  EXPECT_NEAR(p.deflection_deg, p.ideal_deflection_deg, 1e-6);
  // The grip's damper (d xdot) is zero in the hold: the spring alone.
  EXPECT_NEAR(p.realised_stiffness_nm_per_rad, k, 1e-6 * k);
  EXPECT_NEAR(p.stiffness_error_pct, 0.0, 1e-4);
  EXPECT_GT(p.max_energy_j, 0.0);
  EXPECT_GE(p.min_energy_j, -0.01 * p.max_energy_j);  // the sum's discretisation only
  EXPECT_LT(p.final_deflection_deg, 1e-9);
}

TEST(AdmittanceStudy, AnOscillatingFingerIsNotStable) {
  const ex::AdmittanceStudyOptions o;
  const ex::RunSpec s = ex::admittance_push_spec(o, 5.0, ex::Scalar::float32);
  constexpr double kWobble_rad = 0.02;  // 1.1 deg at 30 Hz on a 4.5 deg deflection: 25 %
  constexpr double kHz = 30.0;
  const ex::AdmittancePoint p =
      ex::admittance_point(o, s, fake_trace(s, [&](double t, double h) {
                             return 0.9 * h + (h > 0 ? kWobble_rad * std::sin(2 * std::numbers::pi * kHz * t) : 0.0);
                           }));
  EXPECT_FALSE(p.stable);
  EXPECT_GT(p.hold_ripple_deg, 1.0);
}

TEST(AdmittanceStudy, AFingerThatPushesTheHandAwayIsNotPassive) {
  const ex::AdmittanceStudyOptions o;
  const ex::RunSpec s = ex::admittance_push_spec(o, 5.0, ex::Scalar::float32);
  // The finger moves against the hand's push by more than the hand moves:
  // the grip's spring is stretched the other way and the hand's work on the
  // finger goes negative from the start.
  const ex::AdmittancePoint p = ex::admittance_point(o, s, fake_trace(s, [](double, double h) { return -0.5 * h; }));
  EXPECT_FALSE(p.passive);
  EXPECT_LT(p.min_energy_j, 0.0);
}

TEST(AdmittanceStudy, TheRangeIsTheContiguousGoodRunAroundTheDefault) {
  ex::AdmittanceStudy s;
  for (const double k : {0.5, 1.0, 2.0, 5.0, 10.0, 20.0}) {
    ex::AdmittancePoint p;
    p.stiffness_nm_per_rad = k;
    p.ran = true;
    p.stable = k != 0.5;
    p.passive = k != 20.0;
    p.stiffness_error_pct = k == 2.0 ? -7.0 : 1.0;
    s.sweep.push_back(p);
  }
  ex::find_admittance_range(s);
  ASSERT_TRUE(s.range_found);
  EXPECT_DOUBLE_EQ(s.range_min_nm_per_rad, 1.0);
  EXPECT_DOUBLE_EQ(s.range_max_nm_per_rad, 10.0);
  EXPECT_DOUBLE_EQ(s.worst_error_in_range_pct, 7.0);
  s.sweep[3].passive = false;  // the default itself fails: no range
  ex::find_admittance_range(s);
  EXPECT_FALSE(s.range_found);
}

// The gate of issue 9's admittance item: on the default finger (realistic
// drive, the torque sensor noise on) every stiffness from 1 to 50 N m/rad is
// stable, passive, unsaturated and renders its stiffness within 5 %, and the
// range found around the default covers 1 .. 50. Measured with the virtual
// damping (0.7 N m s/rad, control/admittance/admittance.hpp), float: error
// -2.2 % (k 1), +0.4 (2), +0.3 (5), -0.2 (10), -0.0 (50), all passive.
// Without it (damping 0: the fixed 50 rad/s cut-off) k = 1 .. 10 oscillate
// and are not passive (the next test).
TEST(AdmittanceStudy, ClosedLoopOnTheDefaultFingerWithSensorNoise) {
  ex::AdmittanceStudyOptions o;
  o.stiffness_nm_per_rad = {1.0, 2.0, 5.0, 10.0, 50.0};
  const phalanx::sim::PlantParams plant = phalanx::sim::realistic_plant_params();
  ASSERT_GT(plant.sensors.torque_noise_std, 0.0);
  const phalanx::control::FingerControllerConfig base = ex::thumb_controller_defaults();
  ASSERT_GT(base.admittance.damping, 0.0F);
  const ex::AdmittanceStudy st = ex::run_admittance_study(
      o, [&](const ex::RunSpec& s) { return ex::run_closed_loop(s, plant, base); }, 2, plant.sensors.torque_noise_std);
  ASSERT_EQ(st.sweep.size(), 5U);
  constexpr double kMaxErrorPct = 5.0;
  for (const ex::AdmittancePoint& p : st.sweep) {
    ASSERT_TRUE(p.ran) << p.error;
    std::printf("k %g: realised %.4f (%+.2f %%), passive %d, stable %d, saturated %d, min W %.5f J, max W %.5f J\n",
                p.stiffness_nm_per_rad, p.realised_stiffness_nm_per_rad, p.stiffness_error_pct, p.passive ? 1 : 0,
                p.stable ? 1 : 0, p.saturated ? 1 : 0, p.min_energy_j, p.max_energy_j);
    EXPECT_TRUE(p.stable) << "k " << p.stiffness_nm_per_rad << ": ripple " << p.hold_ripple_deg;
    EXPECT_TRUE(p.passive) << "k " << p.stiffness_nm_per_rad << ": min W " << p.min_energy_j;
    EXPECT_FALSE(p.saturated) << "k " << p.stiffness_nm_per_rad;
    EXPECT_LT(std::abs(p.stiffness_error_pct), kMaxErrorPct) << "k " << p.stiffness_nm_per_rad;
  }
  ASSERT_TRUE(st.range_found);
  EXPECT_LE(st.range_min_nm_per_rad, 1.0);
  EXPECT_GE(st.range_max_nm_per_rad, 50.0);
  ASSERT_TRUE(st.push_fixed.ran) << st.push_fixed.error;
  EXPECT_TRUE(st.push_fixed.passive);
  EXPECT_NEAR(st.push_fixed.deflection_deg, st.sweep[2].deflection_deg, 0.05);
}

// The criterion can fail on the real loop: the fixed cut-off of before
// (damping 0) against the same grip. Measured: k = 1 and 5 limit-cycle near
// the Nyquist rate, the drive saturated, min W -0.78 and -2.0 J.
TEST(AdmittanceStudy, WithoutTheVirtualDampingSoftSettingsAreNotPassive) {
  ex::AdmittanceStudyOptions o;
  o.stiffness_nm_per_rad = {1.0, 5.0};
  const phalanx::sim::PlantParams plant = phalanx::sim::realistic_plant_params();
  phalanx::control::FingerControllerConfig base = ex::thumb_controller_defaults();
  base.admittance.damping = 0.0F;
  const ex::AdmittanceStudy st = ex::run_admittance_study(
      o, [&](const ex::RunSpec& s) { return ex::run_closed_loop(s, plant, base); }, 2, plant.sensors.torque_noise_std);
  for (const ex::AdmittancePoint& p : st.sweep) {
    ASSERT_TRUE(p.ran) << p.error;
    EXPECT_FALSE(p.passive) << "k " << p.stiffness_nm_per_rad;
  }
  EXPECT_FALSE(st.range_found);
}
