#pragma once
// The calibration's two studies on simulated people (issue 11, "what it
// must show"), results as data; the tests gate them, `phalanx glove study`
// reports them. Host only.
//
// Accuracy: per person (seeds first_seed..) a calibration session (flat,
// fist, five, then the fit openings: pinch, 20, 40, 60, 80 mm) and a separate
// validation pass (10, 30, 50, 70 mm: new takes, independent pose noise);
// held-out error of the calibrated map and of the three-pose baseline.
//
// Convergence: per start a person's fit openings and baseline (p0), the
// start p0 perturbed uniformly (gains +-gain_spread, offsets
// +-offset_spread_deg), solved by each method; a run converges if it stops
// on step or error within the iteration limit, feasible, with a merit within
// merit_tolerance of the best any method reached on that problem.
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "host_tools/glove/glove_evaluation.hpp"
#include "host_tools/glove/synthetic_people.hpp"

namespace phalanx::glove {

struct StudyOpenings {
  std::vector<double> fit_mm{0.0, 20.0, 40.0, 60.0, 80.0};
  std::vector<double> held_out_mm{10.0, 30.0, 50.0, 70.0};
};

struct PersonResult {
  std::uint64_t seed = 0;
  double scale = 1.0;
  Evaluation held_out;
  SolveResult solve;
};

struct AccuracyStudy {
  std::vector<PersonResult> people;
  double calibrated_rms_mm = 0.0;  // pooled over every held-out sample of every person
  double baseline_rms_mm = 0.0;
  double calibrated_max_mm = 0.0;
  double baseline_max_mm = 0.0;
  double worst_person_rms_mm = 0.0;  // the largest per-person calibrated RMS
};

[[nodiscard]] AccuracyStudy run_accuracy_study(std::size_t people, std::uint64_t first_seed,
                                               const SyntheticConfig& synth, const CalibrationConfig& calib,
                                               const SolverConfig& solver, const PinchKinematics& kin,
                                               const StudyOpenings& openings = {});

struct MethodConvergence {
  SolverMethod method = SolverMethod::fletcher_reeves;
  std::size_t runs = 0;
  std::size_t converged = 0;       // by the criterion above
  std::size_t stopped = 0;         // stopped on step or error within the limit (any minimum)
  std::size_t reached_best = 0;    // feasible, within merit_tolerance of the best minimum
  std::size_t oscillating = 0;     // the merit rose at least once
  std::size_t infeasible = 0;      // ended outside the joint ranges
  std::size_t max_iterations = 0;  // of the converged runs
  double mean_iterations = 0.0;    // of the converged runs
};

struct ConvergenceStudy {
  std::vector<MethodConvergence> methods;  // fletcher_reeves, pseudo_inverse, levenberg_marquardt
};

struct ConvergenceOptions {
  std::size_t starts = 200;
  std::size_t people = 20;  // starts are spread over this many people
  std::uint64_t first_seed = 1;
  double gain_spread = 0.3;
  double offset_spread_deg = 15.0;
  double merit_tolerance = 1e-3;  // relative, plus merit_floor_mm2
  double merit_floor_mm2 = 0.5;
};

[[nodiscard]] ConvergenceStudy run_convergence_study(const ConvergenceOptions& opt, const SyntheticConfig& synth,
                                                     const CalibrationConfig& calib, const SolverConfig& solver,
                                                     const PinchKinematics& kin, const StudyOpenings& openings = {});

[[nodiscard]] nlohmann::json to_json(const AccuracyStudy& s);
[[nodiscard]] nlohmann::json to_json(const ConvergenceStudy& s);

}  // namespace phalanx::glove
