#pragma once
// Parameters of the identification data collection (SPEC §2.2, thesis
// §2.2.2 / Appendix A), as part of the finger's parameter set. All SI units
// on the output side of the gears (rad, rad/s, N m, s); duties normalised.
#include <cstddef>

#include "control/params/param.hpp"

namespace phalanx::firmware {

/// Capacity of the identification log in samples (a compile-time constant:
/// the log is a fixed RAM buffer, 4 bytes per sample). Four velocity levels
/// in two directions = 8 friction runs of N samples, then the inertia
/// segment (run 8) of M samples: 8 N + M <= kIdLogCapacity.
inline constexpr std::size_t kIdLogCapacity = 1536;
inline constexpr std::size_t kIdRuns = 8;                // friction runs (velocity levels x directions)
inline constexpr std::size_t kIdInertiaRun = kIdRuns;    // index of the inertia segment in the log
inline constexpr std::size_t kIdLogRuns = kIdRuns + 1U;  // runs in the log, the inertia segment included
inline constexpr std::size_t kIdMaxSamplesPerRun = kIdLogCapacity / kIdRuns;
inline constexpr std::size_t kIdLevels = kIdRuns / 2U;  // velocity levels (each run both ways)
static_assert(kIdLevels * 2U == kIdRuns, "runs come in pairs (negative, positive) per level");
/// The levels are 1..4 quarters of the 100 % level: the lowest is this fraction of it.
inline constexpr float kIdLowestLevel = 1.0F / static_cast<float>(kIdLevels);

struct IdentificationConfig {
  // Limit search (in place of the person pushing the motor to its stops).
  float search_velocity = 1.0F;  // rad/s, slow drive towards each stop (also used to reposition)
  // Duty limit while searching (must stay below safety.stuck_effort): kt
  // search_pwm_max = 1.35 N m at kt 3 N m breaks away any motor the plant
  // family admits (breakaway <= 0.5 x the 2.5 N m torque limit = 1.25 N m);
  // at 0.35 (1.05 N m) 10 of 50 family plants never left their lower end.
  float search_pwm_max = 0.45F;
  float search_timeout = 10.0F;  // s, per direction
  float stall_velocity = 0.05F;  // rad/s: below this the motor counts as stalled
  float stall_time = 0.1F;       // s the motor must stay stalled (and must have moved before)
  // Guided workspace (set_mode(identify) with the guided flag, for fingers
  // whose stops must not be hit by the drive): the motor is left free and a
  // person pushes it to each end and holds it there; the finger records the
  // extremes. An end counts once the motor rests (|v| < stall_velocity)
  // within stall_velocity * stall_time of the extreme for guided_rest_time,
  // after the extreme has moved more than margin from where the phase began.
  float guided_rest_time = 0.5F;  // s the person holds the motor at an end
  float guided_timeout = 30.0F;   // s allowed to bring the motor to one end
  // Velocity levels.
  float margin = 0.05235988F;      // rad (3 deg) kept free at each end of the workspace
  float window_time = 0.5F;        // s: the 100 % level crosses the usable workspace in this time
  float velocity_cap = 3.0F;       // rad/s, the 100 % level never exceeds this (nor limits.velocity_max)
  float accel_time = 0.05F;        // s, velocity ramp up (and down) of each run
  float settle_time = 0.1F;        // s at the level before logging starts (also after repositioning)
  float samples_per_run = 125.0F;  // N, an integer, the same for every level and direction
  float log_decimation = 1.0F;     // log every k-th cycle (an integer): spreads N over a longer time at high rates
  // Spread of each run's log over the workspace: a run logs every d-th cycle
  // with the largest integer d >= log_decimation whose N samples fit into
  // log_spread of the travel left after its ramp and settling (0: d =
  // log_decimation). Slow levels then log over most of the workspace, so
  // the position-dependent friction (ripple) averages out the same way at
  // every level, and no run needs a long reposition before it.
  float log_spread = 0.7F;
  // Inertia segment (run 8, after the eight friction runs): from the lower
  // end the motor moves up at a mean velocity with a triangular velocity
  // wave on top (constant acceleration +-4 A f), logged at the full rate:
  // the acceleration that Connette's I column and the inertia fit need.
  float inertia_samples = 300.0F;  // M, an integer (0: no inertia segment)
  float inertia_velocity = 1.5F;   // rad/s, mean velocity (lowered if the workspace is shorter)
  float inertia_amplitude = 0.6F;  // wave amplitude A as a fraction of the mean velocity (< 1: no reversal)
  float inertia_frequency = 8.0F;  // Hz of the velocity wave
  float pwm_max = 0.8F;            // duty limit of every motor during the runs
  // Velocity-level PD of the selected motor: tau = kp (q_ramp - q) + kd (v_ref - v),
  // q_ramp the integral of v_ref (P on the integrated velocity error, D on the
  // velocity error: zero steady-state velocity error against friction).
  float velocity_kp = 20.0F;    // N m/rad
  float velocity_kd = 0.4F;     // N m s/rad
  float max_ramp_error = 0.2F;  // rad, |q_ramp - q| is clamped to this (anti-windup, bounded stall push)
  // Position hold of the other two motors.
  float hold_kp = 20.0F;  // N m/rad
  float hold_kd = 0.4F;   // N m s/rad

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    using control::ParamMeta;
    v(ParamMeta{"search_velocity", "rad/s", 0.01F, 5.0F, "drive velocity of the limit search and repositioning"},
      self.search_velocity);
    v(ParamMeta{"search_pwm_max", "", 0.01F, 1.0F, "duty limit during the limit search"}, self.search_pwm_max);
    v(ParamMeta{"search_timeout", "s", 0.1F, 120.0F, "time allowed to find one limit"}, self.search_timeout);
    v(ParamMeta{"stall_velocity", "rad/s", 0.001F, 1.0F, "speed below which the motor counts as stalled"},
      self.stall_velocity);
    v(ParamMeta{"stall_time", "s", 0.005F, 5.0F, "time stalled that marks a limit"}, self.stall_time);
    v(ParamMeta{"margin", "rad", 0.0F, 0.5F, "workspace margin at each end (3 deg in the thesis)"}, self.margin);
    v(ParamMeta{"window_time", "s", 0.05F, 20.0F, "time in which the 100 % level crosses the usable workspace"},
      self.window_time);
    v(ParamMeta{"velocity_cap", "rad/s", 0.01F, 20.0F, "largest 100 % level"}, self.velocity_cap);
    v(ParamMeta{"accel_time", "s", 0.001F, 5.0F, "velocity ramp time of each run"}, self.accel_time);
    v(ParamMeta{"settle_time", "s", 0.0F, 5.0F, "time at the level before logging, and after repositioning"},
      self.settle_time);
    v(ParamMeta{"samples_per_run", "", 1.0F, static_cast<float>(kIdMaxSamplesPerRun),
                "logged samples per level and direction (an integer)"},
      self.samples_per_run);
    v(ParamMeta{"log_decimation", "", 1.0F, 100.0F, "log every k-th control cycle (an integer)"}, self.log_decimation);
    v(ParamMeta{"pwm_max", "", 0.01F, 1.0F, "duty limit during the runs"}, self.pwm_max);
    v(ParamMeta{"log_spread", "", 0.0F, 1.0F, "share of a run's free travel its log may span (0: fixed decimation)"},
      self.log_spread);
    v(ParamMeta{"inertia_samples", "", 0.0F, static_cast<float>(kIdLogCapacity),
                "samples of the inertia segment (an integer, 0: none)"},
      self.inertia_samples);
    v(ParamMeta{"inertia_velocity", "rad/s", 0.01F, 20.0F, "mean velocity of the inertia segment"},
      self.inertia_velocity);
    v(ParamMeta{"inertia_amplitude", "", 0.0F, 0.95F, "velocity wave amplitude of the inertia segment / its mean"},
      self.inertia_amplitude);
    v(ParamMeta{"inertia_frequency", "Hz", 0.1F, 100.0F, "velocity wave frequency of the inertia segment"},
      self.inertia_frequency);
    v(ParamMeta{"velocity_kp", "N m/rad", 0.0F, 1000.0F, "velocity-level PD: gain on the integrated velocity error"},
      self.velocity_kp);
    v(ParamMeta{"velocity_kd", "N m s/rad", 0.0F, 100.0F, "velocity-level PD: gain on the velocity error"},
      self.velocity_kd);
    v(ParamMeta{"max_ramp_error", "rad", 0.001F, 1.0F, "clamp of the integrated velocity error"}, self.max_ramp_error);
    v(ParamMeta{"hold_kp", "N m/rad", 0.0F, 1000.0F, "position hold of the other motors: stiffness"}, self.hold_kp);
    v(ParamMeta{"hold_kd", "N m s/rad", 0.0F, 100.0F, "position hold of the other motors: damping"}, self.hold_kd);
    // Appended (schema 3), so that the sub-indices of the parameters above stay where they were.
    v(ParamMeta{"guided_rest_time", "s", 0.05F, 10.0F, "guided workspace: time held at an end that marks it"},
      self.guided_rest_time);
    v(ParamMeta{"guided_timeout", "s", 1.0F, 600.0F, "guided workspace: time allowed to reach one end"},
      self.guided_timeout);
  }

  [[nodiscard]] control::Validation validate() const {
    if (const auto r = control::validate_ranges(*this); !r.ok()) return r;
    if (!is_integer(samples_per_run)) return control::Validation::fail("samples_per_run", "must be an integer");
    if (!is_integer(log_decimation)) return control::Validation::fail("log_decimation", "must be an integer");
    if (!is_integer(inertia_samples)) return control::Validation::fail("inertia_samples", "must be an integer");
    if (samples_per_run * static_cast<float>(kIdRuns) + inertia_samples > static_cast<float>(kIdLogCapacity)) {
      return control::Validation::fail("inertia_samples", "8 runs of N samples and the inertia segment exceed the log");
    }
    return control::Validation::pass();
  }

  [[nodiscard]] static constexpr bool is_integer(float x) { return static_cast<float>(static_cast<long>(x)) == x; }
};

}  // namespace phalanx::firmware
