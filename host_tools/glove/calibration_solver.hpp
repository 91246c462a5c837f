#pragma once
// The Cartesian correction of the thesis (SPEC §6, §4.2, eq 4.5-4.13): the
// gains and offsets of the five thumb+index joints (thumb dist, abd, flex;
// index dist, flex; index abduction taken as zero) are corrected so that the
// robot's thumb-index fingertip distance matches the caliper openings.
//
// Parameters p = [offsets (rad); gains (rad/count)] of those five joints, in
// that order. The solver works on u = (p - p0) / rho: p0 the nominal set (the
// baseline the correction starts from), rho the well widths (offset_width,
// gain_width * |g0|), so that rows and unknowns are of one scale.
//
// Rows (all in mm):
//  - per sample of an opening: robot tip distance - caliper; a pinch (caliper
//    <= pinch_mm) gives the tip difference vector (3 rows: the tips meet);
//  - potential wells (eq 4.8) around p0: sqrt(N) * well_weight *
//    sign(u) |u|^(m/2), m = well_exponent, so that the squared row is the well
//    N * w^2 * |u|^m: flat near p0, steep beyond the widths;
//  - joint ranges: per joint, range_weight * sqrt(sum over samples of the
//    squared excursion beyond [lower, upper]): zero inside.
//
// Methods:
//  - fletcher_reeves (thesis eq 4.11-4.13): dp(1) = -pinv(J) r,
//    dp(k) = -pinv(J) r + gamma dp(k-1), gamma the ratio of the squared
//    Gauss-Newton step norms; restarted to the Gauss-Newton step every
//    restart_interval iterations, when dp is no descent direction, and when
//    the line search finds nothing along it (then steepest descent); step
//    length by a line search (bracket + golden section) on the merit;
//  - feasibility (FR and LM): the iteration runs on box variables w, the
//    angles each joint's extreme sample counts map to (q = g x + b is linear
//    in x, so the samples are inside the ranges iff the w are). The start and
//    every trial point are clamped into the box; variables held at a bound
//    by the gradient are left out of the step (an active set). Every solution
//    is feasible by construction; the range rows remain for the
//    pseudo-inverse;
//  - pseudo_inverse: the plain iteration dp = -pinv(J) r, full steps
//    (Griffin et al., the thesis's unstable version);
//  - levenberg_marquardt: damped least squares (J'J + lambda diag(J'J)) dp = -J'r
//    on the free box variables, lambda adapted on success and failure.
// pinv is Eigen's CompleteOrthogonalDecomposition (minimum-norm least squares).
// Stops on step size (|du| < step_tol) or error (relative merit decrease <
// error_tol), at most max_iterations.
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/params/param.hpp"
#include "host_tools/glove/pinch_kinematics.hpp"

namespace phalanx::glove {

inline constexpr std::size_t kCalibJoints = 5;
inline constexpr std::size_t kCalibParams = 2 * kCalibJoints;
using CalibParams = Eigen::Matrix<double, kCalibParams, 1>;
using CalibCounts = Eigen::Matrix<double, kCalibJoints, 1>;

/// (finger, joint) of the five calibrated joints, in parameter order.
struct CalibJoint {
  std::size_t finger;
  std::size_t joint;
};
inline constexpr std::array<CalibJoint, kCalibJoints> kCalibratedJoints{
    {{kThumb, kDist}, {kThumb, kAbd}, {kThumb, kFlex}, {kIndex, kDist}, {kIndex, kFlex}}};

/// [offsets; gains] of the five joints of a HandMap, and back.
[[nodiscard]] CalibParams calibrated_params(const HandMap& map);
void set_calibrated_params(HandMap& map, const CalibParams& p);

/// One caliper opening: its width and the weighted counts of the five joints
/// per sample.
struct Opening {
  double caliper_mm = 0.0;
  std::vector<CalibCounts> counts;
};

enum class SolverMethod { fletcher_reeves, pseudo_inverse, levenberg_marquardt };
[[nodiscard]] const char* method_name(SolverMethod m);

struct SolverConfig {
  float max_iterations = 50.0F;
  float step_tol = 1.0e-5F;        // |du| (units of the well widths)
  float error_tol = 1.0e-9F;       // relative merit decrease
  float offset_width_deg = 15.0F;  // rho of the offsets
  float gain_width = 0.3F;         // rho of the gains, relative to |g0|
  float well_exponent = 2.0F;      // m of eq 4.8 (quadratic: see the convergence study)
  float well_weight_mm = 2.0F;     // row value at |u| = 1, per sqrt(sample)
  float range_weight_mm_per_deg = 20.0F;
  float pinch_mm = 0.5F;              // an opening up to this is a pinch (tips meet)
  float line_search_max_step = 8.0F;  // largest alpha tried
  float line_search_iterations = 12.0F;
  float line_search_min_step = 1.0e-4F;    // smallest alpha tried before "no descent"
  float restart_interval = 5.0F;           // FR restarts to the Gauss-Newton step this often
  float feasibility_margin_deg = 1.0e-6F;  // projection keeps this far inside the ranges
  float lm_lambda0 = 1.0e-3F;

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(control::ParamMeta{"max_iterations", "", 1.0F, 1000.0F, "iteration limit"}, self.max_iterations);
    v(control::ParamMeta{"step_tol", "", 0.0F, 1.0F, "stop when the step is below this"}, self.step_tol);
    v(control::ParamMeta{"error_tol", "", 0.0F, 1.0F, "stop when the merit falls by less (relative)"}, self.error_tol);
    v(control::ParamMeta{"offset_width_deg", "deg", 0.1F, 90.0F, "potential-well width of the offsets"},
      self.offset_width_deg);
    v(control::ParamMeta{"gain_width", "", 0.01F, 2.0F, "potential-well width of the gains (relative)"},
      self.gain_width);
    v(control::ParamMeta{"well_exponent", "", 2.0F, 16.0F, "m of the potential well"}, self.well_exponent);
    v(control::ParamMeta{"well_weight_mm", "mm", 0.0F, 100.0F, "potential-well row at the width"}, self.well_weight_mm);
    v(control::ParamMeta{"range_weight_mm_per_deg", "mm/deg", 0.0F, 1.0e4F, "joint-range row per degree outside"},
      self.range_weight_mm_per_deg);
    v(control::ParamMeta{"pinch_mm", "mm", 0.0F, 10.0F, "openings up to this are pinches"}, self.pinch_mm);
    v(control::ParamMeta{"line_search_max_step", "", 1.0F, 100.0F, "largest line-search step"},
      self.line_search_max_step);
    v(control::ParamMeta{"line_search_iterations", "", 1.0F, 100.0F, "golden-section iterations"},
      self.line_search_iterations);
    v(control::ParamMeta{"line_search_min_step", "", 1.0e-9F, 1.0F, "smallest line-search step"},
      self.line_search_min_step);
    v(control::ParamMeta{"restart_interval", "", 1.0F, 1000.0F, "Fletcher-Reeves restart period (iterations)"},
      self.restart_interval);
    v(control::ParamMeta{"feasibility_margin_deg", "deg", 0.0F, 1.0F, "projection margin inside the joint ranges"},
      self.feasibility_margin_deg);
    v(control::ParamMeta{"lm_lambda0", "", 1.0e-9F, 1.0e3F, "initial Levenberg-Marquardt damping"}, self.lm_lambda0);
  }
  [[nodiscard]] control::Validation validate() const { return control::validate_ranges(*this); }
};

struct SolverProblem {
  const PinchKinematics* kin = nullptr;
  std::vector<Opening> openings;
  CalibParams nominal = CalibParams::Zero();  // p0: the wells' centre
};

struct SolveResult {
  CalibParams params = CalibParams::Zero();
  std::size_t iterations = 0;
  bool converged = false;   // stopped on step or error within max_iterations
  std::string stop;         // "step", "error", "no descent", "iterations", "diverged"
  bool monotone = true;     // the merit never rose from one iteration to the next
  std::size_t rises = 0;    // how often it rose (oscillation)
  bool feasible = false;    // every calibration sample maps inside the joint ranges
  double merit = 0.0;       // 0.5 |r|^2 of every row (mm^2)
  double fit_rms_mm = 0.0;  // RMS of the distance rows alone
  std::vector<double> merit_history;
};

/// Throws std::invalid_argument on an empty problem, a zero nominal gain or
/// an invalid configuration.
[[nodiscard]] SolveResult solve(const SolverProblem& problem, const CalibParams& start, SolverMethod method,
                                const SolverConfig& cfg);

/// Robot joint angles (thumb dist, abd, flex, index dist, flex) of a sample.
[[nodiscard]] CalibCounts calibrated_joints(const CalibParams& p, const CalibCounts& counts);

}  // namespace phalanx::glove
