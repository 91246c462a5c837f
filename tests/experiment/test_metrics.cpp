#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>

#include "host_tools/experiment/metrics.hpp"

namespace ex = phalanx::experiment;

namespace {

constexpr double kDeg = M_PI / 180.0;

// A trace whose along-axis progress p(t) and cross-axis deviation x(t) (deg)
// and reference progress r(t) (deg) are given, for direction d from `start`.
ex::RunTrace make_trace(ex::Direction d, double duration, double dt, const std::function<double(double)>& p,
                        const std::function<double(double)>& x, const std::function<double(double)>& r) {
  ex::RunTrace tr;
  tr.dt = dt;
  tr.start = Eigen::Vector2d(0.1, 0.5);
  const Eigen::Vector2d u = ex::direction_unit(d);
  const Eigen::Vector2d c = ex::cross_unit(d);
  const auto n = static_cast<std::size_t>(std::llround(duration / dt));
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    tr.t.push_back(t);
    tr.theta.push_back(tr.start + (p(t) * u + x(t) * c) * kDeg);
    tr.theta_ref.push_back(tr.start + r(t) * u * kDeg);
    tr.saturated.push_back(0);
  }
  return tr;
}

ex::RunSpec spec(ex::Direction d, ex::Reference r = ex::Reference::step) {
  ex::RunSpec s;
  s.direction = d;
  s.reference = r;
  s.amplitude_deg = 5;
  s.move_start_s = 0.5;
  s.duration_s = 5;
  return s;
}

double zero(double) { return 0.0; }

}  // namespace

TEST(Metrics, FirstOrderRiseTimeIs2197Tau) {
  const double tau = 0.05;
  const double a = 5.0;
  for (const auto d : {ex::Direction::a, ex::Direction::e, ex::Direction::h}) {
    auto p = [&](double t) { return t < 0.5 ? 0.0 : a * (1.0 - std::exp(-(t - 0.5) / tau)); };
    auto r = [&](double t) { return t < 0.5 ? 0.0 : a; };
    const auto tr = make_trace(d, 5.0, 1e-4, p, zero, r);
    const ex::RunMetrics m = ex::compute_metrics(spec(d), tr);
    EXPECT_NEAR(m.rise_time_s, std::log(9.0) * tau, 1e-5) << ex::to_string(d);
    EXPECT_NEAR(m.rise_time_s / tau, 2.197, 1e-3);
    EXPECT_NEAR(m.overshoot_pct, 0.0, 1e-9);  // rounding of the projection only
    EXPECT_NEAR(m.cross_axis_peak_deg, 0.0, 1e-12);
    EXPECT_NEAR(m.steady_state_error_deg, 0.0, 1e-9);  // exp(-4.5/0.05): nothing left
    EXPECT_FALSE(m.saturated);
    // RMS of a * exp(-t/tau) over 5 s: a * sqrt(tau / 2 / 5), discretised.
    EXPECT_NEAR(m.rms_error_deg, a * std::sqrt(tau / 2.0 / 5.0), 2e-3);
  }
}

TEST(Metrics, UnderdampedSecondOrderOvershoot) {
  const double zeta = 0.5;
  const double wn = 40.0;
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  const double a = 5.0;
  auto p = [&](double t) {
    if (t < 0.5) return 0.0;
    const double s = t - 0.5;
    return a *
           (1.0 - std::exp(-zeta * wn * s) * (std::cos(wd * s) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * s)));
  };
  auto r = [&](double t) { return t < 0.5 ? 0.0 : a; };
  const auto tr = make_trace(ex::Direction::b, 5.0, 1e-4, p, zero, r);
  const ex::RunMetrics m = ex::compute_metrics(spec(ex::Direction::b), tr);
  const double expected = 100.0 * std::exp(-zeta * M_PI / std::sqrt(1 - zeta * zeta));  // 16.30 %
  EXPECT_NEAR(m.overshoot_pct, expected, 0.01);
  EXPECT_GT(m.rise_time_s, 0.0);
}

TEST(Metrics, CrossAxisPeakAndRms) {
  const double b = 0.3;
  auto x = [&](double t) { return b * std::sin(2 * M_PI * 2.0 * t); };  // 10 whole periods in 5 s
  auto step = [](double t) { return t < 0.5 ? 0.0 : 5.0; };
  const auto tr = make_trace(ex::Direction::c, 5.0, 1e-4, step, x, step);
  const ex::RunMetrics m = ex::compute_metrics(spec(ex::Direction::c), tr);
  EXPECT_NEAR(m.cross_axis_peak_deg, b, 1e-6);
  EXPECT_NEAR(m.cross_axis_rms_deg, b / std::sqrt(2.0), 1e-6);
  // The along axis follows exactly: the joint-space error is the cross deviation only.
  EXPECT_NEAR(m.rms_error_deg, b / std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(m.along_axis_rms_error_deg, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.rise_time_s, 0.0);  // the step is reached in one sample
}

TEST(Metrics, SteadyStateErrorUsesTheLastHalfSecondAndTheFullNorm) {
  // 0.1 deg short along the axis and 0.03 deg off across it in the last 0.5 s;
  // a much larger error before that must not count.
  auto p = [](double t) { return t < 0.5 ? 0.0 : (t < 4.4 ? 3.0 : 4.9); };
  auto x = [](double t) { return t < 4.4 ? 1.0 : 0.03; };
  auto r = [](double t) { return t < 0.5 ? 0.0 : 5.0; };
  const auto tr = make_trace(ex::Direction::g, 5.0, 1e-3, p, x, r);
  const ex::RunMetrics m = ex::compute_metrics(spec(ex::Direction::g), tr);
  EXPECT_NEAR(m.steady_state_error_deg, std::hypot(0.1, 0.03), 1e-9);
  EXPECT_NEAR(m.along_axis_steady_state_error_deg, 0.1, 1e-9);
  EXPECT_NEAR(m.rise_time_s, 3.9, 2e-3);  // 10 % at the step, 90 % only at 4.4 s
}

TEST(Metrics, RiseTimeNaNWhenNeverReached) {
  auto p = [](double t) { return t < 0.5 ? 0.0 : 4.0; };  // 80 % only
  auto r = [](double t) { return t < 0.5 ? 0.0 : 5.0; };
  const auto tr = make_trace(ex::Direction::a, 5.0, 1e-3, p, zero, r);
  const ex::RunMetrics m = ex::compute_metrics(spec(ex::Direction::a), tr);
  EXPECT_TRUE(std::isnan(m.rise_time_s));
  EXPECT_DOUBLE_EQ(m.overshoot_pct, 0.0);
  EXPECT_NEAR(m.steady_state_error_deg, 1.0, 1e-9);
}

TEST(Metrics, RmsErrorOfAConstantErrorIsThatError) {
  auto p = [](double) { return 0.0; };
  auto r = [](double) { return 5.0; };
  const auto tr = make_trace(ex::Direction::d, 5.0, 1e-3, p, zero, r);
  const ex::RunMetrics m = ex::compute_metrics(spec(ex::Direction::d), tr);
  EXPECT_NEAR(m.rms_error_deg, 5.0, 1e-9);
  EXPECT_NEAR(m.along_axis_rms_error_deg, 5.0, 1e-9);
  EXPECT_TRUE(std::isnan(m.rise_time_s));
}

TEST(Metrics, BlendedRiseTimeIsMeasuredFromTheStartOfTheMotion) {
  // Perfect tracking of a linear 0.5 s .. 1.5 s ramp: 10 % at 0.6 s, 90 % at 1.4 s.
  auto ramp = [](double t) { return 5.0 * std::clamp((t - 0.5) / 1.0, 0.0, 1.0); };
  const auto tr = make_trace(ex::Direction::f, 5.0, 1e-3, ramp, zero, ramp);
  const ex::RunMetrics m = ex::compute_metrics(spec(ex::Direction::f, ex::Reference::blended), tr);
  EXPECT_NEAR(m.rise_time_s, 0.8, 1e-9);
  EXPECT_NEAR(m.rms_error_deg, 0.0, 1e-9);
}

TEST(Metrics, MotionBeforeTheMoveStartIsNotARise) {
  // A blip to 100 % before the step must not count as the rise.
  auto p = [](double t) {
    if (t > 0.1 && t < 0.2) return 5.0;
    return t < 0.5 ? 0.0 : 5.0 * std::min(1.0, (t - 0.5) / 0.1);
  };
  auto r = [](double t) { return t < 0.5 ? 0.0 : 5.0; };
  const auto tr = make_trace(ex::Direction::a, 2.0, 1e-3, p, zero, r);
  const ex::RunMetrics m = ex::compute_metrics(spec(ex::Direction::a), tr);
  EXPECT_NEAR(m.rise_time_s, 0.08, 1e-9);
}

TEST(Metrics, SaturationFlag) {
  auto step = [](double t) { return t < 0.5 ? 0.0 : 5.0; };
  auto tr = make_trace(ex::Direction::a, 1.0, 1e-3, step, zero, step);
  EXPECT_FALSE(ex::compute_metrics(spec(ex::Direction::a), tr).saturated);
  tr.saturated[600] = 1;
  EXPECT_TRUE(ex::compute_metrics(spec(ex::Direction::a), tr).saturated);
}

TEST(Metrics, MalformedTracesAreRefused) {
  ex::RunTrace empty;
  EXPECT_THROW((void)ex::compute_metrics(spec(ex::Direction::a), empty), std::invalid_argument);
  auto step = [](double t) { return t < 0.5 ? 0.0 : 5.0; };
  auto tr = make_trace(ex::Direction::a, 1.0, 1e-3, step, zero, step);
  tr.theta.pop_back();
  EXPECT_THROW((void)ex::compute_metrics(spec(ex::Direction::a), tr), std::invalid_argument);
  EXPECT_FALSE(ex::check_trace(tr).empty());
}
