#include "host_tools/glove/calibration_study.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace phalanx::glove {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::uint64_t kStartSeedSalt = 0x5eedULL;

std::vector<PoseSamples> samples_of(const std::vector<SyntheticTake>& takes) {
  std::vector<PoseSamples> out;
  out.reserve(takes.size());
  for (const SyntheticTake& t : takes) out.push_back(t.samples);
  return out;
}

struct Problem {
  HandMap baseline{};
  SolverProblem problem;
};

Problem person_problem(std::uint64_t seed, const SyntheticConfig& synth, const CalibrationConfig& calib,
                       const PinchKinematics& kin, const StudyOpenings& openings) {
  SyntheticPerson person(seed, synth, kin);
  const std::vector<PoseSamples> poses = samples_of(person.session(openings.fit_mm));
  Problem p;
  p.baseline = baseline_map(mean_counts(poses[0]), mean_counts(poses[1]), mean_counts(poses[2]), default_assignment(),
                            default_pose_angles(), calib);
  p.problem.kin = &kin;
  p.problem.openings = solver_openings(poses, p.baseline);
  p.problem.nominal = calibrated_params(p.baseline);
  return p;
}

}  // namespace

AccuracyStudy run_accuracy_study(std::size_t people, std::uint64_t first_seed, const SyntheticConfig& synth,
                                 const CalibrationConfig& calib, const SolverConfig& solver, const PinchKinematics& kin,
                                 const StudyOpenings& openings) {
  AccuracyStudy s;
  double cal_sq = 0.0;
  double base_sq = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < people; ++i) {
    const std::uint64_t seed = first_seed + i;
    SyntheticPerson person(seed, synth, kin);
    const std::vector<PoseSamples> fit = samples_of(person.session(openings.fit_mm));
    std::vector<PoseSamples> held;
    for (const double mm : openings.held_out_mm) held.push_back(person.take_opening(mm).samples);
    const CalibrationResult r = calibrate(fit, kin, calib, solver);
    PersonResult pr;
    pr.seed = seed;
    pr.scale = person.scale();
    pr.solve = r.solve;
    pr.held_out.calibrated = evaluate_map(r.map, held, kin);
    pr.held_out.baseline = evaluate_map(r.baseline, held, kin);
    cal_sq += pr.held_out.calibrated.sum_sq_mm2;
    base_sq += pr.held_out.baseline.sum_sq_mm2;
    n += pr.held_out.calibrated.samples;
    s.calibrated_max_mm = std::max(s.calibrated_max_mm, pr.held_out.calibrated.max_mm);
    s.baseline_max_mm = std::max(s.baseline_max_mm, pr.held_out.baseline.max_mm);
    s.worst_person_rms_mm = std::max(s.worst_person_rms_mm, pr.held_out.calibrated.rms_mm);
    s.people.push_back(std::move(pr));
  }
  if (n > 0) {
    s.calibrated_rms_mm = std::sqrt(cal_sq / static_cast<double>(n));
    s.baseline_rms_mm = std::sqrt(base_sq / static_cast<double>(n));
  }
  return s;
}

ConvergenceStudy run_convergence_study(const ConvergenceOptions& opt, const SyntheticConfig& synth,
                                       const CalibrationConfig& calib, const SolverConfig& solver,
                                       const PinchKinematics& kin, const StudyOpenings& openings) {
  constexpr std::array<SolverMethod, 3> kMethods{SolverMethod::fletcher_reeves, SolverMethod::pseudo_inverse,
                                                 SolverMethod::levenberg_marquardt};
  ConvergenceStudy s;
  for (const SolverMethod m : kMethods) s.methods.push_back(MethodConvergence{m});
  std::vector<Problem> problems;
  const std::size_t people = std::max<std::size_t>(1, opt.people);
  problems.reserve(people);
  for (std::size_t i = 0; i < people; ++i) {
    problems.push_back(person_problem(opt.first_seed + i, synth, calib, kin, openings));
  }
  // The best merit any method reaches per problem from its baseline: the
  // reference a converged run must reach.
  std::vector<double> best(people, 0.0);
  for (std::size_t i = 0; i < people; ++i) {
    best[i] = solve(problems[i].problem, problems[i].problem.nominal, SolverMethod::fletcher_reeves, solver).merit;
  }
  std::mt19937_64 rng(opt.first_seed ^ kStartSeedSalt);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  struct Run {
    std::size_t problem;
    SolveResult r;
  };
  std::vector<std::vector<Run>> runs(kMethods.size());
  for (std::size_t k = 0; k < opt.starts; ++k) {
    const std::size_t pi = k % people;
    const SolverProblem& pr = problems[pi].problem;
    CalibParams start = pr.nominal;
    for (std::size_t j = 0; j < kCalibJoints; ++j) {
      start(static_cast<Eigen::Index>(j)) += unit(rng) * opt.offset_spread_deg * kDeg;
      start(static_cast<Eigen::Index>(kCalibJoints + j)) *= 1.0 + unit(rng) * opt.gain_spread;
    }
    for (std::size_t m = 0; m < kMethods.size(); ++m) {
      SolveResult r = solve(pr, start, kMethods[m], solver);
      // An infeasible end (the pseudo-inverse's) is no reference: its merit
      // can lie below the feasible optimum by the range rows' slack.
      if (r.feasible) best[pi] = std::min(best[pi], r.merit);
      runs[m].push_back(Run{pi, std::move(r)});
    }
  }
  for (std::size_t m = 0; m < kMethods.size(); ++m) {
    MethodConvergence& mc = s.methods[m];
    double it_sum = 0.0;
    for (const Run& run : runs[m]) {
      ++mc.runs;
      if (!run.r.monotone) ++mc.oscillating;
      if (!run.r.feasible) ++mc.infeasible;
      const double ref = best[run.problem];
      const bool reached = run.r.merit <= ref * (1.0 + opt.merit_tolerance) + opt.merit_floor_mm2;
      if (run.r.converged) ++mc.stopped;
      if (reached && run.r.feasible) ++mc.reached_best;
      if (run.r.converged && run.r.feasible && reached && std::isfinite(run.r.merit)) {
        ++mc.converged;
        mc.max_iterations = std::max(mc.max_iterations, run.r.iterations);
        it_sum += static_cast<double>(run.r.iterations);
      }
    }
    mc.mean_iterations = mc.converged > 0 ? it_sum / static_cast<double>(mc.converged) : 0.0;
  }
  return s;
}

nlohmann::json to_json(const AccuracyStudy& s) {
  nlohmann::json people = nlohmann::json::array();
  for (const PersonResult& p : s.people) {
    people.push_back({{"seed", p.seed},
                      {"scale", p.scale},
                      {"calibrated_rms_mm", p.held_out.calibrated.rms_mm},
                      {"calibrated_max_mm", p.held_out.calibrated.max_mm},
                      {"baseline_rms_mm", p.held_out.baseline.rms_mm},
                      {"baseline_max_mm", p.held_out.baseline.max_mm},
                      {"iterations", p.solve.iterations},
                      {"stop", p.solve.stop}});
  }
  return {{"people", people},
          {"calibrated_rms_mm", s.calibrated_rms_mm},
          {"baseline_rms_mm", s.baseline_rms_mm},
          {"ratio", s.baseline_rms_mm > 0.0 ? s.calibrated_rms_mm / s.baseline_rms_mm : 0.0},
          {"calibrated_max_mm", s.calibrated_max_mm},
          {"baseline_max_mm", s.baseline_max_mm},
          {"worst_person_rms_mm", s.worst_person_rms_mm}};
}

nlohmann::json to_json(const ConvergenceStudy& s) {
  nlohmann::json out = nlohmann::json::array();
  for (const MethodConvergence& m : s.methods) {
    out.push_back({{"method", method_name(m.method)},
                   {"runs", m.runs},
                   {"converged", m.converged},
                   {"stopped", m.stopped},
                   {"reached_best", m.reached_best},
                   {"oscillating", m.oscillating},
                   {"infeasible", m.infeasible},
                   {"max_iterations", m.max_iterations},
                   {"mean_iterations", m.mean_iterations}});
  }
  return out;
}

}  // namespace phalanx::glove
