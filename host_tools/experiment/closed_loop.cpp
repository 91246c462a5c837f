#include "host_tools/experiment/closed_loop.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "board/sim/closed_loop_runner.hpp"
#include "board/sim/thumb_controller_defaults.hpp"
#include "control/finger/bandwidth_tuning.hpp"
#include "control/finger/finger_controller.hpp"
#include "control/fixed/fixed.hpp"
#include "control/trajectory/blended_trajectory.hpp"

namespace phalanx::experiment {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

template <typename T>
Eigen::Vector3d to_double(const control::Vec3<T>& v) {
  return {static_cast<double>(v(0)), static_cast<double>(v(1)), static_cast<double>(v(2))};
}

/// Joint reference (dist, abd, flex) at time t; velocity too (acceleration is
/// not used by the controllers, the FRS DOB absorbs it).
struct ReferenceGenerator {
  Eigen::Vector3d start;
  Eigen::Vector3d displacement;  // (0, abd, flex)
  const RunSpec& spec;
  control::BlendedTrajectory<float> blended;

  ReferenceGenerator(const RunSpec& s, const Eigen::Vector3d& start_in, double accel_fraction)
      : start(start_in), displacement(Eigen::Vector3d::Zero()), spec(s) {
    if (s.scenario == Scenario::tracking) {
      const Eigen::Vector2d d = commanded_displacement_rad(s);
      displacement << 0.0, d(0), d(1);
    }
    control::BlendedTrajectoryConfig cfg;
    cfg.duration = static_cast<float>(s.blended_duration_s);
    cfg.accel_fraction = static_cast<float>(accel_fraction);
    if (const auto v = blended.configure(cfg); !v.ok()) {
      throw std::invalid_argument("blended trajectory: " + std::string(v.field) + ": " + std::string(v.reason));
    }
    blended.start(0.0F, 1.0F, static_cast<float>(s.move_start_s));
  }

  void at(double t, Eigen::Vector3d& theta, Eigen::Vector3d& theta_dot) const {
    double s = 0.0;
    double sdot = 0.0;
    if (spec.reference == Reference::step) {
      s = t >= spec.move_start_s ? 1.0 : 0.0;
    } else {
      const auto sample = blended.sample(static_cast<float>(t));
      s = static_cast<double>(sample.position);
      sdot = static_cast<double>(sample.velocity);
    }
    theta = start + s * displacement;
    theta_dot = sdot * displacement;
  }
};

template <typename T>
RunTrace run_typed(const RunSpec& spec, const sim::PlantParams& plant_params,
                   const control::FingerControllerConfig& cfg, const ClosedLoopSetup& setup) {
  control::FingerController<T> controller;
  if (const auto v = controller.configure(cfg); !v.ok()) {
    throw std::invalid_argument("controller parameter " + std::string(v.field) + ": " + std::string(v.reason));
  }
  sim::FingerPlant plant = sim::make_plant(plant_params);
  const Eigen::Vector3d start(setup.start_dist_deg * kDegToRad, setup.start_abd_deg * kDegToRad,
                              setup.start_flex_deg * kDegToRad);
  plant.reset(start);

  const double dt = static_cast<double>(cfg.sample_period);
  const auto n = static_cast<std::size_t>(std::llround(spec.duration_s / dt));
  RunTrace trace;
  trace.dt = dt;
  trace.start = start.tail<2>();
  trace.t.reserve(n);
  trace.theta_ref.reserve(n);
  trace.theta.reserve(n);
  trace.q.reserve(n);
  trace.tau_cmd.reserve(n);
  trace.tau_friction.reserve(n);
  trace.tau_dob.reserve(n);
  trace.saturated.reserve(n);

  const ReferenceGenerator reference(spec, start, setup.blended_accel_fraction);
  const Eigen::Vector2d ext_dir = direction_unit(spec.direction);
  controller.reset(sim::measure<T>(plant));

  // The loop shared with board/sim/closed_loop_scenario.hpp (closed_loop_runner.hpp).
  sim::run_closed_loop(
      controller, plant, static_cast<long>(n), dt,
      [&](double t) {
        if (spec.scenario != Scenario::external_torque || t < spec.move_start_s) return;
        // The hand (run_spec.hpp, hand_torque_nm): spring-damper from the hand's
        // position to the finger's true position and velocity along the direction.
        const sim::Truth& truth = plant.truth();
        const double x = ext_dir.dot(truth.theta.tail<2>() - start.tail<2>());
        const double xdot = ext_dir.dot(truth.theta_dot.tail<2>());
        const double tau = hand_torque_nm(spec, t, x, xdot);
        plant.set_external_torque(Eigen::Vector3d(0.0, tau * ext_dir(0), tau * ext_dir(1)));
      },
      [&](double t, Eigen::Vector3d& theta_ref, Eigen::Vector3d& theta_ref_dot) {
        reference.at(t, theta_ref, theta_ref_dot);
      },
      [&](long, double t, const Eigen::Vector3d& theta_ref, const control::FingerCommand<T>& cmd) {
        trace.t.push_back(t);
        trace.theta_ref.push_back(theta_ref.tail<2>());
        trace.theta.push_back(plant.truth().theta.tail<2>());
        trace.q.push_back(plant.truth().q);
        trace.tau_cmd.push_back(to_double(cmd.tau_cmd));
        trace.tau_friction.push_back(to_double(cmd.tau_friction));
        trace.tau_dob.push_back(to_double(cmd.tau_disturbance));
        trace.saturated.push_back(cmd.saturated[0] || cmd.saturated[1] || cmd.saturated[2] ? 1 : 0);
      });
  return trace;
}

}  // namespace

control::FingerControllerConfig thumb_controller_defaults() { return sim::thumb_controller_defaults(); }
control::FingerControllerConfig thumb_controller_defaults(const sim::PlantParams& plant) {
  return sim::thumb_controller_defaults(plant);
}

control::FingerControllerConfig controller_for(const RunSpec& spec, const control::FingerControllerConfig& base) {
  control::BandwidthTuning tuning;
  tuning.omega = static_cast<float>(spec.bandwidth_rad_s);
  control::FingerControllerConfig cfg = control::tune_for_bandwidth(base, tuning);
  cfg.kind = is_frs(spec.controller) ? control::ControllerKind::frs : control::ControllerKind::pd;
  const bool fc = has_friction_compensation(spec.controller);
  for (auto& f : cfg.friction) {
    f.enabled = fc;
    if (spec.fc_shape) {
      f.v_dead = static_cast<float>(spec.fc_shape->v_dead_rad_s);
      f.v_full = static_cast<float>(spec.fc_shape->v_full_rad_s);
      f.source = spec.fc_shape->source;
      f.error_window = static_cast<float>(spec.fc_shape->error_window_rad);
    }
  }
  cfg.torque_observer.feedback = spec.torque_dob_feedback;
  if (spec.admittance_stiffness_nm_per_rad > 0) {
    const auto k = static_cast<float>(spec.admittance_stiffness_nm_per_rad);
    cfg.admittance.enabled = true;
    cfg.admittance.stiffness_abd = k;
    cfg.admittance.stiffness_flex = k;
    cfg.admittance.stiffness_dist = k;
  }
  return cfg;
}

RunTrace run_closed_loop(const RunSpec& spec, const sim::PlantParams& plant,
                         const control::FingerControllerConfig& controller_base, const ClosedLoopSetup& setup) {
  const control::FingerControllerConfig cfg = controller_for(spec, controller_base);
  if (spec.scalar == Scalar::fixed) return run_typed<fixed::Q16>(spec, plant, cfg, setup);
  return run_typed<float>(spec, plant, cfg, setup);
}

}  // namespace phalanx::experiment
