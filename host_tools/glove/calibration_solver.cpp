#include "host_tools/glove/calibration_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/QR>

namespace phalanx::glove {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMmPerM = 1000.0;

using Rows = Eigen::VectorXd;
using Jac = Eigen::Matrix<double, Eigen::Dynamic, static_cast<int>(kCalibParams)>;

struct Eval {
  Rows r;
  Jac j;
  double merit = 0.0;
  double fit_sq = 0.0;
  std::size_t fit_rows = 0;
  double violation = 0.0;  // sum of squared range excursions (rad^2)
};

/// Everything of the problem that does not change between iterations.
class Model {
 public:
  Model(const SolverProblem& pr, const SolverConfig& cfg) : pr_(pr) {
    if (pr.kin == nullptr) throw std::invalid_argument("calibration solver: no hand kinematics");
    const control::Validation v = cfg.validate();
    if (!v.ok())
      throw std::invalid_argument("calibration solver: " + std::string(v.field) + " " + std::string(v.reason));
    for (const Opening& o : pr.openings) {
      if (o.counts.empty()) throw std::invalid_argument("calibration solver: an opening without samples");
      if (!(o.caliper_mm >= 0.0)) throw std::invalid_argument("calibration solver: a negative caliper opening");
      samples_ += o.counts.size();
      fit_rows_ += (o.caliper_mm <= static_cast<double>(cfg.pinch_mm) ? 3U : 1U) * o.counts.size();
    }
    if (samples_ == 0) throw std::invalid_argument("calibration solver: no openings");
    for (std::size_t i = 0; i < kCalibJoints; ++i) {
      const double g0 = pr.nominal(static_cast<Eigen::Index>(kCalibJoints + i));
      if (!(std::abs(g0) > 0.0) || !std::isfinite(g0))
        throw std::invalid_argument("calibration solver: nominal gain of a calibrated joint is zero");
      rho_(static_cast<Eigen::Index>(i)) = static_cast<double>(cfg.offset_width_deg) * kDeg;
      rho_(static_cast<Eigen::Index>(kCalibJoints + i)) = static_cast<double>(cfg.gain_width) * std::abs(g0);
      const CalibJoint cj = kCalibratedJoints[i];
      limits_[i] = pr.kin->limits(cj.finger, cj.joint);
    }
    // Each joint's count range over every sample: q = g x + b is linear, so the
    // samples stay inside the joint ranges iff the two extreme counts do.
    xmin_.setConstant(std::numeric_limits<double>::infinity());
    xmax_.setConstant(-std::numeric_limits<double>::infinity());
    for (const Opening& o : pr.openings) {
      for (const CalibCounts& x : o.counts) {
        xmin_ = xmin_.cwiseMin(x);
        xmax_ = xmax_.cwiseMax(x);
      }
    }
    // A joint whose counts do not vary is given a nominal one-count span, so
    // that w stays one to one (its gain is then bounded as if it did).
    xmax_ = xmax_.cwiseMax((xmin_.array() + kMinCountSpan).matrix());
    const double margin = static_cast<double>(cfg.feasibility_margin_deg) * kDeg;
    for (std::size_t i = 0; i < kCalibJoints; ++i) {
      for (const auto bi : {static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(kCalibJoints + i)}) {
        w_lo_(bi) = limits_[i].lower + margin;
        w_hi_(bi) = limits_[i].upper - margin;
      }
    }
    const CalibParams u0 = from_w(CalibParams::Zero());
    for (Eigen::Index c = 0; c < static_cast<Eigen::Index>(kCalibParams); ++c) {
      du_dw_.col(c) = from_w(CalibParams::Unit(c)) - u0;
    }
    pinch_mm_ = static_cast<double>(cfg.pinch_mm);
    well_m_ = static_cast<double>(cfg.well_exponent);
    well_w_ = std::sqrt(static_cast<double>(samples_)) * static_cast<double>(cfg.well_weight_mm);
    range_w_ = static_cast<double>(cfg.range_weight_mm_per_deg) / kDeg;
  }

  [[nodiscard]] CalibParams params(const CalibParams& u) const { return pr_.nominal + rho_.cwiseProduct(u); }
  [[nodiscard]] CalibParams to_u(const CalibParams& p) const { return (p - pr_.nominal).cwiseQuotient(rho_); }
  // Box variables w (rad): per joint the angles its two extreme sample
  // counts map to, w = [q(xmin) of the five; q(xmax) of the five]. q = g x + b
  // is linear in x, so every sample is inside the joint ranges iff each w is
  // inside [lower, upper] (less a margin against rounding): feasibility is a
  // box in w, enforced exactly by clamping (SPEC §6: no solution drives the
  // robot outside its joint ranges). u <-> w is affine and one to one.
  [[nodiscard]] CalibParams to_w(const CalibParams& u) const {
    const CalibParams p = params(u);
    CalibParams w;
    w.head<kCalibJoints>() = p.tail<kCalibJoints>().cwiseProduct(xmin_) + p.head<kCalibJoints>();
    w.tail<kCalibJoints>() = p.tail<kCalibJoints>().cwiseProduct(xmax_) + p.head<kCalibJoints>();
    return w;
  }
  [[nodiscard]] CalibParams from_w(const CalibParams& w) const {
    CalibParams p;
    const CalibCounts g = (w.tail<kCalibJoints>() - w.head<kCalibJoints>()).cwiseQuotient(xmax_ - xmin_);
    p.tail<kCalibJoints>() = g;
    p.head<kCalibJoints>() = w.head<kCalibJoints>() - g.cwiseProduct(xmin_);
    return to_u(p);
  }
  /// du/dw (constant: the map is affine).
  [[nodiscard]] const Eigen::Matrix<double, kCalibParams, kCalibParams>& du_dw() const { return du_dw_; }
  [[nodiscard]] const CalibParams& w_lower() const { return w_lo_; }
  [[nodiscard]] const CalibParams& w_upper() const { return w_hi_; }
  [[nodiscard]] CalibParams clamp_w(const CalibParams& w) const { return w.cwiseMax(w_lo_).cwiseMin(w_hi_); }

  [[nodiscard]] Eigen::Index rows() const { return static_cast<Eigen::Index>(fit_rows_ + kCalibParams + kCalibJoints); }

  [[nodiscard]] Eval eval(const CalibParams& u, bool jacobian) const {
    const CalibParams p = params(u);
    Eval e;
    e.r.resize(rows());
    if (jacobian) e.j.setZero(rows(), static_cast<Eigen::Index>(kCalibParams));
    std::array<double, kCalibJoints> viol_sq{};
    std::array<Eigen::Matrix<double, 1, kCalibParams>, kCalibJoints> viol_grad{};
    for (auto& g : viol_grad) g.setZero();
    Eigen::Index row = 0;
    for (const Opening& o : pr_.openings) {
      const bool pinch = o.caliper_mm <= pinch_mm_;
      for (const CalibCounts& x : o.counts) {
        const CalibCounts q = calibrated_joints(p, x);
        // dq_j/du: offset column rho_b, gain column x_j rho_g.
        const PinchGeometry g = pinch_geometry(*pr_.kin, q.head<3>(), q.tail<2>());
        Eigen::Matrix<double, 3, kCalibParams> dtip;
        if (jacobian) {
          for (std::size_t i = 0; i < kCalibJoints; ++i) {
            const auto ii = static_cast<Eigen::Index>(i);
            dtip.col(ii) = kMmPerM * g.jacobian.col(ii) * rho_(ii);
            dtip.col(ii + static_cast<Eigen::Index>(kCalibJoints)) =
                kMmPerM * g.jacobian.col(ii) * x(ii) * rho_(ii + static_cast<Eigen::Index>(kCalibJoints));
          }
        }
        if (pinch) {
          e.r.segment<3>(row) = kMmPerM * g.diff;
          if (jacobian) e.j.middleRows<3>(row) = dtip;
          row += 3;
        } else {
          const double d = g.diff.norm();
          e.r(row) = kMmPerM * d - o.caliper_mm;
          if (jacobian && d > 0.0) e.j.row(row) = (g.diff.transpose() / d) * dtip;
          row += 1;
        }
        for (std::size_t i = 0; i < kCalibJoints; ++i) {
          const auto ii = static_cast<Eigen::Index>(i);
          double ex = 0.0;
          if (q(ii) < limits_[i].lower) ex = q(ii) - limits_[i].lower;
          if (q(ii) > limits_[i].upper) ex = q(ii) - limits_[i].upper;
          if (ex == 0.0) continue;
          viol_sq[i] += ex * ex;
          if (jacobian) {
            viol_grad[i](ii) += ex * rho_(ii);
            viol_grad[i](ii + static_cast<Eigen::Index>(kCalibJoints)) +=
                ex * x(ii) * rho_(ii + static_cast<Eigen::Index>(kCalibJoints));
          }
        }
      }
    }
    e.fit_rows = static_cast<std::size_t>(row);
    e.fit_sq = e.r.head(row).squaredNorm();
    const double half_m = 0.5 * well_m_;
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(kCalibParams); ++i) {
      const double a = std::abs(u(i));
      e.r(row) = well_w_ * std::copysign(std::pow(a, half_m), u(i));
      if (jacobian) e.j(row, i) = well_w_ * half_m * std::pow(a, half_m - 1.0);
      ++row;
    }
    for (std::size_t i = 0; i < kCalibJoints; ++i) {
      const double s = std::sqrt(viol_sq[i]);
      e.violation += viol_sq[i];
      e.r(row) = range_w_ * s;
      if (jacobian && s > 0.0) e.j.row(row) = range_w_ * viol_grad[i] / s;
      ++row;
    }
    e.merit = 0.5 * e.r.squaredNorm();
    return e;
  }

 private:
  const SolverProblem& pr_;
  CalibParams rho_ = CalibParams::Ones();
  std::array<JointLimits, kCalibJoints> limits_{};
  static constexpr double kMinCountSpan = 1.0;
  CalibCounts xmin_ = CalibCounts::Zero();
  CalibCounts xmax_ = CalibCounts::Zero();
  CalibParams w_lo_ = CalibParams::Zero();
  CalibParams w_hi_ = CalibParams::Zero();
  Eigen::Matrix<double, kCalibParams, kCalibParams> du_dw_ = Eigen::Matrix<double, kCalibParams, kCalibParams>::Zero();
  std::size_t samples_ = 0;
  std::size_t fit_rows_ = 0;
  double pinch_mm_ = 0.0;
  double well_m_ = 2.0;
  double well_w_ = 0.0;
  double range_w_ = 0.0;
};

using Square = Eigen::Matrix<double, kCalibParams, kCalibParams>;

class Solver {
 public:
  Solver(const SolverProblem& pr, const SolverConfig& cfg, SolverMethod method)
      : model_(pr, cfg), cfg_(cfg), method_(method) {}

  SolveResult run(const CalibParams& start) {
    return method_ == SolverMethod::pseudo_inverse ? run_pseudo_inverse(start) : run_bounded(start);
  }

 private:
  static constexpr double kLmFloor = 1e-9;
  static constexpr double kLmRaise = 4.0;
  static constexpr double kLmLower = 3.0;
  static constexpr double kLmMax = 1e12;
  static constexpr double kLmMin = 1e-12;
  static constexpr double kGolden = 0.6180339887498949;

  /// The plain iteration u += -pinv(J) r with full steps (the thesis's
  /// unstable reference): only the range rows speak for the ranges.
  SolveResult run_pseudo_inverse(const CalibParams& start) {
    CalibParams u = model_.to_u(start);
    Eval e = model_.eval(u, true);
    SolveResult res;
    res.merit_history.push_back(e.merit);
    res.stop = "iterations";
    const auto max_it = static_cast<std::size_t>(cfg_.max_iterations);
    for (std::size_t k = 1; k <= max_it; ++k) {
      res.iterations = k;
      const CalibParams du = -Eigen::CompleteOrthogonalDecomposition<Jac>(e.j).solve(e.r);
      Eval next = model_.eval(u + du, true);
      if (!std::isfinite(next.merit)) {
        res.stop = "diverged";
        break;
      }
      u += du;
      if (accept(res, e, std::move(next), du.norm())) break;
    }
    return finish(res, u, e);
  }

  /// FR and LM on the box variables w: the start is clamped into the box,
  /// every trial point too, and the variables at a bound whose gradient
  /// points out of the box are held there for the step (an active set, so
  /// that a blocked direction does not stall the others).
  SolveResult run_bounded(const CalibParams& start) {
    CalibParams w = model_.clamp_w(model_.to_w(model_.to_u(start)));
    CalibParams u = model_.from_w(w);
    Eval e = model_.eval(u, true);
    SolveResult res;
    res.merit_history.push_back(e.merit);
    res.stop = "iterations";
    const auto max_it = static_cast<std::size_t>(cfg_.max_iterations);
    const auto restart_every = static_cast<std::size_t>(cfg_.restart_interval);
    double prev_s_norm = 0.0;
    CalibParams prev_dir = CalibParams::Zero();
    double lambda = static_cast<double>(cfg_.lm_lambda0);
    for (std::size_t k = 1; k <= max_it; ++k) {
      res.iterations = k;
      const Jac jw = e.j * model_.du_dw();
      const CalibParams grad = jw.transpose() * e.r;
      const CalibParams free = free_mask(w, grad);
      const Jac jf = jw * free.asDiagonal();
      const CalibParams gf = free.cwiseProduct(grad);
      CalibParams trial = w;
      if (method_ == SolverMethod::levenberg_marquardt) {
        const Square a = jf.transpose() * jf;
        Square damped = a;
        damped.diagonal() += lambda * (a.diagonal().array() + kLmFloor).matrix();
        trial = model_.clamp_w(w - damped.ldlt().solve(gf));
        if (!(model_.eval(model_.from_w(trial), false).merit < e.merit)) {
          lambda *= kLmRaise;
          if (lambda > kLmMax) {
            res.stop = "no descent";
            res.converged = stationary(w, u, jf, e.r);
            break;
          }
          continue;
        }
        lambda = std::max(lambda / kLmLower, kLmMin);
      } else {
        // Fletcher-Reeves (eq 4.11-4.13) on the Gauss-Newton steps s,
        // restarted to s every restart_interval iterations (conjugacy decays
        // on a non-quadratic merit, and the active set changes), whenever
        // the conjugate direction is no descent, and when the line search
        // finds nothing along it; last resort: steepest descent.
        const CalibParams s = gauss_newton(jf, e.r);
        const bool restart = prev_s_norm <= 0.0 || (k - 1) % restart_every == 0;
        CalibParams dir = s;
        if (!restart) dir = free.cwiseProduct(s + (s.squaredNorm() / prev_s_norm) * prev_dir);
        if (gf.dot(dir) >= 0.0) dir = s;
        double alpha = line_search(w, dir, e.merit);
        if (alpha == 0.0 && dir != s) {
          dir = s;
          alpha = line_search(w, dir, e.merit);
        }
        const double gnorm = gf.norm();
        if (alpha == 0.0 && gnorm > 0.0) {
          dir = -gf * (std::max(s.norm(), static_cast<double>(cfg_.step_tol)) / gnorm);
          alpha = line_search(w, dir, e.merit);
        }
        if (alpha == 0.0) {
          res.stop = "no descent";
          res.converged = stationary(w, u, jf, e.r);
          break;
        }
        prev_s_norm = s.squaredNorm();
        prev_dir = dir;
        trial = model_.clamp_w(w + alpha * dir);
      }
      const CalibParams next_u = model_.from_w(trial);
      Eval next = model_.eval(next_u, true);
      if (!std::isfinite(next.merit)) {
        res.stop = "diverged";
        break;
      }
      const double step = (next_u - u).norm();
      w = trial;
      u = next_u;
      if (accept(res, e, std::move(next), step)) break;
    }
    return finish(res, u, e);
  }

  /// Takes the new point; true when the iteration stops on step or error.
  bool accept(SolveResult& res, Eval& e, Eval next, double step) const {
    const double before = e.merit;
    e = std::move(next);
    if (e.merit > before) {
      res.monotone = false;
      ++res.rises;
    }
    res.merit_history.push_back(e.merit);
    if (step < static_cast<double>(cfg_.step_tol)) {
      res.stop = "step";
      res.converged = true;
      return true;
    }
    if (before - e.merit >= 0.0 && before - e.merit <= static_cast<double>(cfg_.error_tol) * before) {
      res.stop = "error";
      res.converged = true;
      return true;
    }
    return false;
  }

  SolveResult& finish(SolveResult& res, const CalibParams& u, const Eval& e) const {
    res.params = model_.params(u);
    res.merit = e.merit;
    res.feasible = e.violation == 0.0;
    res.fit_rms_mm = e.fit_rows > 0 ? std::sqrt(e.fit_sq / static_cast<double>(e.fit_rows)) : 0.0;
    return res;
  }

  /// 1 for a free variable, 0 for one at a bound that the gradient pushes
  /// out of the box.
  [[nodiscard]] CalibParams free_mask(const CalibParams& w, const CalibParams& grad) const {
    CalibParams f = CalibParams::Ones();
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(kCalibParams); ++i) {
      const bool at_lower = w(i) <= model_.w_lower()(i) && grad(i) > 0.0;
      const bool at_upper = w(i) >= model_.w_upper()(i) && grad(i) < 0.0;
      if (at_lower || at_upper) f(i) = 0.0;
    }
    return f;
  }

  /// The Gauss-Newton step -pinv(J) r (minimum norm: zero on held variables).
  [[nodiscard]] static CalibParams gauss_newton(const Jac& j, const Rows& r) {
    return -Eigen::CompleteOrthogonalDecomposition<Jac>(j).solve(r);
  }

  /// No direction lowers the merit: a stationary point if the clamped
  /// Gauss-Newton step on the free variables moves u by less than the step
  /// tolerance.
  [[nodiscard]] bool stationary(const CalibParams& w, const CalibParams& u, const Jac& jf, const Rows& r) const {
    return (model_.from_w(model_.clamp_w(w + gauss_newton(jf, r))) - u).norm() < static_cast<double>(cfg_.step_tol);
  }

  [[nodiscard]] double phi(const CalibParams& w, const CalibParams& dir, double alpha) const {
    const double m = model_.eval(model_.from_w(model_.clamp_w(w + alpha * dir)), false).merit;
    return std::isfinite(m) ? m : std::numeric_limits<double>::infinity();
  }

  /// alpha minimising the merit along the clamped path w + alpha dir: a
  /// bracket by doubling or halving from 1, then golden-section search inside
  /// it (MATLAB's fminsearch in the thesis). 0 if no step down to
  /// line_search_min_step lowers the merit.
  [[nodiscard]] double line_search(const CalibParams& w, const CalibParams& dir, double f0) const {
    const auto max_step = static_cast<double>(cfg_.line_search_max_step);
    const auto min_step = static_cast<double>(cfg_.line_search_min_step);
    double a = 0.0;
    double b = 1.0;
    double fb = phi(w, dir, b);
    double c = 0.0;
    if (fb < f0) {
      c = 2.0 * b;
      double fc = phi(w, dir, c);
      while (fc < fb && c < max_step) {
        a = b;
        b = c;
        fb = fc;
        c *= 2.0;
        fc = phi(w, dir, c);
      }
    } else {
      c = b;
      while (!(fb < f0) && b > min_step) {
        c = b;
        b *= 0.5;
        fb = phi(w, dir, b);
      }
      if (!(fb < f0)) return 0.0;
    }
    double best = b;
    double fbest = fb;
    double lo = a;
    double hi = c;
    double x1 = hi - kGolden * (hi - lo);
    double x2 = lo + kGolden * (hi - lo);
    double f1 = phi(w, dir, x1);
    double f2 = phi(w, dir, x2);
    const auto iters = static_cast<int>(cfg_.line_search_iterations);
    for (int i = 0; i <= iters; ++i) {
      if (f1 < fbest) {
        best = x1;
        fbest = f1;
      }
      if (f2 < fbest) {
        best = x2;
        fbest = f2;
      }
      if (i == iters) break;
      if (f1 < f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - kGolden * (hi - lo);
        f1 = phi(w, dir, x1);
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + kGolden * (hi - lo);
        f2 = phi(w, dir, x2);
      }
    }
    return best;
  }

  Model model_;
  const SolverConfig& cfg_;
  SolverMethod method_;
};

}  // namespace

const char* method_name(SolverMethod m) {
  switch (m) {
    case SolverMethod::fletcher_reeves:
      return "fletcher_reeves";
    case SolverMethod::pseudo_inverse:
      return "pseudo_inverse";
    case SolverMethod::levenberg_marquardt:
      return "levenberg_marquardt";
  }
  return "?";
}

CalibParams calibrated_params(const HandMap& map) {
  CalibParams p;
  for (std::size_t i = 0; i < kCalibJoints; ++i) {
    const JointSensorMap& m = map[kCalibratedJoints[i].finger][kCalibratedJoints[i].joint];
    p(static_cast<Eigen::Index>(i)) = m.offset;
    p(static_cast<Eigen::Index>(kCalibJoints + i)) = m.gain;
  }
  return p;
}

void set_calibrated_params(HandMap& map, const CalibParams& p) {
  for (std::size_t i = 0; i < kCalibJoints; ++i) {
    JointSensorMap& m = map[kCalibratedJoints[i].finger][kCalibratedJoints[i].joint];
    m.offset = p(static_cast<Eigen::Index>(i));
    m.gain = p(static_cast<Eigen::Index>(kCalibJoints + i));
  }
}

CalibCounts calibrated_joints(const CalibParams& p, const CalibCounts& counts) {
  return p.tail<kCalibJoints>().cwiseProduct(counts) + p.head<kCalibJoints>();
}

SolveResult solve(const SolverProblem& problem, const CalibParams& start, SolverMethod method,
                  const SolverConfig& cfg) {
  Solver s(problem, cfg, method);
  return s.run(start);
}

}  // namespace phalanx::glove
