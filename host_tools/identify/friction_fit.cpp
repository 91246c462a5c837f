#include "host_tools/identify/friction_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "firmware/identify/identification.hpp"

namespace phalanx::host::identify {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr std::size_t kThesisRuns = firmware::kIdRuns;
constexpr std::uint8_t kPhaseDone = static_cast<std::uint8_t>(firmware::IdPhase::done);

double sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

std::string fmt(const char* f, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

/// One run's samples as the fits use them: the duty's torque, and the
/// velocity and acceleration (central differences) at the time the torque
/// acted, i.e. `lag` later than logged (linear interpolation between
/// samples; the last samples, which have no later velocity, are left out).
struct Series {
  double dt = 0.0;
  std::vector<double> v, a, tau;
};

Series series(const IdLog& log, const IdRun& r, double kt, double lag) {
  Series s;
  s.dt = r.sample_period;
  if (r.size < 3) return s;
  const auto v = [&](std::size_t k) { return log.velocity[r.begin + k]; };
  std::vector<double> a(r.size, 0.0);
  for (std::size_t k = 0; k < r.size; ++k) {
    if (k == 0) {
      a[k] = (v(1) - v(0)) / s.dt;
    } else if (k + 1 == r.size) {
      a[k] = (v(k) - v(k - 1)) / s.dt;
    } else {
      a[k] = (v(k + 1) - v(k - 1)) / (2.0 * s.dt);
    }
  }
  const double shift = std::max(0.0, lag / s.dt);
  const auto whole = static_cast<std::size_t>(shift);
  const double frac = shift - static_cast<double>(whole);
  for (std::size_t k = 0; k + whole + 1 < r.size; ++k) {
    const std::size_t j = k + whole;
    s.v.push_back((1.0 - frac) * v(j) + frac * v(j + 1));
    s.a.push_back((1.0 - frac) * a[j] + frac * a[j + 1]);
    s.tau.push_back(kt * log.duty[r.begin + k]);
  }
  return s;
}

struct Solved {
  VectorXd x;
  double condition = 0.0;
  double condition_scaled = 0.0;
  double sse_ls = 0.0;
};

/// sigma_max / sigma_min, or infinity when rank-deficient to working precision.
double condition_of(const Eigen::JacobiSVD<MatrixXd>& svd) {
  const VectorXd& sv = svd.singularValues();
  const double smin = sv(sv.size() - 1);
  constexpr double kSingular = 1.0e-12;  // columns that are the same
  return smin > kSingular * sv(0) ? sv(0) / smin : std::numeric_limits<double>::infinity();
}

Solved solve(const MatrixXd& A, const VectorXd& y) {
  Solved s;
  const Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  s.condition = condition_of(svd);
  // The same with every column scaled to unit length: the condition number
  // no longer depends on the columns' units or on how a routine scales its
  // rows (thesis: v, sgn v; Connette: energy-like integrals), so routines can
  // be compared on it (and it is the optimum of diagonal column scaling to
  // within sqrt(columns), van der Sluis 1969).
  const VectorXd norms = A.colwise().norm();
  if ((norms.array() > 0.0).all()) {
    const MatrixXd scaled = A * norms.cwiseInverse().asDiagonal();
    s.condition_scaled = condition_of(Eigen::JacobiSVD<MatrixXd>(scaled));
  } else {
    s.condition_scaled = std::numeric_limits<double>::infinity();
  }
  s.x = svd.solve(y);
  s.sse_ls = (A * s.x - y).squaredNorm();
  return s;
}

struct Samples {
  std::vector<double> v, a, tau;
};

/// The friction runs' samples: the common ground of every sse.
Samples friction_samples(const std::vector<Series>& runs) {
  Samples s;
  for (std::size_t r = 0; r < kThesisRuns && r < runs.size(); ++r) {
    s.v.insert(s.v.end(), runs[r].v.begin(), runs[r].v.end());
    s.a.insert(s.a.end(), runs[r].a.begin(), runs[r].a.end());
    s.tau.insert(s.tau.end(), runs[r].tau.begin(), runs[r].tau.end());
  }
  return s;
}

double torque_sse(const Samples& s, double I, double b, double c) {
  double sse = 0.0;
  for (std::size_t k = 0; k < s.v.size(); ++k) {
    const double e = s.tau[k] - (I * s.a[k] + b * s.v[k] + c * sign(s.v[k]));
    sse += e * e;
  }
  return sse;
}

void judge(Fit& f, double max_condition, std::size_t min_rows) {
  if (f.rows < min_rows) f.reasons.push_back("too few rows: " + std::to_string(f.rows));
  if (!std::isfinite(f.condition)) {
    f.reasons.emplace_back("singular LS matrix");
  } else if (f.condition > max_condition) {
    f.reasons.push_back(fmt("ill-conditioned: condition %.3g above %.3g", f.condition, max_condition));
  }
  if (!(f.b >= 0.0)) f.reasons.push_back(fmt("b = %.4g is negative", f.b));
  if (!(f.c >= 0.0)) f.reasons.push_back(fmt("c = %.4g is negative", f.c));
  if (f.I_fitted && !(f.I > 0.0)) f.reasons.push_back(fmt("I = %.4g is not positive", f.I));
  f.feasible = f.reasons.empty();
}

Fit thesis(const FitOptions& o, const Samples& s) {
  Fit f;
  f.routine = "thesis";
  f.I = o.nominal_inertia;
  const auto n = static_cast<Eigen::Index>(s.v.size());
  f.rows = s.v.size();
  MatrixXd A(n, 2);
  MatrixXd Ad(n, 3);
  VectorXd y(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    A(k, 0) = s.v[i];
    A(k, 1) = sign(s.v[i]);
    Ad(k, 0) = s.v[i];
    Ad(k, 1) = s.v[i] > 0.0 ? 1.0 : 0.0;
    Ad(k, 2) = s.v[i] < 0.0 ? -1.0 : 0.0;
    y(k) = s.tau[i] - o.nominal_inertia * s.a[i];
  }
  if (n < 2) {
    f.condition = std::numeric_limits<double>::infinity();
    judge(f, o.max_condition, 2);
    return f;
  }
  const Solved sym = solve(A, y);
  f.b = sym.x(0);
  f.c = sym.x(1);
  f.condition = sym.condition;
  f.condition_scaled = sym.condition_scaled;
  f.sse_ls = sym.sse_ls;
  const Solved dir = solve(Ad, y);
  f.c_pos = dir.x(1);
  f.c_neg = dir.x(2);
  f.sse = torque_sse(s, f.I, f.b, f.c);
  judge(f, o.max_condition, 2 * kThesisRuns);
  if (!(f.c_pos >= 0.0) || !(f.c_neg >= 0.0)) f.reasons.emplace_back("a per-direction c is negative");
  f.feasible = f.reasons.empty();
  return f;
}

enum class ConnetteVariant { i_free, i_fixed, c_fixed };

Fit connette(const std::vector<Series>& runs, const FitOptions& o, const Samples& s, ConnetteVariant variant,
             double c_fixed) {
  Fit f;
  f.routine = variant == ConnetteVariant::i_free    ? "connette_i_free"
              : variant == ConnetteVariant::i_fixed ? "connette_i_fixed"
                                                    : "connette_c_fixed";
  // Rows: consecutive sample pairs inside each run (friction runs and the inertia segment).
  std::vector<std::array<double, 4>> rows;  // [I col, b col, c col, rhs]
  for (const Series& run : runs) {
    const double dt = run.dt;
    for (std::size_t k = 0; k + 1 < run.v.size(); ++k) {
      const double v0 = run.v[k];
      const double v1 = run.v[k + 1];
      const double t0 = run.tau[k];
      const double t1 = run.tau[k + 1];
      rows.push_back({(v1 * v1 - v0 * v0) / 2.0, dt / 2.0 * (v1 * v1 + v0 * v0),
                      dt / 2.0 * (std::abs(v1) + std::abs(v0)), dt / 2.0 * (t1 * v1 + t0 * v0)});
    }
  }
  const auto n = static_cast<Eigen::Index>(rows.size());
  f.rows = rows.size();
  const Eigen::Index cols = variant == ConnetteVariant::i_free ? 3 : 2;
  MatrixXd A(n, cols);
  VectorXd y(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto& r = rows[static_cast<std::size_t>(k)];
    switch (variant) {
      case ConnetteVariant::i_free:
        A(k, 0) = r[0];
        A(k, 1) = r[1];
        A(k, 2) = r[2];
        y(k) = r[3];
        break;
      case ConnetteVariant::i_fixed:
        A(k, 0) = r[1];
        A(k, 1) = r[2];
        y(k) = r[3] - o.nominal_inertia * r[0];
        break;
      case ConnetteVariant::c_fixed:
        A(k, 0) = r[0];
        A(k, 1) = r[1];
        y(k) = r[3] - c_fixed * r[2];
        break;
    }
  }
  if (n < cols) {
    f.condition = std::numeric_limits<double>::infinity();
    judge(f, o.max_condition, static_cast<std::size_t>(cols));
    return f;
  }
  const Solved sol = solve(A, y);
  f.condition = sol.condition;
  f.condition_scaled = sol.condition_scaled;
  f.sse_ls = sol.sse_ls;
  switch (variant) {
    case ConnetteVariant::i_free:
      f.I = sol.x(0);
      f.b = sol.x(1);
      f.c = sol.x(2);
      f.I_fitted = true;
      break;
    case ConnetteVariant::i_fixed:
      f.I = o.nominal_inertia;
      f.b = sol.x(0);
      f.c = sol.x(1);
      break;
    case ConnetteVariant::c_fixed:
      f.I = sol.x(0);
      f.b = sol.x(1);
      f.c = c_fixed;
      f.I_fitted = true;
      break;
  }
  f.sse = torque_sse(s, f.I, f.b, f.c);
  judge(f, o.max_condition, 2 * kThesisRuns);
  return f;
}

Fit inertia(const IdLog& log, const std::vector<Series>& runs, const FitOptions& o, const Samples& s) {
  Fit f;
  f.routine = "inertia";
  f.I_fitted = true;
  if (!log.has_inertia_segment() || runs.size() <= firmware::kIdInertiaRun) {
    f.condition = std::numeric_limits<double>::infinity();
    f.reasons.emplace_back("the log has no inertia segment");
    return f;
  }
  const Series& run = runs[firmware::kIdInertiaRun];
  const auto n = static_cast<Eigen::Index>(run.v.size());
  f.rows = run.v.size();
  MatrixXd A(n, 3);
  VectorXd y(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    A(k, 0) = run.a[i];
    A(k, 1) = run.v[i];
    A(k, 2) = sign(run.v[i]);
    y(k) = run.tau[i];
  }
  if (n < 3) {
    f.condition = std::numeric_limits<double>::infinity();
    judge(f, o.max_condition, 3);
    return f;
  }
  const Solved sol = solve(A, y);
  f.I = sol.x(0);
  f.b = sol.x(1);
  f.c = sol.x(2);
  f.condition = sol.condition;
  f.condition_scaled = sol.condition_scaled;
  f.sse_ls = sol.sse_ls;
  f.sse = torque_sse(s, f.I, f.b, f.c);
  judge(f, o.max_condition, 3);
  return f;
}

void check_data(const IdLog& log, const FitOptions& o, MotorFit& m) {
  if (log.phase != kPhaseDone) {
    m.problems.push_back("the sequence did not finish: phase " + phase_name(log.phase) + ", error " +
                         error_name(log.error));
  }
  for (std::size_t r = 0; r < log.runs.size(); ++r) {
    const IdRun& run = log.runs[r];
    const bool friction_run = r < kThesisRuns;
    if (friction_run && run.size < o.min_samples_per_run) {
      m.problems.push_back("run " + std::to_string(r) + ": " + std::to_string(run.size) + " samples, at least " +
                           std::to_string(o.min_samples_per_run) + " needed");
      continue;
    }
    if (run.size == 0) continue;
    double mean_abs = 0.0;
    for (std::size_t k = 0; k < run.size; ++k) mean_abs += std::abs(log.velocity[run.begin + k]);
    mean_abs /= static_cast<double>(run.size);
    if (!(std::abs(run.velocity) > 0.0) || mean_abs < o.stall_fraction * std::abs(run.velocity)) {
      m.problems.push_back("run " + std::to_string(r) + ": the motor did not move (stall): mean |v| " +
                           fmt("%.3f rad/s of %.3f commanded", mean_abs, std::abs(run.velocity)));
    }
  }
  if (!(log.v100 > 0.0)) m.problems.emplace_back("no velocity level: the workspace cannot hold one");
  const double drift = log.temperature_max() - log.temperature_min();
  if (drift > o.max_temperature_drift) {
    m.problems.push_back(
        fmt("temperature drift %.2f K over the sequence, above %.2f K", drift, o.max_temperature_drift));
  }
}

}  // namespace

double first_order_velocity_lag(double cutoff, double period) {
  if (!(cutoff > 0.0) || !(period > 0.0)) return 0.0;
  const double a = std::exp(-cutoff * period);
  return period * a / (1.0 - a) + period;
}

double Fit::friction(double v) const { return b * v + c * sign(v); }

const Fit* MotorFit::find(const std::string& routine) const {
  for (const Fit& f : fits) {
    if (f.routine == routine) return &f;
  }
  return nullptr;
}

bool MotorFit::feasible() const {
  const Fit* t = find("thesis");
  const Fit* i = find("inertia");
  return problems.empty() && t != nullptr && t->feasible && i != nullptr && i->feasible;
}

MotorFit fit_motor(const IdLog& log, const FitOptions& o) {
  MotorFit m;
  m.motor = log.motor + 1;
  if (!log.runs.empty()) {
    m.temperature_start = log.runs.front().temperature_start;
    const auto last = std::find_if(log.runs.rbegin(), log.runs.rend(), [](const IdRun& r) { return r.size > 0; });
    m.temperature_end = last == log.runs.rend() ? m.temperature_start : last->temperature_end;
    m.temperature_mean = log.temperature_mean();
  }
  check_data(log, o, m);
  std::vector<Series> runs;
  for (const IdRun& r : log.runs) runs.push_back(series(log, r, o.kt, o.velocity_lag));
  const Samples s = friction_samples(runs);
  m.fits.push_back(thesis(o, s));
  const double c_thesis = m.fits.back().c;
  m.fits.push_back(connette(runs, o, s, ConnetteVariant::i_free, 0.0));
  m.fits.push_back(connette(runs, o, s, ConnetteVariant::i_fixed, 0.0));
  m.fits.push_back(connette(runs, o, s, ConnetteVariant::c_fixed, c_thesis));
  m.fits.push_back(inertia(log, runs, o, s));
  if (!m.problems.empty()) {
    for (Fit& f : m.fits) {
      f.feasible = false;
      f.reasons.emplace_back("data refused (see the motor's problems)");
    }
  }
  return m;
}

void check_consistency(MotorFit& later, const std::vector<const MotorFit*>& earlier, double tolerance,
                       double inertia_tolerance) {
  if (earlier.empty()) return;
  for (Fit& f : later.fits) {
    if (f.routine != "thesis" && f.routine != "inertia") continue;
    double b = 0.0, c = 0.0, I = 0.0;
    std::size_t n = 0;
    for (const MotorFit* e : earlier) {
      const Fit* g = e->find(f.routine);
      if (g == nullptr) continue;
      b += g->b;
      c += g->c;
      I += g->I;
      ++n;
    }
    if (n == 0) continue;
    const auto off = [](double x, double mean, double tol) { return std::abs(x - mean) > tol * std::abs(mean); };
    const double nn = static_cast<double>(n);
    if (f.routine == "thesis" && (off(f.b, b / nn, tolerance) || off(f.c, c / nn, tolerance))) {
      f.reasons.push_back(
          fmt("inconsistent with earlier repetitions: b, c off their mean by more than %.0f %%", 100.0 * tolerance));
    }
    if (f.routine == "inertia" && off(f.I, I / nn, inertia_tolerance)) {
      f.reasons.push_back(fmt("inconsistent with earlier repetitions: I off their mean by more than %.0f %%",
                              100.0 * inertia_tolerance));
    }
    f.feasible = f.reasons.empty();
  }
}

}  // namespace phalanx::host::identify
