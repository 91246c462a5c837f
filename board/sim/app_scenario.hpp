#pragma once
// The application scenario: the whole finger application (firmware/app,
// FingerApp<Scalar, Io>) against the simulated finger, the same source on
// the host (board/host_sim, BasicHostSim) and on the emulated boards
// (board/qemu_common/plant_board.hpp, PlantBoard). Unlike
// closed_loop_scenario.hpp (the controller alone), everything goes through
// the application's own paths: the parameter store (a set stored to the
// flash and committed), the mode state machine, submit() with its checks,
// the heartbeat supervision, the safety monitor, the loop's sample/control
// split, telemetry.
//
// Script (one boot, cycles at the rate of the stored set's LoopConfig):
//   boot (defaults from the empty flash) -> store + commit the scenario set
//   (FRS + friction compensation on all motors, tuned to 60 rad/s, DOB
//   feedback off: scenario_controller_config()) -> idle for idle_s ->
//   set_mode(run) (bumpless: holds the pose) -> hold_s -> flexion step of
//   +amplitude_deg via set_reference -> phase_s -> abduction step of
//   +amplitude_deg -> phase_s -> set_mode(idle) -> 10 cycles.
// A heartbeat is submitted every heartbeat_s (the timeout is 20 ms).
//
// Metrics per step phase (the definitions of closed_loop_scenario.hpp, in
// the (abd, flex) plane, from the phase's first cycle to its last; the
// reference is the application's (telemetry theta_ref), the angles the
// plant's truth after each cycle; "start" is the reference held before the
// step):
//   rms_deg, sse_deg (mean error over the last steady_window_s),
//   cross_peak_deg (the other axis's excursion from start), final_deg
//   (progress along the step's axis at the last cycle), saturated (any duty
//   at pwm_max), steps (cycles in the phase).
//
// Target-safe: no heap, no exceptions.
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "board/sim/closed_loop_scenario.hpp"
#include "firmware/app/commands.hpp"
#include "firmware/app/finger_params.hpp"

namespace phalanx::sim {

struct AppScenario {
  double amplitude_deg = 5.0;
  double idle_s = 0.05;
  double hold_s = 0.1;
  double phase_s = 1.5;
  double heartbeat_s = 0.005;
  double steady_window_s = 0.5;
};

/// Where the plant starts (dist, abd, flex), deg: that of the controller-only scenario.
inline constexpr double kAppStartDeg[3] = {20.0, 0.0, 30.0};

[[nodiscard]] inline Eigen::Vector3d app_scenario_start_theta() {
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  return Eigen::Vector3d(kAppStartDeg[0] * kDegToRad, kAppStartDeg[1] * kDegToRad, kAppStartDeg[2] * kDegToRad);
}

/// The parameter set the scenario stores: defaults, with the controller of
/// the controller-only scenario (FRS + FC, 60 rad/s).
[[nodiscard]] inline firmware::FirmwareParams app_scenario_params() {
  firmware::FirmwareParams p{};
  p.controller = scenario_controller_config(StepScenario{});
  return p;
}

struct AppScenarioResult {
  bool ok = false;           // every scripted step did what it should
  const char* failure = "";  // the first that did not
  ScenarioMetrics flexion{};
  ScenarioMetrics abduction{};
  std::uint32_t cycles = 0;
  std::uint32_t late_refusals = 0;
  std::uint32_t samples_missed = 0;
  std::uint32_t stale_samples = 0;
  firmware::FaultReason fault = firmware::FaultReason::none;
};

/// Runs the script on a rig: anything with
///   StoreResult store(const FirmwareParams&);  CommandResult submit(const Command&);
///   void cycle();  App& app();  FingerPlant& plant();  double period_s();
/// booted already (boot() done: the application is in idle).
template <class Rig>
AppScenarioResult run_app_scenario(Rig& rig, const AppScenario& s = {}) {
  using firmware::Command;
  using firmware::Mode;
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
  AppScenarioResult out;
  const auto fail = [&](const char* why) {
    out.failure = why;
    out.ok = false;
    return out;
  };

  const firmware::FirmwareParams params = app_scenario_params();
  if (!rig.store(params).ok()) return fail("storing the scenario set");
  const double dt = rig.period_s();
  const auto cycles_for = [&](double t) { return static_cast<int>(t / dt + 0.5); };
  const int heartbeat_every = cycles_for(s.heartbeat_s) < 1 ? 1 : cycles_for(s.heartbeat_s);
  int k = 0;
  const auto tick = [&]() {
    if (k++ % heartbeat_every == 0) (void)rig.submit(Command::heartbeat());
    rig.cycle();
  };
  const auto vec = [](const auto& v) {
    return Eigen::Vector3d(static_cast<double>(v(0)), static_cast<double>(v(1)), static_cast<double>(v(2)));
  };

  for (int i = 0; i < cycles_for(s.idle_s); ++i) tick();
  auto& app = rig.app();
  if (app.mode() != Mode::idle) return fail("idle after boot");
  if (app.active_parameters().controller.kind != params.controller.kind) return fail("scenario set applied");
  if (!rig.submit(Command::set_mode(Mode::run)).ok()) return fail("set_mode(run) accepted");
  for (int i = 0; i < cycles_for(s.hold_s); ++i) tick();
  if (app.mode() != Mode::run) return fail("run");

  const double pwm_max = static_cast<double>(params.controller.actuator.pwm_max);
  const auto phase = [&](int joint, ScenarioMetrics& m) {
    const Eigen::Vector3d start = vec(app.reference().theta);
    Eigen::Vector3d target = start;
    target(joint) += s.amplitude_deg * kDegToRad;
    if (!rig.submit(Command::reference(static_cast<float>(target(0)), static_cast<float>(target(1)),
                                       static_cast<float>(target(2))))
             .ok()) {
      return false;
    }
    // (abd, flex) unit vectors of the step's axis and of the other one.
    const Eigen::Vector2d u = joint == 2 ? Eigen::Vector2d(0.0, 1.0) : Eigen::Vector2d(1.0, 0.0);
    const Eigen::Vector2d c(-u(1), u(0));
    const int n = cycles_for(s.phase_s);
    const int sse_from = n - cycles_for(s.steady_window_s);
    double err2 = 0.0, sse_sum = 0.0, cross = 0.0, progress = 0.0;
    int sse_n = 0;
    for (int i = 0; i < n; ++i) {
      tick();
      const auto& t = app.telemetry();
      const Eigen::Vector2d theta = rig.plant().truth().theta.template tail<2>();
      const Eigen::Vector2d ref = vec(t.theta_ref).template tail<2>();
      const Eigen::Vector2d dev = theta - start.template tail<2>();
      const double e = (ref - theta).norm() * kRadToDeg;
      err2 += e * e;
      if (i >= sse_from) {
        sse_sum += e;
        ++sse_n;
      }
      cross = std::fmax(cross, std::fabs(c.dot(dev) * kRadToDeg));
      progress = u.dot(dev) * kRadToDeg;
      for (int j = 0; j < 3; ++j) {
        if (std::fabs(static_cast<double>(t.duty(j))) >= pwm_max - 1.0e-6) m.saturated = true;
      }
    }
    m.ok = app.mode() == Mode::run;
    m.steps = n;
    m.rms_error_deg = std::sqrt(err2 / static_cast<double>(n));
    m.steady_state_error_deg = sse_n > 0 ? sse_sum / static_cast<double>(sse_n) : 0.0;
    m.cross_axis_peak_deg = cross;
    m.final_progress_deg = progress;
    return true;
  };
  if (!phase(2, out.flexion)) return fail("flexion reference accepted");
  if (!out.flexion.ok) return fail("still in run after the flexion step");
  if (!phase(1, out.abduction)) return fail("abduction reference accepted");
  if (!out.abduction.ok) return fail("still in run after the abduction step");

  if (!rig.submit(Command::set_mode(Mode::idle)).ok()) return fail("set_mode(idle) accepted");
  for (int i = 0; i < 10; ++i) tick();
  if (app.mode() != Mode::idle || app.outputs_enabled()) return fail("idle, outputs off at the end");

  out.cycles = app.status().cycles;
  out.late_refusals = app.status().late_refusals;
  out.samples_missed = app.status().samples_missed;
  out.stale_samples = app.status().stale_samples;
  out.fault = app.fault();
  out.ok = out.late_refusals == 0U && out.fault == firmware::FaultReason::none;
  if (!out.ok) out.failure = "no late refusal, no fault";
  return out;
}

/// The requirement on each step phase (that of the controller-only scenario).
[[nodiscard]] inline bool app_phase_meets_requirement(const ScenarioMetrics& m, double amplitude_deg = 5.0) {
  return m.ok && std::fabs(m.final_progress_deg - amplitude_deg) <= 0.1 && m.steady_state_error_deg < 0.1 &&
         m.rms_error_deg < 1.5 && m.cross_axis_peak_deg < 0.5;
}

/// The `scenario ...` line of tests/target/scenario_line.hpp, with
/// axis=app_flexion / app_abduction (so tests/target/compare_scenario.sh
/// compares it like the controller-only lines). Out: text(), real(), dec().
template <typename Out>
void put_app_scenario_line(Out& out, bool flexion, const char* scalar, const ScenarioMetrics& m) {
  out.text("scenario axis=").text(flexion ? "app_flexion" : "app_abduction");
  out.text(" scalar=").text(scalar);
  out.text(" rms_deg=").real(m.rms_error_deg, 9);
  out.text(" sse_deg=").real(m.steady_state_error_deg, 9);
  out.text(" cross_peak_deg=").real(m.cross_axis_peak_deg, 9);
  out.text(" final_deg=").real(m.final_progress_deg, 9);
  out.text(" saturated=").dec(m.saturated ? 1 : 0);
  out.text(" steps=").dec(m.steps);
}

}  // namespace phalanx::sim
