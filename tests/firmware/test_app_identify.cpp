// The identification sequence (SPEC §2.2) end to end on the simulated finger.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "app_test_support.hpp"

namespace phalanx::test {
namespace {

constexpr double kPi = 3.14159265358979;

struct RunStats {
  double mean_v = 0.0;
  double max_dev = 0.0;
  double mean_duty = 0.0;
};

template <class Log>
RunStats stats(const Log& log, std::size_t r) {
  RunStats s;
  const std::size_t n = log.run_size(r);
  for (std::size_t i = 0; i < n; ++i) {
    s.mean_v += static_cast<double>(log.velocity(log.run_begin(r) + i));
    s.mean_duty += static_cast<double>(log.duty(log.run_begin(r) + i));
  }
  s.mean_v /= static_cast<double>(n);
  s.mean_duty /= static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.max_dev = std::max(s.max_dev, std::abs(static_cast<double>(log.velocity(log.run_begin(r) + i)) -
                                             static_cast<double>(log.run_velocity(r))));
  }
  return s;
}

template <typename Scalar>
void identify_motor(std::uint8_t motor, double expected_span) {
  board::host_sim::BasicHostSim<Scalar> sim;
  (void)sim.boot();
  sim.run(2);
  sim.set_keepalive(5);  // the host keeps sending heartbeats
  const FirmwareParams& p = sim.app().active_parameters();
  const Eigen::Vector3d hold_start = sim.plant().truth().q;
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::identify, motor)).ok());
  sim.run(2);
  ASSERT_EQ(sim.app().mode(), Mode::identify);
  double max_hold_error = 0.0;
  const std::uint64_t ran = sim.run_until(
      [&] {
        for (int j = 0; j < 3; ++j) {
          if (j != motor) max_hold_error = std::max(max_hold_error, std::abs(sim.plant().truth().q(j) - hold_start(j)));
        }
        return sim.app().mode() != Mode::identify;
      },
      200000);
  ASSERT_EQ(sim.app().mode(), Mode::idle)
      << to_string(sim.app().fault()) << " / " << firmware::to_string(sim.app().identification().error());
  EXPECT_FALSE(sim.io().outputs_enabled());
  const auto& log = sim.app().identification_log();
  const auto n = static_cast<std::size_t>(p.identify.samples_per_run);
  EXPECT_EQ(log.motor(), motor);
  EXPECT_EQ(log.samples_per_run(), n);
  const auto m_inertia = static_cast<std::size_t>(p.identify.inertia_samples);
  EXPECT_EQ(log.size(), n * firmware::kIdRuns + m_inertia);  // the inertia segment follows the runs
  EXPECT_EQ(log.run_size(firmware::kIdInertiaRun), m_inertia);
  EXPECT_EQ(log.run_begin(firmware::kIdInertiaRun), n * firmware::kIdRuns);
  // The limits found are the plant's stops (as the motor sees them), plus
  // what the held motor yields at each end under the search's push
  // (search_pwm_max 0.45: kt 0.45 = 1.35 N m against hold_kp 20 N m/rad,
  // measured 0.039 rad on the span; 0.01 with the old 0.35).
  const double span = static_cast<double>(log.q_max() - log.q_min());
  EXPECT_NEAR(span, expected_span, 0.045);
  const double usable = span - 2.0 * static_cast<double>(p.identify.margin);
  const double v100 =
      std::min(usable / static_cast<double>(p.identify.window_time), static_cast<double>(p.identify.velocity_cap));
  EXPECT_NEAR(static_cast<double>(log.v100()), v100, 0.01 * v100);
  std::printf(
      "[identify] motor %u: %.1f s simulated, q_min %.4f q_max %.4f rad, v100 %.4f rad/s, N %zu, "
      "hold error of the others %.4f rad\n",
      motor, static_cast<double>(ran) * sim.period_s(), static_cast<double>(log.q_min()),
      static_cast<double>(log.q_max()), static_cast<double>(log.v100()), n, max_hold_error);
  EXPECT_LT(max_hold_error, 0.02);
  for (std::size_t r = 0; r < firmware::kIdRuns; ++r) {
    EXPECT_EQ(log.run_size(r), n) << "run " << r;  // equal samples per level and direction
    const double level = 0.25 * static_cast<double>(r / 2 + 1) * static_cast<double>(log.v100());
    EXPECT_NEAR(static_cast<double>(log.run_velocity(r)), (r % 2 == 0 ? -level : level), 1e-3 * level + 1e-4);
    const RunStats s = stats(log, r);
    std::printf("[identify]   run %zu: v_cmd %+.4f mean_v %+.4f (%.1f %%) max |v - v_cmd| %.4f mean duty %+.4f\n", r,
                static_cast<double>(log.run_velocity(r)), s.mean_v,
                100.0 * (s.mean_v - static_cast<double>(log.run_velocity(r))) / level, s.max_dev, s.mean_duty);
    EXPECT_NEAR(s.mean_v, static_cast<double>(log.run_velocity(r)), 0.05 * level) << "run " << r;
    // Single samples: the fits use each sample's measured velocity, so what
    // counts is the mean above; with settle_time 0.1 s a slow level's
    // samples still deviate by up to 0.18 rad/s (28 % of 0.65 rad/s) from
    // ripple and stiction against the velocity PD.
    EXPECT_LT(s.max_dev, 0.35 * level) << "run " << r;
    // Duty against the motion (friction): same sign as the velocity.
    EXPECT_GT(s.mean_duty * s.mean_v, 0.0);
  }
}

// Motor 2 (q2) alone, q3 held: the abduction stops (+-20 deg) bound it,
// q2 - q3 = 2 abd, so the span is 80 deg.
TEST(AppIdentify, Motor2EndToEndFloat) { identify_motor<float>(1, 80.0 * kPi / 180.0); }
TEST(AppIdentify, Motor3EndToEndFloat) { identify_motor<float>(2, 80.0 * kPi / 180.0); }
// Motor 1 (distal, 1:1): 0..75 deg.
TEST(AppIdentify, Motor1EndToEndFloat) { identify_motor<float>(0, 75.0 * kPi / 180.0); }
TEST(AppIdentify, Motor2EndToEndFixedPoint) { identify_motor<fixed::Q16>(1, 80.0 * kPi / 180.0); }

TEST(AppIdentify, HeartbeatLossAbortsIntoTheSafeState) {
  HostSim sim;
  boot_to_idle(sim);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::identify, 1)).ok());
  sim.run(100);
  EXPECT_EQ(sim.app().mode(), Mode::fault);
  EXPECT_EQ(sim.app().fault(), FaultReason::heartbeat_timeout);
  EXPECT_FALSE(sim.io().outputs_enabled());
  EXPECT_EQ(sim.app().identification().error(), firmware::IdError::aborted);
}

TEST(AppIdentify, IdleAbortsAndAStuckMotorFailsWithAReason) {
  HostSim sim;
  boot_to_idle(sim);
  sim.set_keepalive(5);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::identify, 1)).ok());
  sim.run(500);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::idle)).ok());
  sim.run(1);
  EXPECT_EQ(sim.app().mode(), Mode::idle);
  EXPECT_EQ(sim.app().identification().error(), firmware::IdError::aborted);
  // A search that never stalls (velocity reading kept moving by an offset
  // that grows? simpler: a timeout shorter than the travel).
  FirmwareParams p{};
  p.identify.search_timeout = 0.2F;
  ASSERT_TRUE(sim.commit(p).ok());
  sim.run(1);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::identify, 1)).ok());
  sim.run(1000);
  EXPECT_EQ(sim.app().mode(), Mode::fault);
  EXPECT_EQ(sim.app().fault(), FaultReason::identification_failed);
  EXPECT_EQ(sim.app().status().id_error, firmware::IdError::limit_not_found);
}

}  // namespace
}  // namespace phalanx::test
