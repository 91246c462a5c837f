// The closed-loop scenario on the emulated board, plant in the loop
// (board/sim/closed_loop_scenario.hpp): the finger controller, FRS + FC,
// against the simulated thumb compiled into the image, a 5 deg flexion step
// and a 5 deg abduction step, 2 s each at 1 kHz, back to back (no loop
// clock: the periods do not wait for a timer, see board/qemu_common/
// loop_clock.cpp on QEMU's WFI). Scalar: the board's (float on the M4, Q16
// on the M3). Each run prints its `scenario ...` line (tests/target/
// scenario_line.hpp); the host build compares those with its own
// (tests/target/compare_scenario.sh). The bounds here are the requirement
// (the same as tests/integration/test_closed_loop_scenario.cpp asserts on
// the host), so the target run fails on its own if tracking breaks.
#include "board/sim/closed_loop_scenario.hpp"
#include "control/fixed/fixed.hpp"
#include "tests/target/harness/ttest.hpp"
#include "tests/target/scenario_line.hpp"

namespace {
#if defined(PHALANX_SCALAR_Q16)
using T = phalanx::fixed::Q16;
constexpr const char* kScalar = "q16";
#else
using T = float;
constexpr const char* kScalar = "float";
#endif

phalanx::sim::ScenarioMetrics run_and_print(phalanx::sim::StepAxis axis) {
  phalanx::sim::StepScenario s;
  s.axis = axis;
  const phalanx::sim::ScenarioMetrics m = phalanx::sim::run_step_scenario<T>(s, phalanx::sim::default_plant_params());
  phalanx::target::Line line;
  phalanx::sim::put_scenario_line(line, axis, kScalar, m);
  line.flush();
  return m;
}
}  // namespace

TEST(closed_loop_flexion_step) {
  const auto m = run_and_print(phalanx::sim::StepAxis::flexion);
  ASSERT_TRUE(m.ok);
  ASSERT_EQ(m.steps, 2000);
  ASSERT_NEAR(m.final_progress_deg, 5.0, 0.1);
  ASSERT_TRUE(m.steady_state_error_deg < 0.1);
  ASSERT_TRUE(m.rms_error_deg < 1.5);
  ASSERT_TRUE(m.cross_axis_peak_deg < 0.5);
}

TEST(closed_loop_abduction_step) {
  const auto m = run_and_print(phalanx::sim::StepAxis::abduction);
  ASSERT_TRUE(m.ok);
  ASSERT_EQ(m.steps, 2000);
  ASSERT_NEAR(m.final_progress_deg, 5.0, 0.1);
  ASSERT_TRUE(m.steady_state_error_deg < 0.1);
  ASSERT_TRUE(m.rms_error_deg < 1.5);
  ASSERT_TRUE(m.cross_axis_peak_deg < 0.5);
}
