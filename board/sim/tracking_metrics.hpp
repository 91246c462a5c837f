#pragma once
// The tracking figures of one closed-loop run, accumulated sample by sample:
// the one definition that the SPEC §5 experiment (host_tools/experiment/
// metrics.cpp, compute_metrics) and the closed-loop scenario that also runs
// on the emulated boards (closed_loop_scenario.hpp) share (issue 9 clean-up).
// Per sample, in the (abd, flex) plane, with u the move's unit direction, c
// the cross direction (u turned +90 deg) and start the initial joint angles:
//   e = |theta_ref - theta|,  a = u . (theta_ref - theta),
//   x = c . (theta - start),  p = u . (theta - start)         (all in deg)
// and the figures
//   rms_error_deg                       sqrt(mean e^2) over the run
//   steady_state_error_deg              mean e over t >= window_start_s
//   along_axis_rms_error_deg            sqrt(mean a^2) over the run
//   along_axis_steady_state_error_deg   mean |a| over t >= window_start_s
//   cross_axis_peak_deg                 max |x| over the run
//   cross_axis_rms_deg                  sqrt(mean x^2) over the run
//   final_progress_deg                  p of the last sample
//   saturated                           any sample with a limit active
// window_start_s is t_last - 0.5 s in both users (the steady-state window).
// The sums run in sample order, so the figures are those the experiment has
// always computed from its trace, to the last bit.
//
// Target-safe: no heap, no exceptions, constant work per sample.
#include <cmath>

#include <Eigen/Core>

namespace phalanx::sim {

struct TrackingFigures {
  int samples = 0;
  double rms_error_deg = 0.0;
  double steady_state_error_deg = 0.0;
  double along_axis_rms_error_deg = 0.0;
  double along_axis_steady_state_error_deg = 0.0;
  double cross_axis_peak_deg = 0.0;
  double cross_axis_rms_deg = 0.0;
  double final_progress_deg = 0.0;
  bool saturated = false;
};

class TrackingMetrics {
 public:
  TrackingMetrics(const Eigen::Vector2d& u, const Eigen::Vector2d& c, const Eigen::Vector2d& start,
                  double window_start_s)
      : u_(u), c_(c), start_(start), window_start_s_(window_start_s) {}

  /// One sample at time t (s): reference and true joint angles (abd, flex), rad.
  void add(double t, const Eigen::Vector2d& theta_ref, const Eigen::Vector2d& theta, bool saturated) {
    const Eigen::Vector2d dev = theta - start_;
    const double e = (theta_ref - theta).norm() * kRadToDeg;
    const double a = u_.dot(theta_ref - theta) * kRadToDeg;
    const double x = c_.dot(dev) * kRadToDeg;
    progress_ = u_.dot(dev) * kRadToDeg;
    if (t >= window_start_s_) {
      sse_sum_ += e;
      along_sse_sum_ += std::abs(a);
      ++sse_n_;
    }
    err2_ += e * e;
    along_err2_ += a * a;
    cross2_ += x * x;
    cross_peak_ = std::fmax(cross_peak_, std::abs(x));
    saturated_ = saturated_ || saturated;
    ++n_;
  }

  /// The figures so far (zeros before the first sample; the steady-state
  /// means zero while no sample is in the window).
  [[nodiscard]] TrackingFigures figures() const {
    TrackingFigures f;
    f.samples = n_;
    if (n_ == 0) return f;
    const auto nd = static_cast<double>(n_);
    f.rms_error_deg = std::sqrt(err2_ / nd);
    f.along_axis_rms_error_deg = std::sqrt(along_err2_ / nd);
    f.cross_axis_rms_deg = std::sqrt(cross2_ / nd);
    if (sse_n_ > 0) {
      f.steady_state_error_deg = sse_sum_ / static_cast<double>(sse_n_);
      f.along_axis_steady_state_error_deg = along_sse_sum_ / static_cast<double>(sse_n_);
    }
    f.cross_axis_peak_deg = cross_peak_;
    f.final_progress_deg = progress_;
    f.saturated = saturated_;
    return f;
  }

 private:
  static constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
  Eigen::Vector2d u_, c_, start_;
  double window_start_s_;
  double sse_sum_ = 0.0, along_sse_sum_ = 0.0, err2_ = 0.0, along_err2_ = 0.0, cross2_ = 0.0;
  double cross_peak_ = 0.0, progress_ = 0.0;
  int sse_n_ = 0, n_ = 0;
  bool saturated_ = false;
};

}  // namespace phalanx::sim
