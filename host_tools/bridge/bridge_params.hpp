#pragma once
// The bridge's own parameters (not the fingers'): how long a command stream
// may pause before the fingers are held, how long they are held before idle,
// how often the bridge refreshes the fingers' command watchdog, how old a
// command may be, and the rates of the slow outputs. Described once with
// visit_params, like every parameter set of the project, so that they are
// range-checked, printed by `phalanx bridge --help-params` and settable with
// `--param NAME=VALUE`.
//
// The safe-stop bound that follows from them (docs in README, "The hand on
// DDS"): a stream that stops is held (frozen reference) at most
// command_deadline + loop_period after its last sample, and every finger is
// commanded idle at most command_deadline + hold_time + loop_period after it.
#include "control/params/param.hpp"
#include "host_tools/glove/teleop_shaping.hpp"

namespace phalanx::bridge {

struct BridgeParams {
  float command_deadline = 0.05F;    // s, DDS deadline of the command readers; a longer gap: hold
  float hold_time = 0.2F;            // s, frozen reference before idle
  float keepalive_period = 0.005F;   // s, RPDO1 refresh while run (the finger's own timeout: 20 ms)
  float max_command_age = 0.1F;      // s, a sample older than this (source timestamp) is stale
  float loop_period = 0.001F;        // s, longest sleep of the bridge loop
  float status_period = 0.5F;        // s, status topic
  float slow_poll_period = 0.05F;    // s, between two SDO reads of the slow values (0.54 % of a 1 Mbit/s bus)
  float trajectory_period = 0.002F;  // s, reference rate while a JointTrajectory plays
  // The teleop topic (the glove station on another machine): the shaping and
  // the timeout of local teleoperation (glove::TeleopShapingConfig, same
  // defaults and ranges), applied to the mapped angles the station publishes.
  float teleop_filter_hz = glove::TeleopShapingConfig{}.filter_hz;          // Hz, low-pass (0: off)
  float teleop_velocity_max = glove::TeleopShapingConfig{}.velocity_max;    // rad/s per joint
  float teleop_max_interval = glove::TeleopShapingConfig{}.max_interval;    // s, longest interval used
  float teleop_stall_timeout = glove::TeleopShapingConfig{}.stall_timeout;  // s without a reference: idle

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    using control::ParamMeta;
    v(ParamMeta{"command_deadline", "s", 0.005F, 1.0F, "a command stream pausing longer puts the fingers into hold"},
      self.command_deadline);
    v(ParamMeta{"hold_time", "s", 0.0F, 5.0F, "frozen reference after a stream stopped, before idle"}, self.hold_time);
    v(ParamMeta{"keepalive_period", "s", 0.001F, 0.01F,
                "RPDO1 refresh while the fingers run (beats their 20 ms timeout)"},
      self.keepalive_period);
    v(ParamMeta{"max_command_age", "s", 0.001F, 10.0F, "commands older than this (source timestamp) are stale"},
      self.max_command_age);
    v(ParamMeta{"loop_period", "s", 1.0e-4F, 0.005F, "longest sleep of the bridge loop"}, self.loop_period);
    v(ParamMeta{"status_period", "s", 0.05F, 10.0F, "period of the status topic"}, self.status_period);
    v(ParamMeta{"slow_poll_period", "s", 0.01F, 60.0F,
                "between two SDO reads of the slow values (CRC, temperatures, CAN counters; one value each)"},
      self.slow_poll_period);
    v(ParamMeta{"trajectory_period", "s", 0.001F, 0.01F, "reference period while a JointTrajectory plays"},
      self.trajectory_period);
    v(ParamMeta{"teleop_filter_hz", "Hz", 0.0F, 200.0F, "teleop topic: low-pass cut-off of the references (0: off)"},
      self.teleop_filter_hz);
    v(ParamMeta{"teleop_velocity_max", "rad/s", 0.05F, 50.0F,
                "teleop topic: largest reference speed per joint (and at most each finger's velocity_max)"},
      self.teleop_velocity_max);
    v(ParamMeta{"teleop_max_interval", "s", 0.001F, 1.0F, "teleop topic: longest sample interval the filter uses"},
      self.teleop_max_interval);
    v(ParamMeta{"teleop_stall_timeout", "s", 0.005F, 2.0F, "teleop topic: no reference this long: every finger idle"},
      self.teleop_stall_timeout);
  }
  /// The teleop topic's shaping as local teleoperation's configuration.
  [[nodiscard]] glove::TeleopShapingConfig teleop_shaping() const {
    glove::TeleopShapingConfig c;
    c.filter_hz = teleop_filter_hz;
    c.velocity_max = teleop_velocity_max;
    c.max_interval = teleop_max_interval;
    c.stall_timeout = teleop_stall_timeout;
    return c;
  }
  [[nodiscard]] control::Validation validate() const {
    if (const auto r = control::validate_ranges(*this); !r.ok()) return r;
    if (keepalive_period >= command_deadline) {
      return control::Validation::fail("keepalive_period", "must be shorter than command_deadline");
    }
    return control::Validation::pass();
  }
};

}  // namespace phalanx::bridge
