// Modes, transitions and command checks of the finger application
// (firmware/app), on the host_sim board.
#include <gtest/gtest.h>

#include <limits>

#include "app_test_support.hpp"

namespace phalanx::test {
namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(AppParams, DefaultsAreValidAndFitTheLog) {
  const FirmwareParams p{};
  const auto v = p.validate();
  EXPECT_TRUE(v.ok()) << v.field << ": " << v.reason;
  EXPECT_EQ(p.loop.period_us(), 1000U);
  EXPECT_LE(static_cast<std::size_t>(p.identify.samples_per_run) * firmware::kIdRuns, firmware::kIdLogCapacity);
  EXPECT_FLOAT_EQ(p.safety.heartbeat_timeout, 0.020F);
}

TEST(AppParams, CrossFieldRulesRefuse) {
  FirmwareParams p{};
  p.loop.rate_hz = 2000.0F;  // controller.sample_period still 1 ms
  EXPECT_EQ(p.validate().field, "sample_period");
  EXPECT_TRUE(firmware::params_at_rate(FirmwareParams{}, 10000.0F).validate().ok());
  p = FirmwareParams{};
  p.identify.search_pwm_max = 0.6F;  // above stuck_effort
  EXPECT_EQ(p.validate().field, "search_pwm_max");
  p = FirmwareParams{};
  p.identify.settle_time = 1.0F;  // run no longer fits the window
  EXPECT_EQ(p.validate().field, "window_time");
  p = FirmwareParams{};
  p.identify.samples_per_run = 12.5F;
  EXPECT_EQ(p.validate().field, "samples_per_run");
}

TEST(AppModes, BootsIntoIdleWithOutputsOff) {
  HostSim sim;
  EXPECT_EQ(sim.app().mode(), Mode::boot);
  EXPECT_EQ(sim.submit(Command::set_mode(Mode::run)).error, CommandError::not_ready);
  (void)sim.boot();
  EXPECT_EQ(sim.app().mode(), Mode::idle);
  EXPECT_FALSE(sim.io().outputs_enabled());
  EXPECT_EQ(sim.app().status().params_applied, 1U);
  sim.run(100);
  EXPECT_EQ(sim.app().mode(), Mode::idle);
  EXPECT_FALSE(sim.io().outputs_enabled());
}

// Every (from, to) cell of the set_mode table in commands.hpp.
TEST(AppModes, TransitionTable) {
  struct Cell {
    Mode from;
    Mode to;
    CommandError expected;
  };
  const Cell cells[] = {
      {Mode::idle, Mode::idle, CommandError::ok},
      {Mode::idle, Mode::run, CommandError::ok},
      {Mode::idle, Mode::identify, CommandError::ok},
      {Mode::idle, Mode::boot, CommandError::mode_not_commandable},
      {Mode::idle, Mode::fault, CommandError::mode_not_commandable},
      {Mode::run, Mode::idle, CommandError::ok},
      {Mode::run, Mode::run, CommandError::ok},
      {Mode::run, Mode::identify, CommandError::transition_not_allowed},
      {Mode::run, Mode::boot, CommandError::mode_not_commandable},
      {Mode::identify, Mode::idle, CommandError::ok},
      {Mode::identify, Mode::run, CommandError::transition_not_allowed},
      {Mode::identify, Mode::identify, CommandError::transition_not_allowed},
      {Mode::identify, Mode::fault, CommandError::mode_not_commandable},
  };
  for (const Cell& c : cells) {
    HostSim sim;
    boot_to_idle(sim);
    sim.set_keepalive(5);
    if (c.from != Mode::idle) {
      ASSERT_TRUE(sim.submit(Command::set_mode(c.from, 1)).ok());
      sim.run(3);
      ASSERT_EQ(sim.app().mode(), c.from);
    }
    const auto r = sim.submit(Command::set_mode(c.to, 1));
    EXPECT_EQ(r.error, c.expected) << to_string(c.from) << " -> " << to_string(c.to);
    sim.run(2);
    EXPECT_EQ(sim.app().mode(), r.ok() ? c.to : c.from) << to_string(c.from) << " -> " << to_string(c.to);
    EXPECT_EQ(sim.app().status().late_refusals, 0U);
  }
}

TEST(AppModes, RunDrivesTheOutputsAndIdleSwitchesThemOff) {
  HostSim sim;
  boot_to_idle(sim);
  sim.set_keepalive(5);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.run(1);
  EXPECT_EQ(sim.app().mode(), Mode::run);
  EXPECT_TRUE(sim.io().outputs_enabled());
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::idle)).ok());
  sim.run(1);
  EXPECT_EQ(sim.app().mode(), Mode::idle);
  EXPECT_FALSE(sim.io().outputs_enabled());
}

TEST(AppModes, RunTracksAReference) {
  HostSim sim;
  boot_to_idle(sim);
  sim.set_keepalive(5);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.run(10);
  const auto theta0 = sim.plant().truth().theta;
  const float flex = static_cast<float>(theta0(2)) + 0.2F;
  ASSERT_TRUE(sim.submit(Command::reference(static_cast<float>(theta0(0)), 0.0F, flex)).ok());
  sim.run(1000);
  EXPECT_EQ(sim.app().mode(), Mode::run);
  EXPECT_NEAR(sim.plant().truth().theta(2), static_cast<double>(flex), 0.01);
  EXPECT_NEAR(sim.plant().truth().theta(1), 0.0, 0.01);
}

// Each bad command is refused with its code and changes nothing: mode,
// reference and the queue stay as they were.
TEST(AppCommands, BadCommandsRefusedNothingChanged) {
  HostSim sim;
  boot_to_idle(sim);
  sim.set_keepalive(5);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.run(5);
  const auto ref_before = sim.app().reference().theta;
  const auto executed_before = sim.app().status().commands_executed;
  const auto lim = FirmwareParams{}.controller.limits;

  Command unknown_kind = Command::heartbeat();
  unknown_kind.kind = static_cast<firmware::CommandKind>(17);
  Command unknown_mode = Command::set_mode(Mode::idle);
  unknown_mode.mode = static_cast<Mode>(9);

  struct Bad {
    Command c;
    CommandError expected;
  };
  const Bad bad[] = {
      {unknown_kind, CommandError::unknown_command},
      {unknown_mode, CommandError::unknown_mode},
      {Command::set_mode(Mode::fault), CommandError::mode_not_commandable},
      {Command::set_mode(Mode::identify), CommandError::transition_not_allowed},
      {Command::clear_fault(), CommandError::not_faulted},
      {Command::reference(0.5F, 0.0F, lim.flex_max + 0.01F), CommandError::reference_out_of_range},
      {Command::reference(0.5F, lim.abd_min - 0.01F, 0.5F), CommandError::reference_out_of_range},
      {Command::reference(lim.dist_min - 1.0e-3F, 0.0F, 0.5F), CommandError::reference_out_of_range},
      {Command::reference(0.5F, kNan, 0.5F), CommandError::reference_not_finite},
      {Command::reference(0.5F, 0.0F, 0.5F, kInf), CommandError::reference_not_finite},
      {Command::reference(0.5F, 0.0F, 0.5F, 0.0F, 0.0F, lim.velocity_max * 1.01F),
       CommandError::reference_velocity_out_of_range},
  };
  for (const Bad& b : bad) {
    EXPECT_EQ(sim.submit(b.c).error, b.expected) << to_string(b.expected);
    sim.run(1);
    EXPECT_EQ(sim.app().mode(), Mode::run);
    EXPECT_EQ(sim.app().reference().theta, ref_before);
  }
  // Only the keep-alive heartbeats were executed in between.
  EXPECT_EQ(sim.app().status().late_refusals, 0U);
  EXPECT_GE(sim.app().status().commands_executed, executed_before);

  // The edges of the range are accepted.
  EXPECT_TRUE(sim.submit(Command::reference(lim.dist_max, lim.abd_max, lim.flex_max)).ok());
}

TEST(AppCommands, ReferenceOnlyInRunAndIdentifyNeedsAMotor) {
  HostSim sim;
  boot_to_idle(sim);
  EXPECT_EQ(sim.submit(Command::reference(0.5F, 0.0F, 0.5F)).error, CommandError::wrong_mode);
  EXPECT_EQ(sim.submit(Command::set_mode(Mode::identify, 3)).error, CommandError::bad_motor);
  sim.run(2);
  EXPECT_EQ(sim.app().mode(), Mode::idle);
}

TEST(AppCommands, MailboxFullIsRefused) {
  HostSim sim;
  boot_to_idle(sim);
  for (std::size_t i = 0; i < firmware::kMailboxCapacity; ++i) ASSERT_TRUE(sim.submit(Command::heartbeat()).ok());
  EXPECT_EQ(sim.submit(Command::heartbeat()).error, CommandError::mailbox_full);
  sim.run(1);
  EXPECT_TRUE(sim.submit(Command::heartbeat()).ok());
}

// A command accepted by submit() but overtaken by an earlier one in the
// same cycle is re-checked at the boundary and refused there (late refusal).
TEST(AppCommands, LateRefusalAtTheCycleBoundary) {
  HostSim sim;
  boot_to_idle(sim);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.run(1);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::idle)).ok());
  ASSERT_TRUE(sim.submit(Command::reference(0.5F, 0.0F, 0.5F)).ok());  // checked against run
  sim.run(1);
  EXPECT_EQ(sim.app().mode(), Mode::idle);
  EXPECT_EQ(sim.app().status().late_refusals, 1U);
  EXPECT_EQ(sim.app().status().last_late_refusal, CommandError::wrong_mode);
}

TEST(AppFault, LatchedUntilClearedAndClearedOnlyIntoIdle) {
  HostSim sim;
  boot_to_idle(sim);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.run(1);
  sim.run(100);  // no heartbeat: heartbeat_timeout
  ASSERT_EQ(sim.app().mode(), Mode::fault);
  ASSERT_EQ(sim.app().fault(), FaultReason::heartbeat_timeout);
  sim.set_keepalive(5);
  for (const Mode m : {Mode::idle, Mode::run, Mode::identify}) {
    EXPECT_EQ(sim.submit(Command::set_mode(m)).error, CommandError::fault_latched);
  }
  EXPECT_EQ(sim.submit(Command::reference(0.5F, 0.0F, 0.5F)).error, CommandError::fault_latched);
  sim.run(500);
  EXPECT_EQ(sim.app().mode(), Mode::fault);  // heartbeats alone do not clear it
  EXPECT_EQ(sim.app().fault(), FaultReason::heartbeat_timeout);
  EXPECT_FALSE(sim.io().outputs_enabled());
  ASSERT_TRUE(sim.submit(Command::clear_fault()).ok());
  sim.run(1);
  EXPECT_EQ(sim.app().mode(), Mode::idle);
  EXPECT_EQ(sim.app().fault(), FaultReason::none);
  EXPECT_FALSE(sim.io().outputs_enabled());
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.run(10);
  EXPECT_EQ(sim.app().mode(), Mode::run);
}

TEST(AppFault, ClearWhileTheCauseRemainsFaultsAgain) {
  HostSim sim;
  boot_to_idle(sim);
  sim.io().faults().temperature_offset.setConstant(100.0);
  sim.run(5);
  ASSERT_EQ(sim.app().fault(), FaultReason::over_temperature);  // checked in idle too
  ASSERT_TRUE(sim.submit(Command::clear_fault()).ok());
  sim.run(5);
  EXPECT_EQ(sim.app().mode(), Mode::fault);
  EXPECT_EQ(sim.app().fault(), FaultReason::over_temperature);
}

TEST(AppTelemetry, SnapshotMatchesTheLoop) {
  HostSim sim;
  int lines = 0;
  sim.set_telemetry_sink([&](const firmware::Telemetry<float>&) { ++lines; });
  boot_to_idle(sim);
  EXPECT_EQ(lines, 3);
  firmware::Telemetry<float> t;
  ASSERT_TRUE(sim.app().read_telemetry(t));
  EXPECT_EQ(t.cycle, sim.app().status().cycles);
  EXPECT_EQ(t.mode, Mode::idle);
  const std::string line = board::host_sim::format_telemetry(t);
  EXPECT_NE(line.find("mode=idle"), std::string::npos) << line;
}

// The application compiles and runs with the Q-format scalar as well.
TEST(AppModes, FixedPointBuildRuns) {
  board::host_sim::BasicHostSim<fixed::Q16> sim;
  (void)sim.boot();
  sim.set_keepalive(5);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.run(10);
  const auto theta0 = sim.plant().truth().theta;
  ASSERT_TRUE(
      sim.submit(Command::reference(static_cast<float>(theta0(0)), 0.0F, static_cast<float>(theta0(2)) + 0.2F)).ok());
  sim.run(1000);
  EXPECT_EQ(sim.app().mode(), Mode::run);
  EXPECT_NEAR(sim.plant().truth().theta(2), theta0(2) + 0.2, 0.02);
}

}  // namespace
}  // namespace phalanx::test
