#include "host_tools/experiment/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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

  std::vector<double> along(n), cross(n), err(n), along_err(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d dev = tr.theta[k] - tr.start;
    along[k] = u.dot(dev) * kRadToDeg;
    cross[k] = c.dot(dev) * kRadToDeg;
    err[k] = (tr.theta_ref[k] - tr.theta[k]).norm() * kRadToDeg;
    along_err[k] = u.dot(tr.theta_ref[k] - tr.theta[k]) * kRadToDeg;
  }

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

  const double t_last = tr.t.back();
  double sse_sum = 0.0;
  double along_sse_sum = 0.0;
  double along_err2 = 0.0;
  std::size_t sse_n = 0;
  double err2 = 0.0;
  double cross2 = 0.0;
  double cross_peak = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (tr.t[k] >= t_last - kSteadyStateWindow_s) {
      sse_sum += err[k];
      along_sse_sum += std::abs(along_err[k]);
      ++sse_n;
    }
    err2 += err[k] * err[k];
    along_err2 += along_err[k] * along_err[k];
    cross2 += cross[k] * cross[k];
    cross_peak = std::max(cross_peak, std::abs(cross[k]));
  }
  const auto nd = static_cast<double>(n);
  m.steady_state_error_deg = sse_sum / static_cast<double>(sse_n);  // sse_n >= 1: the last sample
  m.rms_error_deg = std::sqrt(err2 / nd);
  m.along_axis_steady_state_error_deg = along_sse_sum / static_cast<double>(sse_n);
  m.along_axis_rms_error_deg = std::sqrt(along_err2 / nd);
  m.cross_axis_peak_deg = cross_peak;
  m.cross_axis_rms_deg = std::sqrt(cross2 / nd);
  m.saturated = std::any_of(tr.saturated.begin(), tr.saturated.end(), [](unsigned char s) { return s != 0; });
  return m;
}

}  // namespace phalanx::experiment
