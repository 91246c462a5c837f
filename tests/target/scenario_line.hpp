#pragma once
// The one-line, parseable form of a closed-loop scenario's metrics
// (board/sim/closed_loop_scenario.hpp), the same on the host and the target:
//   scenario axis=<flexion|abduction> scalar=<float|q16> rms_deg=<x> sse_deg=<x>
//            cross_peak_deg=<x> final_deg=<x> saturated=<0|1> steps=<n>
// (one line, fixed notation, 9 decimals). tests/target/compare_scenario.sh
// reads it from both and compares.
#include "board/sim/closed_loop_scenario.hpp"

namespace phalanx::sim {

/// Writes the line through `out`, which has text(const char*), real(double, int), dec(int64).
template <typename Out>
void put_scenario_line(Out& out, StepAxis axis, const char* scalar, const ScenarioMetrics& m) {
  out.text("scenario axis=").text(axis == StepAxis::flexion ? "flexion" : "abduction");
  out.text(" scalar=").text(scalar);
  out.text(" rms_deg=").real(m.rms_error_deg, 9);
  out.text(" sse_deg=").real(m.steady_state_error_deg, 9);
  out.text(" cross_peak_deg=").real(m.cross_axis_peak_deg, 9);
  out.text(" final_deg=").real(m.final_progress_deg, 9);
  out.text(" saturated=").dec(m.saturated ? 1 : 0);
  out.text(" steps=").dec(m.steps);
}

}  // namespace phalanx::sim
