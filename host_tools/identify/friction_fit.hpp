#pragma once
// The fits of SPEC §2 on one motor's identification log, with Eigen's SVD
// for the least squares and the condition number (largest / smallest
// singular value of the LS matrix as it is, unscaled, as the thesis
// reports it).
//
//   thesis      eq 2.13 over the eight friction runs: one row per sample,
//               [v, sign v] [b c]' = tau_est - I qddot, I fixed at its
//               nominal value, qddot by central differences inside a run.
//               c is also fitted per direction ([v, s+, s-]: c_pos, c_neg;
//               the symmetric c is then their sample-weighted mean).
//   connette_*  eq 2.9 (|v| in the c column, trapezoid over each pair of
//               consecutive samples of a run), over every run including
//               the inertia segment: I free, I fixed (nominal), c fixed
//               (at the thesis routine's c).
//   inertia     the inertia segment alone: [qddot, v, sign v] [I b c]' =
//               tau_est: the effective output inertia the motor sees with
//               the other motors held.
// tau_est = kt duty (eq 2.11). Every fit's sse is the sum of squared torque
// errors tau_est - (I qddot + b v + c sign v) over the friction runs'
// samples, so the routines compare on the same footing; sse_ls is the
// fit's own residual.
//
// Checks of the data (each a reason in MotorFit::problems, which makes the
// motor's fits infeasible): the sequence did not finish, a friction run
// with fewer than min_samples_per_run samples, a run in which the motor
// did not move (stall: mean |v| below stall_fraction of the commanded
// velocity), a temperature drift over the sequence above
// max_temperature_drift. Per fit: a parameter below zero, a condition
// number above max_condition (ill-conditioned, or singular), too few rows.
#include <string>
#include <vector>

#include "host_tools/identify/id_log.hpp"

namespace phalanx::host::identify {

struct FitOptions {
  double kt = 3.0;                       // N m per unit duty (actuator.kt of the finger's set)
  double nominal_inertia = 2.0e-3;       // kg m^2, I of the thesis routine and of connette_i_fixed
  std::size_t min_samples_per_run = 20;  // fewer in a friction run: the log is refused
  double stall_fraction = 0.5;           // mean |v| below this share of |v_cmd|: the motor did not move
  double max_temperature_drift = 5.0;    // K over the sequence
  double max_condition = 1.0e4;          // above: ill-conditioned
  // Lag of the logged velocity behind the torque the logged duty produced
  // (s): the velocity estimate's filter and differencing, plus half a
  // period of the duty's zero-order hold. The fits take velocity and
  // acceleration this much later than logged. Left at 0, the inertia
  // segment's I comes out too large by about b lag (the viscous torque
  // of the lagging velocity looks like inertia: tau = b v + I a measured
  // through v_m = v(t - lag) gives tau = b v_m + (I + b lag) a_m + ...).
  double velocity_lag = 0.0;
};

/// The lag of a velocity estimate made as on the simulated finger
/// (board/sim: backward difference of the position, then a first-order
/// low-pass with cut-off `cutoff` rad/s, sampled every `period` s), plus
/// the duty's half-period hold: period a / (1 - a) + period, a = exp(-cutoff period).
[[nodiscard]] double first_order_velocity_lag(double cutoff, double period);

struct Fit {
  std::string routine;  // thesis, connette_i_free, connette_i_fixed, connette_c_fixed, inertia
  double b = 0.0, c = 0.0, I = 0.0;
  double c_pos = 0.0, c_neg = 0.0;  // thesis only: dry friction per direction
  bool I_fitted = false;
  double condition = 0.0;         // of the regression matrix as the routine builds it
  double condition_scaled = 0.0;  // of that matrix with unit-length columns: comparable across routines
  double sse = 0.0;               // torque errors over the friction runs (N m)^2
  double sse_ls = 0.0;            // the fit's own residual
  std::size_t rows = 0;
  bool feasible = false;
  std::vector<std::string> reasons;  // why not feasible

  /// The fitted model's torque at velocity v (rad/s) at steady state.
  [[nodiscard]] double friction(double v) const;
};

struct MotorFit {
  int motor = 0;                                                                  // 1..3
  double temperature_start = 0.0, temperature_end = 0.0, temperature_mean = 0.0;  // degC
  std::vector<std::string> problems;                                              // of the data: every fit infeasible
  std::vector<Fit> fits;

  [[nodiscard]] const Fit* find(const std::string& routine) const;
  [[nodiscard]] bool feasible() const;  // thesis and inertia feasible, no problem with the data
};

/// The fits of one motor's log. Never throws on bad data: it is reported.
[[nodiscard]] MotorFit fit_motor(const IdLog& log, const FitOptions& o);

/// Marks the fits of `later` inconsistent with earlier repetitions: a
/// thesis b or c more than `tolerance`, an inertia more than
/// `inertia_tolerance` (relative) off the mean of `earlier` of the same
/// motor. (On the simulated thumb the inertia of single repetitions
/// scatters by about +-12 % around a mean within 6 % of the true value,
/// b and c by well under 1 %.)
void check_consistency(MotorFit& later, const std::vector<const MotorFit*>& earlier, double tolerance,
                       double inertia_tolerance);

}  // namespace phalanx::host::identify
