// The guided workspace mode of the identification (issue 8): a person (on
// the simulated finger: host_tools/identify/sim_person.hpp) pushes the free
// motor to each end while the other motors hold; the finger records the
// extremes and runs the same sequence inside them.
//
// What it must show: the same workspace as the automatic stall search, within
// kWorkspaceTolerance; the stops never met harder than kStopTorqueBound (and
// no stop touched at all after the person's phases); the same fit accuracy
// over CAN; a person who does not come, an abort: the safe state with the
// reason. Float and Q16.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include "board/host_sim/host_sim.hpp"
#include "host_tools/bus/sim_hand_bus.hpp"
#include "host_tools/identify/friction_fit.hpp"
#include "host_tools/identify/id_report.hpp"
#include "host_tools/identify/id_session.hpp"
#include "host_tools/identify/sim_person.hpp"
#include "sim_hand_support.hpp"

namespace phalanx::test {
namespace {

namespace idf = host::identify;
using firmware::Command;
using firmware::FaultReason;
using firmware::IdError;
using firmware::IdPhase;
using firmware::Mode;

// The person's stop contact differs from the stall search's push (about
// 1 N m into a 2000 N m/rad stop) by well under a milliradian; the person
// stops where it feels the stop. 5 mrad is a tenth of the 3 deg margin the
// runs keep from each end.
// rad, |q_min, q_max guided - automatic|: the search's push (search_pwm_max
// 0.45, 1.35 N m) makes the held motor yield by up to 0.018 rad at an end,
// which a person's gentler push does not (0.005 with the old 0.35).
constexpr double kWorkspaceTolerance = 0.02;
// The person pushes with at most grip_stiffness * slack (1 N m) at 0.3
// rad/s; the stall search meets the stop at 1 rad/s. Bound on the stop
// torque the motor feels while the person moves it.
constexpr double kStopTorqueBound = 1.5;  // N m
// After the person's phases the runs keep margin / 2 off the limits found.
constexpr double kNoContact = 1e-9;  // N m

struct Workspace {
  bool ok = false;
  double q_min = 0.0, q_max = 0.0;
  double seconds = 0.0;
  idf::PersonRecord person;
  IdError error = IdError::none;
  FaultReason fault = FaultReason::none;
  bool outputs_enabled = true;
};

template <typename Scalar>
Workspace run_sequence(std::uint8_t motor, bool guided, const firmware::FirmwareParams* params = nullptr,
                       bool with_person = true) {
  board::host_sim::BasicHostSim<Scalar> sim;
  (void)sim.boot();
  sim.run(2);
  if (params != nullptr) {
    EXPECT_TRUE(sim.commit(*params).ok());
    sim.run(2);
  }
  sim.set_keepalive(5);
  std::optional<idf::BasicSimPerson<Scalar>> person;
  // The person stands by in both modes: in the automatic one its hands stay
  // off and it only records the stop torques.
  if (with_person) person.emplace(sim, motor);
  EXPECT_TRUE(sim.submit(Command::set_mode(Mode::identify, motor, guided)).ok());
  sim.run(2);
  const std::uint64_t ran = sim.run_until([&] { return sim.app().mode() != Mode::identify; }, 400000);
  Workspace w;
  w.ok = sim.app().mode() == Mode::idle;
  const auto& log = sim.app().identification_log();
  w.q_min = static_cast<double>(log.q_min());
  w.q_max = static_cast<double>(log.q_max());
  w.seconds = static_cast<double>(ran) * sim.period_s();
  w.error = sim.app().identification().error();
  w.fault = sim.app().fault();
  w.outputs_enabled = sim.io().outputs_enabled();
  if (person) w.person = person->record();
  return w;
}

template <typename Scalar>
void same_workspace(std::uint8_t motor) {
  const Workspace a = run_sequence<Scalar>(motor, false);
  const Workspace g = run_sequence<Scalar>(motor, true);
  std::printf(
      "[guided] motor %u: automatic q %.5f..%.5f (%.1f s, peak stop torque %.3f N m), guided q %.5f..%.5f (%.1f s): "
      "d %+.5f / %+.5f rad; person: %d contacts at up to %.3f rad/s, peak stop torque %.3f N m, push %.3f N m, "
      "after %.3g N m\n",
      motor, a.q_min, a.q_max, a.seconds, a.person.peak_stop_torque_all, g.q_min, g.q_max, g.seconds, g.q_min - a.q_min,
      g.q_max - a.q_max, g.person.contacts, g.person.contact_speed, g.person.peak_stop_torque, g.person.peak_push,
      g.person.stop_torque_after);
  ASSERT_TRUE(a.ok) << firmware::to_string(a.error);
  ASSERT_TRUE(g.ok) << firmware::to_string(g.error) << " / " << firmware::to_string(g.fault);
  EXPECT_TRUE(g.person.guided_seen);
  EXPECT_NEAR(g.q_min, a.q_min, kWorkspaceTolerance);
  EXPECT_NEAR(g.q_max, a.q_max, kWorkspaceTolerance);
  EXPECT_EQ(g.person.contacts, 2);  // one end each
  EXPECT_LT(g.person.peak_stop_torque, kStopTorqueBound);
  EXPECT_LT(g.person.peak_stop_torque, a.person.peak_stop_torque_all);  // gentler than the stall search
  EXPECT_LT(g.person.stop_torque_after, kNoContact);
  EXPECT_LT(g.person.peak_stop_torque_all, kStopTorqueBound);  // over the whole guided sequence
}

TEST(IdentifyGuided, SameWorkspaceAsTheStallSearchMotor2Float) { same_workspace<float>(1); }
TEST(IdentifyGuided, SameWorkspaceAsTheStallSearchMotor3Float) { same_workspace<float>(2); }
TEST(IdentifyGuided, SameWorkspaceAsTheStallSearchMotor2FixedPoint) { same_workspace<fixed::Q16>(1); }

template <typename Scalar>
void nobody_comes() {
  firmware::FirmwareParams p{};
  p.identify.guided_timeout = 2.0F;
  const Workspace w = run_sequence<Scalar>(1, true, &p, false);
  EXPECT_FALSE(w.ok);
  EXPECT_EQ(w.fault, FaultReason::identification_failed);
  EXPECT_EQ(w.error, IdError::end_not_reached);
  EXPECT_FALSE(w.outputs_enabled);  // the safe state
  EXPECT_NEAR(w.seconds, 2.0 + static_cast<double>(p.identify.settle_time), 0.05);
}

TEST(IdentifyGuided, NobodyComesEndsInTheSafeStateWithItsReasonFloat) { nobody_comes<float>(); }
TEST(IdentifyGuided, NobodyComesEndsInTheSafeStateWithItsReasonFixedPoint) { nobody_comes<fixed::Q16>(); }

// A person who moves the motor only a little (more than the margin, so each
// end is marked, but less than the two margins the runs keep free): velocity
// levels the workspace cannot hold are refused with the reason, in the safe
// state, before any run.
TEST(IdentifyGuided, AWorkspaceTheLevelsCannotHoldIsRefusedWithItsReason) {
  board::host_sim::HostSim sim;
  (void)sim.boot();
  sim.run(2);
  sim.set_keepalive(5);
  const firmware::FirmwareParams& p = sim.app().active_parameters();
  idf::PersonOptions po;
  po.reach = 1.8 * static_cast<double>(p.identify.margin);
  idf::SimPerson person(sim, 1, po);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::identify, 1, true)).ok());
  sim.run(2);
  (void)sim.run_until([&] { return sim.app().mode() != Mode::identify; }, 200000);
  const auto& log = sim.app().identification_log();
  std::printf("[guided] short reach %.4f rad: span found %.4f rad (two margins %.4f)\n", po.reach,
              static_cast<double>(log.q_max() - log.q_min()), 2.0 * static_cast<double>(p.identify.margin));
  EXPECT_EQ(sim.app().mode(), Mode::fault);
  EXPECT_EQ(sim.app().fault(), FaultReason::identification_failed);
  EXPECT_EQ(sim.app().identification().error(), IdError::workspace_too_small);
  EXPECT_FALSE(sim.io().outputs_enabled());
  EXPECT_EQ(log.run_size(0), 0U);  // no run started
}

// The host's abort (idle) while the person moves the motor: the safe state, "aborted".
TEST(IdentifyGuided, AnAbortDuringThePersonsPhaseEndsInTheSafeState) {
  board::host_sim::HostSim sim;
  (void)sim.boot();
  sim.run(2);
  sim.set_keepalive(5);
  idf::SimPerson person(sim, 1);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::identify, 1, true)).ok());
  (void)sim.run_until([&] { return sim.app().identification().phase() == IdPhase::guided_negative; }, 10000);
  ASSERT_EQ(sim.app().identification().phase(), IdPhase::guided_negative);
  sim.run(500);
  EXPECT_TRUE(sim.io().outputs_enabled());  // the other motors hold
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::idle)).ok());
  sim.run(1);
  EXPECT_EQ(sim.app().mode(), Mode::idle);
  EXPECT_FALSE(sim.io().outputs_enabled());
  EXPECT_EQ(sim.app().identification().error(), IdError::aborted);
}

// Over CAN: the guided flag of the command byte, the person's phases in the
// progress, and the fit from a guided workspace as accurate as from the
// automatic one (3 %, inertia 10 %).
TEST(IdentifyGuided, OverCanFitsTheThumbToTheSameAccuracy) {
  host::SimHandBus bus(hand_of(1));
  auto& sim = bus.hand().finger(0).sim();
  const sim::PlantParams plant = sim.plant().params();
  idf::SimPerson person(sim, 1);
  idf::SessionOptions so;
  so.guided = true;
  std::vector<std::uint8_t> phases;
  so.on_progress = [&phases](const idf::IdProgress& p) {
    if (phases.empty() || phases.back() != p.phase) phases.push_back(p.phase);
  };
  const idf::MotorRun run = idf::run_motor(bus, 1, 1, so);
  ASSERT_TRUE(run.ok) << run.error;
  EXPECT_TRUE(run.log.guided);
  EXPECT_NE(std::find(phases.begin(), phases.end(), static_cast<std::uint8_t>(IdPhase::guided_negative)), phases.end());
  EXPECT_NE(std::find(phases.begin(), phases.end(), static_cast<std::uint8_t>(IdPhase::guided_positive)), phases.end());
  idf::FitOptions fo;
  fo.velocity_lag = idf::first_order_velocity_lag(plant.sensors.velocity_cutoff, run.log.period);
  const idf::MotorFit fit = idf::fit_motor(run.log, fo);
  const idf::Expected x = idf::expected_of(plant, fit.motor, fit.temperature_mean);
  const idf::Fit* t = fit.find("thesis");
  const idf::Fit* in = fit.find("inertia");
  ASSERT_NE(t, nullptr);
  ASSERT_NE(in, nullptr);
  std::printf("[guided] over CAN %.1f s: b %+.2f %%, c+ %+.2f %%, c- %+.2f %%, I %+.1f %%; stop torque %.3f N m\n",
              static_cast<double>(run.duration.count()) * 1e-6, 100 * (t->b - x.b) / x.b,
              100 * (t->c_pos - x.c_pos) / x.c_pos, 100 * (t->c_neg - x.c_neg) / x.c_neg, 100 * (in->I - x.I) / x.I,
              person.record().peak_stop_torque_all);
  EXPECT_TRUE(fit.feasible());
  EXPECT_NEAR(t->b, x.b, 0.03 * x.b);
  EXPECT_NEAR(t->c_pos, x.c_pos, 0.03 * x.c_pos);
  EXPECT_NEAR(t->c_neg, x.c_neg, 0.03 * x.c_neg);
  EXPECT_NEAR(in->I, x.I, 0.10 * x.I);
  EXPECT_LT(person.record().peak_stop_torque_all, kStopTorqueBound);
}

}  // namespace
}  // namespace phalanx::test
