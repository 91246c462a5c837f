#pragma once
// A fixed closed-loop scenario, the same source on the host and on the
// emulated boards (plant in the loop): the finger controller (control/finger,
// FRS + friction compensation, tuned to the SPEC §5 experiment's default
// bandwidth, control::BandwidthTuning{}.omega = 120 rad/s) against the simulated thumb (board/sim/finger_plant.hpp), at
// 1 kHz for 2 s, with a 5 deg step of flexion or of abduction at 0.1 s.
//
// Start (dist, abd, flex) = (20, 0, 30) deg, admittance off, torque-DOB
// feedback off: the settings of host_tools/experiment/closed_loop.cpp for
// RunSpec{frs_fc, direction a (flexion) or c (abduction), step, 5 deg, 2 s,
// move at 0.1 s}. The loop is the one the experiment runs
// (closed_loop_runner.hpp: sense -> step -> sample -> actuate), and so are the
// metrics (tracking_metrics.hpp, which host_tools/experiment/metrics.cpp
// uses too; the scenario reports these four):
//   e(t) = |theta_ref - theta| over (abd, flex), u the step's axis, c the other:
//   rms_error_deg          sqrt(mean e^2) over the run
//   steady_state_error_deg mean e over t >= t_last - 0.5 s
//   cross_axis_peak_deg    max |c . (theta - start)| over the run
//   final_progress_deg     u . (theta(t_last) - start)   (~ 5 when it tracked)
// tests/integration/test_closed_loop_scenario.cpp checks that identity
// against the experiment's runner, and the host metrics; tests/target/
// test_closed_loop.cpp runs it on the M4 (float) and the M3 (Q16) and prints
// one `scenario ...` line per run, which tests/target/compare_scenario.cmake
// compares with the host build's values.
//
// Target-safe: no exceptions, no heap; the plant (about 1.6 KiB) and the
// controller are locals of the run. Not a real-time loop: nothing waits for
// a clock, the periods run back to back.
#include <cmath>
#include <optional>

#include "board/sim/closed_loop_runner.hpp"
#include "board/sim/finger_plant.hpp"
#include "board/sim/thumb_controller_defaults.hpp"
#include "board/sim/tracking_metrics.hpp"
#include "control/finger/bandwidth_tuning.hpp"
#include "control/finger/finger_controller.hpp"
#include "control/fixed/eigen_support.hpp"

namespace phalanx::sim {

enum class StepAxis { flexion, abduction };

struct StepScenario {
  StepAxis axis = StepAxis::flexion;
  double amplitude_deg = 5.0;
  double duration_s = 2.0;
  double move_start_s = 0.1;
  double bandwidth_rad_s = static_cast<double>(control::BandwidthTuning{}.omega);  // the experiment's default
  double start_dist_deg = 20.0;
  double start_abd_deg = 0.0;
  double start_flex_deg = 30.0;
};

struct ScenarioMetrics {
  bool ok = false;  // false: a parameter set was refused (nothing ran)
  double rms_error_deg = 0.0;
  double steady_state_error_deg = 0.0;
  double cross_axis_peak_deg = 0.0;
  double final_progress_deg = 0.0;
  bool saturated = false;  // any step with a torque or duty limit active
  int steps = 0;
};

/// The controller parameter set of the scenario: the thumb defaults tuned to
/// the bandwidth, FRS, friction compensation on all three motors.
[[nodiscard]] inline control::FingerControllerConfig scenario_controller_config(const StepScenario& s) {
  control::BandwidthTuning tuning;
  tuning.omega = static_cast<float>(s.bandwidth_rad_s);
  control::FingerControllerConfig cfg = control::tune_for_bandwidth(thumb_controller_defaults(), tuning);
  cfg.kind = control::ControllerKind::frs;
  for (auto& f : cfg.friction) f.enabled = true;
  cfg.torque_observer.feedback = false;
  return cfg;
}

template <typename T>
[[nodiscard]] ScenarioMetrics run_step_scenario(const StepScenario& s, const PlantParams& plant_params) {
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  constexpr double kSteadyStateWindow_s = 0.5;
  ScenarioMetrics out;

  const control::FingerControllerConfig cfg = scenario_controller_config(s);
  control::FingerController<T> controller;
  if (!controller.configure(cfg).ok()) return out;
  std::optional<FingerPlant> plant = FingerPlant::create(plant_params);
  if (!plant) return out;

  const Eigen::Vector3d start(s.start_dist_deg * kDegToRad, s.start_abd_deg * kDegToRad, s.start_flex_deg * kDegToRad);
  plant->reset(start);
  // (abd, flex) unit vectors of the step's axis and of the other one.
  const Eigen::Vector2d u = s.axis == StepAxis::flexion ? Eigen::Vector2d(0.0, 1.0) : Eigen::Vector2d(1.0, 0.0);
  const Eigen::Vector2d c(-u(1), u(0));
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();
  displacement.tail<2>() = s.amplitude_deg * kDegToRad * u;  // the experiment's order of operations
  controller.reset(measure<T>(*plant));

  const double dt = static_cast<double>(cfg.sample_period);
  const auto n = static_cast<int>(s.duration_s / dt + 0.5);
  const double t_last = static_cast<double>(n - 1) * dt;
  TrackingMetrics metrics(u, c, start.tail<2>(), t_last - kSteadyStateWindow_s);
  FingerPlant& p = *plant;
  run_closed_loop(
      controller, p, n, dt, [](double) {},
      [&](double t, Eigen::Vector3d& theta_ref, Eigen::Vector3d& theta_ref_dot) {
        const double moved = t >= s.move_start_s ? 1.0 : 0.0;
        theta_ref = start + moved * displacement;
        theta_ref_dot = Eigen::Vector3d::Zero();
      },
      [&](long, double t, const Eigen::Vector3d& theta_ref, const control::FingerCommand<T>& cmd) {
        metrics.add(t, theta_ref.tail<2>(), p.truth().theta.tail<2>(),
                    cmd.saturated[0] || cmd.saturated[1] || cmd.saturated[2]);
      });
  const TrackingFigures f = metrics.figures();
  out.ok = n > 0;
  out.steps = n;
  out.rms_error_deg = f.rms_error_deg;
  out.steady_state_error_deg = f.steady_state_error_deg;
  out.cross_axis_peak_deg = f.cross_axis_peak_deg;
  out.final_progress_deg = f.final_progress_deg;
  out.saturated = f.saturated;
  return out;
}

}  // namespace phalanx::sim
