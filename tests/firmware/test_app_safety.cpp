// Safety reactions of the finger application on the host simulation: each
// reaches the safe state (outputs off) within its configured time, measured
// in simulated loop periods. Reaction times are printed (RecordProperty and
// stdout) for the record.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app_test_support.hpp"
#include "control/kinematics/finger_kinematics.hpp"

namespace phalanx::test {
namespace {

std::uint32_t cycles_of(float seconds, const FirmwareParams& p) {
  return firmware::cycles_for(seconds, 1.0F / p.loop.rate_hz, 0);
}

void record(const char* what, std::uint64_t measured, std::uint64_t bound) {
  std::printf("[reaction] %s: %llu periods (bound %llu)\n", what, static_cast<unsigned long long>(measured),
              static_cast<unsigned long long>(bound));
  testing::Test::RecordProperty(what, static_cast<int>(measured));
}

/// In run, holding where it is, keep-alive on.
void to_run(HostSim& sim) {
  boot_to_idle(sim);
  sim.set_keepalive(5);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.run(50);
  ASSERT_EQ(sim.app().mode(), Mode::run);
  ASSERT_TRUE(sim.io().outputs_enabled());
}

TEST(AppSafety, HeartbeatLossReachesTheSafeStateWithinTheTimeout) {
  for (const float rate : {1000.0F, 10000.0F}) {
    HostSim sim;
    (void)sim.boot();
    ASSERT_TRUE(sim.store(firmware::params_at_rate(FirmwareParams{}, rate)).ok());
    (void)sim.power_cycle();
    const FirmwareParams& p = sim.app().active_parameters();
    ASSERT_EQ(p.loop.rate_hz, rate);
    ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
    sim.run(1);
    // The host sends heartbeats by hand, one every 5 cycles, then stops.
    for (int k = 0; k < 200; ++k) {
      if (k % 5 == 0) {
        ASSERT_TRUE(sim.submit(Command::heartbeat()).ok());
      }
      sim.cycle();  // the cycle that takes the last heartbeat is the last of these
    }
    for (int k = 0; k < 4; ++k) sim.cycle();  // k = 199 was not a heartbeat cycle: 195 was
    ASSERT_EQ(sim.app().mode(), Mode::run);
    const std::uint64_t since_last = 4 + 4;  // cycles after the one that took the heartbeat (195)
    const std::uint64_t n = cycles_until_outputs_off(sim, 1000);
    const std::uint64_t measured = since_last + n;  // periods from the heartbeat's cycle to the one that switched off
    const std::uint32_t bound = cycles_of(p.safety.heartbeat_timeout, p);
    record(rate == 1000.0F ? "heartbeat_timeout_1kHz" : "heartbeat_timeout_10kHz", measured, bound);
    EXPECT_EQ(sim.app().fault(), FaultReason::heartbeat_timeout);
    EXPECT_LE(measured, bound);
    EXPECT_EQ(measured, bound);  // and not earlier than configured
    EXPECT_EQ(sim.io().duty(), Eigen::Vector3d::Zero());
  }
}

TEST(AppSafety, ConfiguredHeartbeatTimeoutIsUsed) {
  HostSim sim;
  (void)sim.boot();
  FirmwareParams p{};
  p.safety.heartbeat_timeout = 0.05F;
  ASSERT_TRUE(sim.store(p).ok());
  (void)sim.power_cycle();
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.cycle();  // takes the command: the last one
  const std::uint64_t n = cycles_until_outputs_off(sim, 1000);
  record("heartbeat_timeout_50ms", n, 50);
  EXPECT_EQ(n, 50U);
  EXPECT_EQ(sim.app().fault(), FaultReason::heartbeat_timeout);
}

// A person pushes the finger beyond its flexion range (the plant's stop is
// further out than the configured range, and the push is more than the
// motors can hold).
TEST(AppSafety, JointLimitViolationReachesTheSafeState) {
  board::host_sim::HostSimOptions o;
  o.plant.stops.flex_max = 100.0 * 3.14159265358979 / 180.0;
  o.start_theta = Eigen::Vector3d(0.6544985, 0.0, 1.2);
  HostSim sim(o);
  (void)sim.boot();
  FirmwareParams p{};
  p.safety.torque_tolerance = 4.0F;  // the push itself must not trip torque_limit first
  p.safety.torque_sensor_range = 20.0F;
  p.controller.limits.velocity_max = 20.0F;
  ASSERT_TRUE(sim.store(p).ok());
  (void)sim.power_cycle();
  sim.set_keepalive(5);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.run(20);
  sim.plant().set_external_torque(Eigen::Vector3d(0.0, 0.0, 7.0));
  const double limit = static_cast<double>(p.controller.limits.flex_max + p.safety.joint_range_tolerance);
  // First cycle whose sample shows the joint beyond range + tolerance.
  std::int64_t first = -1;
  std::uint64_t k = 0;
  while (sim.io().outputs_enabled() && k < 5000) {
    const double flex_read = control::motor_to_joint(sim.plant().sense().q).operator()(2);
    if (first < 0 && flex_read > limit) first = static_cast<std::int64_t>(k);
    sim.cycle();
    ++k;
  }
  ASSERT_GE(first, 0);
  EXPECT_EQ(sim.app().fault(), FaultReason::joint_limit);
  const auto measured = static_cast<std::uint64_t>(static_cast<std::int64_t>(k) - 1 - first);
  const std::uint32_t bound = cycles_of(p.safety.debounce_time, p);
  record("joint_limit", measured, bound);
  EXPECT_LE(measured, bound);
}

// Velocity limit. What the safety function must do: when the MEASURED joint
// velocity exceeds velocity_max x velocity_tolerance for longer than the
// debounce, reach the safe state, whatever moves the joint. A reference
// step no longer does (run references are rate-limited to velocity_max,
// finger_app.hpp "Reference shaping": the next test), so the violation comes
// from outside, as a collision or a hand yanking the finger would: a push on
// the flexion joint beyond what the motors hold, with the finger holding its
// pose in run. (The torque checks are widened so that the push itself does
// not trip torque_limit first, as in the joint-limit test.)
TEST(AppSafety, VelocityLimitViolationReachesTheSafeState) {
  HostSim sim;
  (void)sim.boot();
  FirmwareParams p{};
  p.controller.limits.velocity_max = 0.5F;
  p.safety.torque_tolerance = 4.0F;
  p.safety.torque_sensor_range = 20.0F;
  ASSERT_TRUE(sim.store(p).ok());
  (void)sim.power_cycle();
  sim.set_keepalive(5);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.run(20);
  ASSERT_EQ(sim.app().mode(), Mode::run);
  sim.plant().set_external_torque(Eigen::Vector3d(0.0, 0.0, 7.0));
  const double vmax = static_cast<double>(p.controller.limits.velocity_max * p.safety.velocity_tolerance);
  std::int64_t first = -1;
  std::uint64_t k = 0;
  while (sim.io().outputs_enabled() && k < 5000) {
    const Eigen::Vector3d thd = control::motor_to_joint(sim.plant().sense().qdot);
    if (first < 0 && thd.cwiseAbs().maxCoeff() > vmax) first = static_cast<std::int64_t>(k);
    sim.cycle();
    ++k;
  }
  ASSERT_GE(first, 0);
  EXPECT_EQ(sim.app().fault(), FaultReason::velocity_limit);
  const auto measured = static_cast<std::uint64_t>(static_cast<std::int64_t>(k) - 1 - first);
  const std::uint32_t bound = cycles_of(p.safety.debounce_time, p);
  record("velocity_limit", measured, bound);
  EXPECT_LE(measured, bound);
}

// The shaping half: a big step command (0.4 rad of flexion at velocity_max
// 1 rad/s, a jump the finger would follow far too fast) is a ramp at
// velocity_max: the application's reference never moves faster than the
// limit, the measured velocity stays under velocity_max x velocity_tolerance,
// nothing faults, and the finger arrives. Measured: the finger lags the
// ramp's start and catches up at up to 1.18 rad/s (18 % over; 13 % at
// 2 rad/s; at 0.5 rad/s, where stiction dominates, 26 %: more than the
// default tolerance of 25 %, see finger_app.hpp). Without the limiter the
// same step faults with velocity_limit in its seventh cycle.
TEST(AppSafety, AStepCommandIsRampedAtTheVelocityLimitAndDoesNotTrip) {
  HostSim sim;
  (void)sim.boot();
  FirmwareParams p{};
  p.controller.limits.velocity_max = 1.0F;
  const double step = 0.4;  // rad
  ASSERT_TRUE(sim.store(p).ok());
  (void)sim.power_cycle();
  sim.set_keepalive(5);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.run(20);
  const auto th = sim.plant().truth().theta;
  const double target = th(2) + step;
  ASSERT_TRUE(sim.submit(Command::reference(static_cast<float>(th(0)), 0.0F, static_cast<float>(target))).ok());
  const double v_ref_max = static_cast<double>(p.controller.limits.velocity_max);
  const double v_trip = v_ref_max * static_cast<double>(p.safety.velocity_tolerance);
  const double rate = static_cast<double>(p.loop.rate_hz);
  double prev = static_cast<double>(sim.app().reference().theta(2));
  double ref_speed = 0;
  double measured_speed = 0;
  const auto cycles = static_cast<int>(1.5 * step / v_ref_max * rate);  // the ramp takes 0.4 s; 0.6 s
  for (int k = 0; k < cycles; ++k) {
    sim.cycle();
    ASSERT_EQ(sim.app().mode(), Mode::run) << "cycle " << k << ": " << to_string(sim.app().fault());
    const double r = static_cast<double>(sim.app().reference().theta(2));
    ref_speed = std::max(ref_speed, std::abs(r - prev) * rate);
    prev = r;
    measured_speed = std::max(measured_speed, control::motor_to_joint(sim.plant().sense().qdot).cwiseAbs().maxCoeff());
  }
  std::printf(
      "[shaping] %.1f rad step at velocity_max %.2f rad/s: reference speed %.4f, measured %.4f (trips at %.4f)\n", step,
      v_ref_max, ref_speed, measured_speed, v_trip);
  EXPECT_LE(ref_speed, v_ref_max * (1.0 + 1e-4));
  EXPECT_LT(measured_speed, v_trip);
  EXPECT_NEAR(sim.plant().truth().theta(2), target, 0.2 * 3.14159265358979 / 180.0);
}

/// Injects a sensor fault before a cycle; returns the periods from the first
/// sample that shows it to the cycle that switched the outputs off.
template <class Inject>
std::uint64_t reaction_to(HostSim& sim, Inject inject) {
  inject(sim.io().faults());
  const std::uint64_t n = cycles_until_outputs_off(sim, 5000);
  return n - 1;  // the first sample showing it is that of the first cycle run
}

TEST(AppSafety, TorqueSensorOutOfRangeReachesTheSafeState) {
  HostSim sim;
  to_run(sim);
  const FirmwareParams& p = sim.app().active_parameters();
  const auto measured = reaction_to(sim, [](sim::InjectedFaults& f) { f.torque_offset(1) = 15.0; });
  EXPECT_EQ(sim.app().fault(), FaultReason::sensor_torque_range);
  const std::uint32_t bound = cycles_of(p.safety.debounce_time, p);
  record("sensor_torque_range", measured, bound);
  EXPECT_LE(measured, bound);
}

TEST(AppSafety, PositionSensorOutOfRangeReachesTheSafeState) {
  HostSim sim;
  to_run(sim);
  const FirmwareParams& p = sim.app().active_parameters();
  const auto measured = reaction_to(sim, [](sim::InjectedFaults& f) { f.position_offset(0) = 1.5; });
  EXPECT_EQ(sim.app().fault(), FaultReason::sensor_position_range);
  const std::uint32_t bound = cycles_of(p.safety.debounce_time, p);
  record("sensor_position_range", measured, bound);
  EXPECT_LE(measured, bound);
}

TEST(AppSafety, OverTemperatureReachesTheSafeState) {
  HostSim sim;
  to_run(sim);
  const FirmwareParams& p = sim.app().active_parameters();
  const auto measured = reaction_to(sim, [](sim::InjectedFaults& f) { f.temperature_offset(2) = 70.0; });
  EXPECT_EQ(sim.app().fault(), FaultReason::over_temperature);
  record("over_temperature", measured, cycles_of(p.safety.debounce_time, p));
  EXPECT_LE(measured, cycles_of(p.safety.debounce_time, p));
}

TEST(AppSafety, ImplausibleTemperatureIsASensorFault) {
  HostSim sim;
  to_run(sim);
  (void)reaction_to(sim, [](sim::InjectedFaults& f) { f.temperature_offset(0) = -100.0; });
  EXPECT_EQ(sim.app().fault(), FaultReason::sensor_temperature_range);
}

// A frozen encoder on motor 2 while the controller is asked to move: the
// effort rises, the position reading does not, the torque sensors carry no
// load.
TEST(AppSafety, StuckPositionSensorReachesTheSafeState) {
  HostSim sim;
  to_run(sim);
  const FirmwareParams& p = sim.app().active_parameters();
  sim.io().faults().freeze_position[1] = true;
  const auto th = sim.plant().truth().theta;
  ASSERT_TRUE(sim.submit(Command::reference(static_cast<float>(th(0)), 0.0F, static_cast<float>(th(2)) + 0.3F)).ok());
  // First cycle whose written duty on motor 2 is at or above stuck_effort:
  // the next sample is the first the stuck check can count.
  std::int64_t first = -1;
  std::uint64_t k = 0;
  while (sim.io().outputs_enabled() && k < 5000) {
    sim.cycle();
    ++k;
    if (first < 0 && std::abs(sim.io().duty()(1)) >= static_cast<double>(p.safety.stuck_effort)) {
      first = static_cast<std::int64_t>(k);
    }
  }
  ASSERT_GE(first, 0);
  EXPECT_EQ(sim.app().fault(), FaultReason::sensor_position_stuck);
  const auto measured = static_cast<std::uint64_t>(static_cast<std::int64_t>(k) - first);
  const std::uint32_t bound = cycles_of(p.safety.stuck_time, p);
  record("sensor_position_stuck", measured, bound);
  EXPECT_LE(measured, bound);
}

// Pushing hard against a stop is a loaded stall, not a stuck sensor.
TEST(AppSafety, StallAgainstAStopIsNotAStuckSensor) {
  board::host_sim::HostSimOptions o;
  o.plant.stops.flex_max = 60.0 * 3.14159265358979 / 180.0;  // a stop inside the range
  o.start_theta = Eigen::Vector3d(0.6544985, 0.0, 1.04);     // just short of the stop
  HostSim sim(o);
  (void)sim.boot();
  FirmwareParams p{};
  p.safety.torque_tolerance = 4.0F;  // the impact on the stop is not what this test is about
  ASSERT_TRUE(sim.store(p).ok());
  (void)sim.power_cycle();
  to_run(sim);
  const auto lim = FirmwareParams{}.controller.limits;
  ASSERT_TRUE(sim.submit(Command::reference(0.6544985F, 0.0F, lim.flex_max)).ok());
  sim.run(2000);
  EXPECT_EQ(sim.app().mode(), Mode::run) << to_string(sim.app().fault()) << " after " << sim.app().status().fault_cycle;
  EXPECT_GT(sim.io().duty()(1), static_cast<double>(FirmwareParams{}.safety.stuck_effort));
}

TEST(AppSafety, LimitsAreNotCheckedInIdle) {
  HostSim sim;
  boot_to_idle(sim);
  sim.plant().set_external_torque(Eigen::Vector3d(0.0, 0.0, 2.0));  // pushed into the stop by hand
  sim.run(500);
  EXPECT_EQ(sim.app().mode(), Mode::idle);
  EXPECT_EQ(sim.app().fault(), FaultReason::none);
}

}  // namespace
}  // namespace phalanx::test
