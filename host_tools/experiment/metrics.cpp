#include "host_tools/experiment/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "board/sim/tracking_metrics.hpp"

namespace phalanx::experiment {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// First time at or after index `from` where p crosses `level` upwards, linearly
// interpolated; NaN if it never does. `index` receives the sample at/after the crossing.
double first_crossing(const RunTrace& tr, const std::vector<double>& p, std::size_t from, double level,
                      std::size_t& index) {
  for (std::size_t k = from; k < p.size(); ++k) {
    if (p[k] >= level) {
      index = k;
      if (k == from || p[k - 1] >= level) return tr.t[k];
      const double frac = (level - p[k - 1]) / (p[k] - p[k - 1]);
      return tr.t[k - 1] + frac * (tr.t[k] - tr.t[k - 1]);
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::string check_trace(const RunTrace& tr) {
  const std::size_t n = tr.t.size();
  if (n == 0) return "trace is empty";
  if (tr.theta_ref.size() != n)
    return "theta_ref has " + std::to_string(tr.theta_ref.size()) + " samples, t has " + std::to_string(n);
  if (tr.theta.size() != n)
    return "theta has " + std::to_string(tr.theta.size()) + " samples, t has " + std::to_string(n);
  if (!tr.q.empty() && tr.q.size() != n) return "q has a different length from t";
  if (!tr.tau_cmd.empty() && tr.tau_cmd.size() != n) return "tau_cmd has a different length from t";
  if (!tr.tau_friction.empty() && tr.tau_friction.size() != n) return "tau_friction has a different length from t";
  if (!tr.tau_dob.empty() && tr.tau_dob.size() != n) return "tau_dob has a different length from t";
  if (!tr.saturated.empty() && tr.saturated.size() != n) return "saturated has a different length from t";
  return {};
}

RunMetrics compute_metrics(const RunSpec& spec, const RunTrace& tr) {
  if (const std::string why = check_trace(tr); !why.empty()) {
    throw std::invalid_argument("compute_metrics(" + run_name(spec) + "): " + why);
  }
  const std::size_t n = tr.t.size();
  const Eigen::Vector2d u = direction_unit(spec.direction);
  const Eigen::Vector2d c = cross_unit(spec.direction);
  const double amp = spec.scenario == Scenario::tracking ? spec.amplitude_deg : 0.0;

  std::vector<double> along(n);  // p(t), for the rise time and the overshoot
  for (std::size_t k = 0; k < n; ++k) along[k] = u.dot(tr.theta[k] - tr.start) * kRadToDeg;

  RunMetrics m;
  if (amp > 0.0) {
    std::size_t from = 0;
    while (from < n && tr.t[from] < spec.move_start_s) ++from;
    std::size_t i10 = 0;
    std::size_t i90 = 0;
    const double t10 = first_crossing(tr, along, from, 0.1 * amp, i10);
    const double t90 = std::isnan(t10) ? t10 : first_crossing(tr, along, i10, 0.9 * amp, i90);
    m.rise_time_s = t90 - t10;  // NaN if either is NaN
    const double peak = *std::max_element(along.begin(), along.end());
    m.overshoot_pct = std::max(0.0, peak - amp) / amp * 100.0;
  }

  // The error figures: the definitions shared with board/sim/closed_loop_scenario.hpp.
  sim::TrackingMetrics tm(u, c, tr.start, tr.t.back() - kSteadyStateWindow_s);
  for (std::size_t k = 0; k < n; ++k) {
    tm.add(tr.t[k], tr.theta_ref[k], tr.theta[k], !tr.saturated.empty() && tr.saturated[k] != 0);
  }
  const sim::TrackingFigures f = tm.figures();
  m.steady_state_error_deg = f.steady_state_error_deg;  // the window holds the last sample at least
  m.rms_error_deg = f.rms_error_deg;
  m.along_axis_steady_state_error_deg = f.along_axis_steady_state_error_deg;
  m.along_axis_rms_error_deg = f.along_axis_rms_error_deg;
  m.cross_axis_peak_deg = f.cross_axis_peak_deg;
  m.cross_axis_rms_deg = f.cross_axis_rms_deg;
  m.saturated = f.saturated;
  return m;
}

}  // namespace phalanx::experiment
