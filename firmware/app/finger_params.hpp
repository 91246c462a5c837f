#pragma once
// The finger's complete parameter set: what the A/B flash store keeps, the
// staging/active hand-over gives to the loop, and (later) the CAN object
// dictionary exposes.
//
//   FirmwareParams
//     controller  control::FingerControllerConfig  (controller kind, gains,
//                 friction compensation on/off per motor, joint limits ...)
//     safety      SafetyConfig    host-independent supervision (safety.hpp)
//     loop        LoopConfig      control rate
//     identify    IdentificationConfig (firmware/identify)
//
// Friction compensation in run mode is selected by
// controller.friction_motor{1,2,3}.enabled, the controller by controller.kind.
//
// kFirmwareParamsSchema is the schema version written into every stored
// image: bump it whenever a field is added, removed, reordered or changes
// its meaning (also in control/ configs: they are part of this layout), so
// that an old image is refused as wrong_schema instead of being misread.
#include <cstdint>

#include "control/finger/finger_controller_config.hpp"
#include "control/params/param.hpp"
#include "firmware/identify/identification_config.hpp"

namespace phalanx::firmware {

// 2: identification log spread, inertia segment; 3: controller.frs_base.saturation_priority;
// 4: identify.guided_rest_time, identify.guided_timeout (guided workspace);
// 5: controller.admittance.damping (virtual damping);
// 6: controller.frs_base.{abduction,flexion}.position_deadband, controller.frs_distal.function.position_deadband
inline constexpr std::uint16_t kFirmwareParamsSchema = 6;

/// Host-independent safety supervision (see safety.hpp for what each does).
/// Limits themselves (joint range, velocity_max, torque_max) are those of
/// controller.limits; these are the tolerances and timings around them.
struct SafetyConfig {
  float heartbeat_timeout = 0.020F;           // s without an accepted command (run, identify) -> safe state
  float debounce_time = 0.002F;               // s a limit / range violation must persist before the fault
  float joint_range_tolerance = 0.0524F;      // rad (3 deg) beyond the joint range -> joint_limit
  float velocity_tolerance = 1.25F;           // factor on limits.velocity_max (joint velocities) -> velocity_limit
  float torque_tolerance = 1.2F;              // factor on limits.torque_max (measured joint torque) -> torque_limit
  float position_plausible_margin = 0.5236F;  // rad (30 deg) beyond the joint range -> sensor_position_range
  float torque_sensor_range = 10.0F;          // N m, |reading| above -> sensor_torque_range
  float stuck_effort = 0.5F;                  // |duty| at or above which a motor must move
  float stuck_motion = 2.0e-4F;               // rad: less motion than this counts as "not moving"
  float stuck_time = 0.05F;                   // s of high effort without motion -> sensor_position_stuck
  float stuck_load_fraction = 0.5F;           // ... unless the torque sensors carry this share of the commanded torque
  float temperature_max = 85.0F;              // degC, any motor above -> over_temperature
  float temperature_sensor_min = -40.0F;      // degC, plausible reading range of the temperature sensors
  float temperature_sensor_max = 150.0F;      // degC

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    using control::ParamMeta;
    v(ParamMeta{"heartbeat_timeout", "s", 0.001F, 1.0F, "command/heartbeat timeout of run and identify"},
      self.heartbeat_timeout);
    v(ParamMeta{"debounce_time", "s", 0.0F, 0.1F, "persistence of a violation before it faults"}, self.debounce_time);
    v(ParamMeta{"joint_range_tolerance", "rad", 0.0F, 0.5F, "allowed excursion beyond the joint range"},
      self.joint_range_tolerance);
    v(ParamMeta{"velocity_tolerance", "", 1.0F, 4.0F, "factor on velocity_max before velocity_limit"},
      self.velocity_tolerance);
    v(ParamMeta{"torque_tolerance", "", 1.0F, 4.0F, "factor on torque_max before torque_limit"}, self.torque_tolerance);
    v(ParamMeta{"position_plausible_margin", "rad", 0.0F, 3.2F, "beyond the joint range: position sensor fault"},
      self.position_plausible_margin);
    v(ParamMeta{"torque_sensor_range", "N m", 0.1F, 50.0F, "plausible range of the joint torque sensors"},
      self.torque_sensor_range);
    v(ParamMeta{"stuck_effort", "", 0.01F, 1.0F, "duty at which a motor is expected to move"}, self.stuck_effort);
    v(ParamMeta{"stuck_motion", "rad", 0.0F, 0.1F, "motion below this counts as stuck"}, self.stuck_motion);
    v(ParamMeta{"stuck_time", "s", 0.001F, 5.0F, "high effort without motion for this long: stuck sensor"},
      self.stuck_time);
    v(ParamMeta{"stuck_load_fraction", "", 0.0F, 1.0F,
                "torque-sensor share of the commanded torque that explains a stall"},
      self.stuck_load_fraction);
    v(ParamMeta{"temperature_max", "degC", 20.0F, 150.0F, "over-temperature threshold"}, self.temperature_max);
    v(ParamMeta{"temperature_sensor_min", "degC", -60.0F, 50.0F, "lowest plausible temperature reading"},
      self.temperature_sensor_min);
    v(ParamMeta{"temperature_sensor_max", "degC", 50.0F, 250.0F, "highest plausible temperature reading"},
      self.temperature_sensor_max);
  }
  [[nodiscard]] control::Validation validate() const {
    if (const auto r = control::validate_ranges(*this); !r.ok()) return r;
    if (!(temperature_sensor_min < temperature_max && temperature_max < temperature_sensor_max)) {
      return control::Validation::fail("temperature_max", "must lie inside the sensor's plausible range");
    }
    return control::Validation::pass();
  }
};

/// The fixed-rate loop. The board starts its loop timer with rate_hz at boot;
/// a set committed at run time with another rate is applied at a cycle
/// boundary through Io::set_loop_period_us().
struct LoopConfig {
  float rate_hz = 1000.0F;  // Hz

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(control::ParamMeta{"rate_hz", "Hz", 100.0F, 10000.0F, "control loop rate"}, self.rate_hz);
  }
  [[nodiscard]] control::Validation validate() const { return control::validate_ranges(*this); }

  /// Loop period in whole microseconds (what the board's timer can do).
  [[nodiscard]] constexpr std::uint32_t period_us() const {
    return static_cast<std::uint32_t>(1.0e6F / rate_hz + 0.5F);
  }
};

struct FirmwareParams {
  control::FingerControllerConfig controller;
  SafetyConfig safety;
  LoopConfig loop;
  IdentificationConfig identify;

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v.group("controller", self.controller);
    v.group("safety", self.safety);
    v.group("loop", self.loop);
    v.group("identify", self.identify);
  }

  /// Ranges of every field, each block's own checks, then the rules that
  /// tie the blocks together.
  [[nodiscard]] control::Validation validate() const {
    using control::Validation;
    if (const auto r = control::validate_ranges(*this); !r.ok()) return r;
    // One rate: the controller's discretisation must be the loop's period.
    const float ratio = controller.sample_period * loop.rate_hz;
    if (!(ratio > 0.999F && ratio < 1.001F)) {
      return Validation::fail("sample_period", "controller.sample_period must equal 1 / loop.rate_hz");
    }
    // The limit search pushes the motor into its stop: that push must not
    // look like a stuck position sensor.
    if (!(identify.search_pwm_max < safety.stuck_effort)) {
      return Validation::fail("search_pwm_max", "must stay below safety.stuck_effort");
    }
    // Every run (ramp, settle, N logged samples) must fit into the window
    // in which the 100 % level crosses the usable workspace.
    const float run_time =
        identify.accel_time + identify.settle_time + identify.samples_per_run * identify.log_decimation / loop.rate_hz;
    if (!(run_time <= identify.window_time)) {
      return Validation::fail("window_time", "accel_time + settle_time + N decimation / rate exceeds window_time");
    }
    return Validation::pass();
  }
};

/// The defaults at another loop rate (controller period follows).
[[nodiscard]] inline FirmwareParams params_at_rate(FirmwareParams p, float rate_hz) {
  p.loop.rate_hz = rate_hz;
  p.controller.sample_period = 1.0F / rate_hz;
  return p;
}

}  // namespace phalanx::firmware
