#pragma once
// The dashboard's own parameters (not the fingers'): the stream and poll
// rates, how a jog moves, how long a finger whose page went away is held
// before idle, and the request size limit. Described once with
// visit_params like every parameter set of the project: range-checked,
// printed by `phalanx ui --help-params`, settable with `--param NAME=VALUE`.
//
// The safe-stop bound (README, "phalanx ui"): a finger that a page was
// jogging (or had put into run) is held on its frozen reference from the
// moment its WebSocket closes and commanded idle hold_time later (plus at
// most one loop_period).
#include "control/params/param.hpp"

namespace phalanx::ui {

struct UiParams {
  float stream_period = 0.02F;        // s, telemetry batches to the pages (every TPDO1 in them)
  float overview_period = 0.5F;       // s, overview message (NMT, mode, fault, CRCs, bus)
  float slow_poll_period = 0.05F;     // s, one SDO read (CRCs, temperatures, CAN counters) per period, fingers in turn
  float identify_timeout = 120.0F;    // s of bus time for one motor's identification sequence
  float identify_progress = 0.25F;    // s, the 0x2104 progress read while identification runs
  float keepalive_period = 0.005F;    // s, RPDO1 refresh while a finger runs (its own timeout: 20 ms)
  float reference_period = 0.002F;    // s, RPDO1 while a jog moves
  float jog_speed_fraction = 0.5F;    // 1, jog peak speed as a fraction of limits.velocity_max
  float jog_min_duration = 0.2F;      // s, shortest jog
  float hold_time = 0.5F;             // s, frozen reference after the page went away, before idle
  float loop_period = 0.001F;         // s, longest sleep of the bus loop
  float command_timeout = 5.0F;       // s, longest wait of an HTTP command for its result
  float request_limit = 65536.0F;     // bytes, largest request body (HTTP or WebSocket message)
  float history = 60.0F;              // s, raw frames kept for the candump export
  float mode_confirm_timeout = 0.2F;  // s, wait for the TPDO that confirms a mode change

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    using control::ParamMeta;
    v(ParamMeta{"stream_period", "s", 0.005F, 1.0F, "telemetry batches to the pages"}, self.stream_period);
    v(ParamMeta{"overview_period", "s", 0.05F, 10.0F, "overview message period"}, self.overview_period);
    v(ParamMeta{"slow_poll_period", "s", 0.01F, 60.0F,
                "one SDO read of the slow values (CRCs, temperatures, CAN counters) per period, fingers in turn"},
      self.slow_poll_period);
    v(ParamMeta{"identify_timeout", "s", 1.0F, 3600.0F, "bus time for one motor's identification sequence"},
      self.identify_timeout);
    v(ParamMeta{"identify_progress", "s", 0.05F, 5.0F, "0x2104 progress read period while identification runs"},
      self.identify_progress);
    v(ParamMeta{"keepalive_period", "s", 0.001F, 0.01F, "RPDO1 refresh while a finger runs (beats its 20 ms timeout)"},
      self.keepalive_period);
    v(ParamMeta{"reference_period", "s", 0.001F, 0.01F, "RPDO1 period while a jog moves"}, self.reference_period);
    v(ParamMeta{"jog_speed_fraction", "", 0.05F, 1.0F, "jog peak speed / limits.velocity_max"},
      self.jog_speed_fraction);
    v(ParamMeta{"jog_min_duration", "s", 0.05F, 10.0F, "shortest jog"}, self.jog_min_duration);
    v(ParamMeta{"hold_time", "s", 0.0F, 10.0F, "frozen reference after the page went away, before idle"},
      self.hold_time);
    v(ParamMeta{"loop_period", "s", 1.0e-4F, 0.005F, "longest sleep of the bus loop"}, self.loop_period);
    v(ParamMeta{"command_timeout", "s", 0.1F, 60.0F, "longest wait of an HTTP command for its result"},
      self.command_timeout);
    v(ParamMeta{"request_limit", "B", 1024.0F, 4194304.0F, "largest request body or WebSocket message"},
      self.request_limit);
    v(ParamMeta{"history", "s", 10.0F, 600.0F, "raw frames kept for the candump export"}, self.history);
    v(ParamMeta{"mode_confirm_timeout", "s", 0.02F, 2.0F, "wait for the TPDO that confirms a mode change"},
      self.mode_confirm_timeout);
  }
  [[nodiscard]] control::Validation validate() const {
    if (const auto r = control::validate_ranges(*this); !r.ok()) return r;
    if (reference_period > keepalive_period) {
      return control::Validation::fail("reference_period", "must not be longer than keepalive_period");
    }
    return control::Validation::pass();
  }
};

}  // namespace phalanx::ui
