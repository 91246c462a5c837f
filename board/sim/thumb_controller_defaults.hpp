#pragma once
// The thumb's controller parameter set as the thesis identified it: friction
// compensation from table 2.5 (motors 2 and 3; motor 1 from the simulated
// plant's nominal values), nominal inertia 2e-3 kg m^2 (the
// FingerControllerConfig default), duty limits from the plant.
//
// Target-safe (no exceptions, no heap): the host experiment
// (host_tools/experiment/closed_loop.cpp) and the closed-loop scenario on the
// emulated boards (board/sim/closed_loop_scenario.hpp) use the same numbers.
// It lives beside the plant, not in control/: control/ must not depend on
// the simulated finger.
#include "board/sim/plant_params.hpp"
#include "control/finger/finger_controller_config.hpp"

namespace phalanx::sim {

/// The controller's input delay for `plant`'s drive: whole control periods
/// (the observers pair an increment with u[k-1] or u[k-2]), the drive's
/// delay rounded to the nearer one (a half period counts as one).
[[nodiscard]] inline float controller_delay_periods(const PlantParams& plant) {
  return plant.drive.delay && 0.5 <= plant.drive.delay_periods ? 1.0F : 0.0F;
}

/// The actuator entries (kt, duty limit, computation delay) are those of
/// `plant`'s drive, as a finger's set is made for its board.
[[nodiscard]] inline control::FingerControllerConfig thumb_controller_defaults(
    const PlantParams& plant = default_plant_params()) {
  control::FingerControllerConfig cfg;
  // Table 2.5 (the thesis's routine, I fixed at 2e-3 kg m^2).
  cfg.friction[1].b = 0.3900F;
  cfg.friction[1].c = 0.3241F;
  cfg.friction[2].b = 0.4243F;
  cfg.friction[2].c = 0.5344F;
  // Motor 1 was not identified in the thesis: the plant's nominal values.
  cfg.friction[0].b = static_cast<float>(plant.friction.motor1.b);
  cfg.friction[0].c = static_cast<float>(plant.friction.motor1.c);
  cfg.actuator.kt = static_cast<float>(plant.actuator.kt);
  cfg.actuator.pwm_max = static_cast<float>(plant.actuator.pwm_max);
  cfg.actuator.delay_periods = controller_delay_periods(plant);
  return cfg;
}

}  // namespace phalanx::sim
