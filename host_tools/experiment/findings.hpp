#pragma once
// SPEC §5's findings as data-driven checks over the run metrics, and the
// friction-module-vs-torque-DOB magnitudes of §5.2. Every threshold is a
// constant below and is quoted in the evidence string; none is tuned to pass.
#include <array>
#include <string>
#include <vector>

#include "host_tools/experiment/metrics.hpp"
#include "host_tools/experiment/run_spec.hpp"
#include "host_tools/experiment/run_trace.hpp"

namespace phalanx::experiment {

struct Finding {
  std::string id;         // "F1".."F6", "P1".."P4" (§5.2), "R1".."R4" (issue requirements)
  std::string statement;  // what the thesis (or the issue) says
  bool evaluated = false; // false if runs it needs are missing (then reproduced is false too)
  bool reproduced = false;
  std::string evidence;   // every sub-check with its numbers and threshold
};

// ---- Thresholds (dimensionless unless stated) ------------------------------
/// F2 "smoother": overshoot with FC may exceed the one without by at most this (percentage points).
inline constexpr double kSmootherOvershootSlack_pp = 1.0;
/// F2 "not a better steady-state error": FC is better only if it lowers the
/// steady-state error by more than max(10 %, 0.005 deg).
inline constexpr double kSseBetterRel = 0.10;
inline constexpr double kSseBetterAbs_deg = 0.005;
/// F3 "much more abduction deviation": peak cross-axis of PD+FC > 2 x that of PD.
inline constexpr double kMuchMoreFactor = 2.0;
/// F3 "almost as large as the flexion movement": peak cross-axis >= 50 % of the amplitude.
inline constexpr double kAlmostAsLargeFraction = 0.5;
/// F4 "alike" / "as good as": RMS errors within 25 % of the larger (alike) or of FRS+FC (as good).
inline constexpr double kAlikeRel = 0.25;
/// P1 "similar magnitudes": RMS ratio DOB / friction module within [1/2, 2].
inline constexpr double kSimilarRatio = 2.0;
/// P2 "much larger": peak of the DOB >= 2 x peak of the friction module.
inline constexpr double kMuchLargerFactor = 2.0;
/// P1/P4: a friction-module output whose peak is below this is "identically
/// zero" (the model was not evaluated); P4 is then not evaluated rather than passed.
inline constexpr double kZeroTorque_nm = 1e-9;
/// R4: Q-format metrics within max(5 %, absolute tolerance) of float.
inline constexpr double kFixedRel = 0.05;
inline constexpr double kFixedAbs_deg = 0.02;
inline constexpr double kFixedAbsRise_s = 0.001;     // one 1 kHz control period
inline constexpr double kFixedAbsOvershoot_pp = 0.4; // 0.02 deg of a 5 deg step
/// R1 / R2: the closed-loop bounds for FRS+FC.
inline constexpr double kSseBound_deg = 0.05;
inline constexpr double kCrossPeakBoundFraction = 0.05;

// ---- §5.2 friction module vs torque DOB ------------------------------------
/// The §5.2 cases. All on direction a (flexion) with FRS (the thesis's base
/// controller); the torque DOB is observed (its output in the trace), not fed back.
///  external_torque:  FRS+FC holds the start; an external flexion torque moves the finger.
///  step10 / blended10:  FRS+FC, 10 deg step / blended flexion.
///  fc_off_step10 / fc_off_blended10:  the same with FC off (plain FRS).
enum class FvdCase { external_torque, step10, blended10, fc_off_step10, fc_off_blended10 };
inline constexpr FvdCase kAllFvdCases[] = {FvdCase::external_torque, FvdCase::step10, FvdCase::blended10,
                                           FvdCase::fc_off_step10, FvdCase::fc_off_blended10};
[[nodiscard]] std::string_view to_string(FvdCase c);

/// Default external torque of the external_torque case: amplitude (N m) and frequency (Hz).
inline constexpr double kExternalTorque_nm = 0.6;
inline constexpr double kExternalTorque_hz = 0.5;

/// The RunSpec of one §5.2 case at the given bandwidth and scalar.
[[nodiscard]] RunSpec friction_vs_dob_spec(FvdCase c, double bandwidth_rad_s, Scalar scalar = Scalar::float32);

struct MotorMagnitudes {
  int motor = 0;                // 2 or 3
  double friction_peak_nm = 0;  // max |tau_friction| over t >= move_start_s
  double friction_rms_nm = 0;   // RMS of tau_friction over t >= move_start_s
  double dob_peak_nm = 0;       // the same for tau_dob
  double dob_rms_nm = 0;
};

struct FrictionVsDobCase {
  FvdCase which = FvdCase::step10;
  RunSpec spec;
  std::array<MotorMagnitudes, 2> motors{};  // motors 2 and 3 (the base joint)
};

struct FrictionVsDobResult {
  std::vector<FrictionVsDobCase> cases;
  [[nodiscard]] const FrictionVsDobCase* find(FvdCase c) const;
};

/// Magnitudes from a trace, over the samples with t >= spec.move_start_s.
/// Throws std::invalid_argument if tau_friction or tau_dob are missing.
[[nodiscard]] FrictionVsDobCase friction_vs_dob_magnitudes(FvdCase c, const RunSpec& spec, const RunTrace& trace);

// ---- Evaluation ------------------------------------------------------------
/// F1..F5 on the step reference, F6 (= F1..F5 on the blended reference), all on
/// the float runs at `bandwidth_rad_s`; then P1..P4 from `fvd`.
[[nodiscard]] std::vector<Finding> evaluate_findings(const std::vector<RunResult>& runs,
                                                     const FrictionVsDobResult& fvd, double bandwidth_rad_s);

/// F1..F5 for one reference (F6 is built from these on the blended one).
[[nodiscard]] std::vector<Finding> evaluate_tracking_findings(const std::vector<RunResult>& runs, Reference ref,
                                                              double bandwidth_rad_s);
[[nodiscard]] std::vector<Finding> evaluate_friction_vs_dob(const FrictionVsDobResult& fvd);

/// The issue's own closed-loop requirements R1..R4 (FRS+FC steady-state error,
/// cross-axis on the pure axes, FRS+FC vs PD+FC RMS, Q-format vs float).
[[nodiscard]] std::vector<Finding> evaluate_requirements(const std::vector<RunResult>& runs, double bandwidth_rad_s);

/// The first tracking run with these coordinates, or nullptr.
[[nodiscard]] const RunResult* find_run(const std::vector<RunResult>& runs, Controller c, Direction d, Reference r,
                                        Scalar s, double bandwidth_rad_s);

}  // namespace phalanx::experiment
