// The closed-loop scenario that also runs on the emulated boards
// (board/sim/closed_loop_scenario.hpp; tests/target/test_closed_loop.cpp):
//  - it is the SPEC §5 experiment's run, not a look-alike: the same metrics
//    as host_tools/experiment's runner and compute_metrics() for the
//    matching RunSpec, to rounding;
//  - its host metrics meet the requirement (the bounds the target test
//    asserts too), in float and Q16;
//  - its lines are what tests/target/compare_scenario.sh compares against
//    the ARM runs (printed here for the log).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "board/sim/closed_loop_scenario.hpp"
#include "board/sim/string_line_out.hpp"
#include "host_tools/experiment/closed_loop.hpp"
#include "host_tools/experiment/metrics.hpp"
#include "tests/target/scenario_line.hpp"

namespace {

namespace ex = phalanx::experiment;
namespace sim = phalanx::sim;

template <typename T>
sim::ScenarioMetrics run(sim::StepAxis axis) {
  sim::StepScenario s;
  s.axis = axis;
  const sim::ScenarioMetrics m = sim::run_step_scenario<T>(s, sim::default_plant_params());
  sim::StringLineOut out;
  sim::put_scenario_line(out, axis, std::is_same_v<T, float> ? "float" : "q16", m);
  std::printf("%s\n", out.s.c_str());
  return m;
}

ex::RunMetrics experiment_run(sim::StepAxis axis, ex::Scalar scalar) {
  const sim::StepScenario sc;
  ex::RunSpec spec;
  spec.controller = ex::Controller::frs_fc;
  spec.direction = axis == sim::StepAxis::flexion ? ex::Direction::a : ex::Direction::c;
  spec.reference = ex::Reference::step;
  spec.scalar = scalar;
  spec.bandwidth_rad_s = sc.bandwidth_rad_s;
  spec.amplitude_deg = sc.amplitude_deg;
  spec.duration_s = sc.duration_s;
  spec.move_start_s = sc.move_start_s;
  ex::ClosedLoopSetup setup;
  setup.start_dist_deg = sc.start_dist_deg;
  setup.start_abd_deg = sc.start_abd_deg;
  setup.start_flex_deg = sc.start_flex_deg;
  return ex::compute_metrics(
      spec, ex::run_closed_loop(spec, sim::default_plant_params(), ex::thumb_controller_defaults(), setup));
}

// The requirement on the scenario (the same bounds as the target test).
void expect_tracks(const sim::ScenarioMetrics& m) {
  ASSERT_TRUE(m.ok);
  EXPECT_EQ(m.steps, 2000);
  EXPECT_NEAR(m.final_progress_deg, 5.0, 0.1);
  EXPECT_LT(m.steady_state_error_deg, 0.1);
  EXPECT_LT(m.rms_error_deg, 1.5);
  EXPECT_LT(m.cross_axis_peak_deg, 0.5);
}

void expect_same_as_experiment(const sim::ScenarioMetrics& m, const ex::RunMetrics& r) {
  // Identical arithmetic, only the summation of the metrics differs: 1e-12 deg.
  EXPECT_NEAR(m.rms_error_deg, r.rms_error_deg, 1e-12);
  EXPECT_NEAR(m.steady_state_error_deg, r.steady_state_error_deg, 1e-12);
  EXPECT_NEAR(m.cross_axis_peak_deg, r.cross_axis_peak_deg, 1e-12);
  EXPECT_EQ(m.saturated, r.saturated);
}

}  // namespace

TEST(ClosedLoopScenario, FlexionStepFloat) {
  const auto m = run<float>(sim::StepAxis::flexion);
  expect_tracks(m);
  expect_same_as_experiment(m, experiment_run(sim::StepAxis::flexion, ex::Scalar::float32));
}

TEST(ClosedLoopScenario, AbductionStepFloat) {
  const auto m = run<float>(sim::StepAxis::abduction);
  expect_tracks(m);
  expect_same_as_experiment(m, experiment_run(sim::StepAxis::abduction, ex::Scalar::float32));
}

TEST(ClosedLoopScenario, FlexionStepQ16) {
  const auto m = run<phalanx::fixed::Q16>(sim::StepAxis::flexion);
  expect_tracks(m);
  expect_same_as_experiment(m, experiment_run(sim::StepAxis::flexion, ex::Scalar::fixed));
}

TEST(ClosedLoopScenario, AbductionStepQ16) {
  const auto m = run<phalanx::fixed::Q16>(sim::StepAxis::abduction);
  expect_tracks(m);
  expect_same_as_experiment(m, experiment_run(sim::StepAxis::abduction, ex::Scalar::fixed));
}
