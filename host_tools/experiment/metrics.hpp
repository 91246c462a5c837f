#pragma once
// Numbers for one run (SPEC §5: the thesis shows plots only; these turn them
// into figures). Definitions, with
//   A     = amplitude_deg (commanded displacement, > 0),
//   u     = direction_unit(direction), c = cross_unit(direction) (u turned +90 deg),
//   p(t)  = u . (theta(t) - start)   along-axis progress,
//   x(t)  = c . (theta(t) - start)   cross-axis deviation,
//   e(t)  = |theta_ref(t) - theta(t)|  joint-space error norm (Euclidean, abd and flex):
//
// rise_time_s            time from p first reaching 10 % of A to p first reaching
//                        90 % of A (after the 10 % crossing), both crossings linearly
//                        interpolated between samples, searched from move_start_s on.
//                        The same definition for step and blended references: for
//                        the blended one it is measured from the start of the motion
//                        too and so includes the reference's own ramp. NaN (JSON null)
//                        if p never reaches 90 % (or 10 %) of A.
// overshoot_pct          max(0, max_t p(t) - A) / A * 100.
// steady_state_error_deg mean of e(t) over the samples with t >= t_last - 0.5 s
//                        (the full joint-space error norm, not only the along-axis part).
// rms_error_deg          sqrt(mean e(t)^2) over the whole run.
// cross_axis_peak_deg    max |x(t)| over the whole run.
// cross_axis_rms_deg     sqrt(mean x(t)^2) over the whole run.
// saturated              any sample flagged saturated.
// Two extra along-axis figures (not in the list; used by finding F3,
// "smaller flexion error", which must not count the abduction deviation):
// along_axis_steady_state_error_deg  mean |u . (theta_ref - theta)| over the last 0.5 s.
// along_axis_rms_error_deg           sqrt(mean (u . (theta_ref - theta))^2) over the run.
// Angles in the trace are rad; the metrics are in deg (and s, %).
// A run with amplitude 0 (the external-torque case) gets NaN rise time and
// overshoot; the error norms are still defined.
#include <limits>

#include "host_tools/experiment/run_spec.hpp"
#include "host_tools/experiment/run_trace.hpp"

namespace phalanx::experiment {

inline constexpr double kSteadyStateWindow_s = 0.5;

struct RunMetrics {
  double rise_time_s = std::numeric_limits<double>::quiet_NaN();
  double overshoot_pct = std::numeric_limits<double>::quiet_NaN();
  double steady_state_error_deg = std::numeric_limits<double>::quiet_NaN();
  double rms_error_deg = std::numeric_limits<double>::quiet_NaN();
  double cross_axis_peak_deg = std::numeric_limits<double>::quiet_NaN();
  double cross_axis_rms_deg = std::numeric_limits<double>::quiet_NaN();
  bool saturated = false;
  double along_axis_steady_state_error_deg = std::numeric_limits<double>::quiet_NaN();
  double along_axis_rms_error_deg = std::numeric_limits<double>::quiet_NaN();
};

/// One run's spec with its metrics: what findings and report work on.
struct RunResult {
  RunSpec spec;
  RunMetrics metrics;
};

/// Throws std::invalid_argument if the trace is empty or its vectors differ in length.
[[nodiscard]] RunMetrics compute_metrics(const RunSpec& spec, const RunTrace& trace);

/// Checks the trace's shape; returns an empty string if it is well formed, else the reason.
[[nodiscard]] std::string check_trace(const RunTrace& trace);

}  // namespace phalanx::experiment
