#pragma once
// The closed loop of one experiment run: the simulated thumb (board/sim)
// against the finger controller (control/finger), in float or Q16, at the
// controller's sample period. This is the host twin of the firmware loop:
// sense -> step -> actuate, once per period, nothing else.
#include "board/sim/finger_plant_host.hpp"
#include "control/finger/finger_controller_config.hpp"
#include "host_tools/experiment/run_spec.hpp"
#include "host_tools/experiment/run_trace.hpp"

namespace phalanx::experiment {

/// The experiment's fixed setting, every value a parameter with its unit.
struct ClosedLoopSetup {
  double start_dist_deg = 20.0;          // initial distal joint angle
  double start_abd_deg = 0.0;            // initial abduction
  double start_flex_deg = 30.0;          // initial flexion: mid-range, 10 deg from nothing
  double blended_accel_fraction = 0.25;  // share of the blended move spent accelerating (Fig 5.9)
};

/// The thumb's controller parameter set as the thesis identified it: friction
/// compensation from table 2.5 (motors 2 and 3; motor 1 from the plant's
/// nominal values), nominal inertia 2e-3 kg m^2, duty limits from the plant.
/// = sim::thumb_controller_defaults() (board/sim/thumb_controller_defaults.hpp).
[[nodiscard]] control::FingerControllerConfig thumb_controller_defaults();
/// The same, its actuator entries (kt, duty limit, delay) from `plant`'s drive.
[[nodiscard]] control::FingerControllerConfig thumb_controller_defaults(const sim::PlantParams& plant);

/// The controller parameter set a run uses: `base` tuned to the run's
/// bandwidth (control/finger/bandwidth_tuning.hpp), PD or FRS, FC on or off,
/// and the run's FC shape (RunSpec::fc_shape) on all three motors when it has one;
/// admittance on at RunSpec::admittance_stiffness_nm_per_rad on every joint when that is > 0.
[[nodiscard]] control::FingerControllerConfig controller_for(const RunSpec& spec,
                                                             const control::FingerControllerConfig& base);

/// Runs one spec to completion. Throws std::invalid_argument when the
/// parameter sets do not validate (the reason names the parameter).
[[nodiscard]] RunTrace run_closed_loop(const RunSpec& spec, const sim::PlantParams& plant,
                                       const control::FingerControllerConfig& controller_base,
                                       const ClosedLoopSetup& setup = {});

}  // namespace phalanx::experiment
