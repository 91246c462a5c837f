#pragma once
// What the bridge does when a command stream stops: the fingers are held
// (they keep running on the last reference, which the bridge keeps
// refreshing so the finger's own 20 ms command timeout does not trip), then
// commanded idle. Pure: the caller gives the times (bus clock, s).
//
//   idle  --accepted command-->  active
//   active --no command for command_deadline (or the DDS deadline missed)--> hold
//   hold  --accepted command-->  active
//   hold  --hold_time passed-->  idle (the fingers are commanded idle, the owner released)
// A JointTrajectory counts as a stream until its last point: the deadline
// runs from there. The teleop topic has timeouts of its own, those of local
// teleoperation (BridgeParams::teleop_stall_timeout, no hold: a stalled
// glove stops the hand, as `glove teleop` on the bus does): each accepted
// command sets the timeouts that apply until the next one.
#include "host_tools/bridge/bridge_params.hpp"

namespace phalanx::bridge {

enum class StreamState : unsigned char { idle, active, hold };
[[nodiscard]] constexpr const char* to_string(StreamState s) {
  return s == StreamState::idle ? "idle" : (s == StreamState::active ? "active" : "hold");
}

enum class SafetyAction : unsigned char { none, start_run, enter_hold, enter_idle };

/// How long a stream may pause before hold, and how long hold lasts (s).
struct StreamTimeouts {
  double deadline = 0.0;
  double hold = 0.0;
};

class StreamSafety {
 public:
  explicit StreamSafety(const BridgeParams& p)
      : commands_{static_cast<double>(p.command_deadline), static_cast<double>(p.hold_time)},
        teleop_{static_cast<double>(p.teleop_stall_timeout), 0.0},
        deadline_(commands_.deadline),
        hold_time_(commands_.hold) {}

  /// An accepted command at `t`; `busy_until` is when a trajectory it starts ends (or t).
  [[nodiscard]] SafetyAction on_command(double t, double busy_until) { return on_stream(t, busy_until, commands_); }
  /// An accepted teleop reference at `t` (local teleoperation's timeouts).
  [[nodiscard]] SafetyAction on_teleop(double t) { return on_stream(t, t, teleop_); }

  /// The DDS deadline of a command reader was missed (a backstop to tick()).
  [[nodiscard]] SafetyAction on_deadline_missed(double t) {
    if (state_ != StreamState::active || t < last_) return SafetyAction::none;
    return enter_hold(t);
  }
  [[nodiscard]] SafetyAction tick(double t) {
    if (state_ == StreamState::active && t - last_ > deadline_) return enter_hold(t);
    if (state_ == StreamState::hold && t - hold_start_ >= hold_time_) {
      state_ = StreamState::idle;
      return SafetyAction::enter_idle;
    }
    return SafetyAction::none;
  }
  /// Fault or bus trouble: straight to idle.
  void force_idle() { state_ = StreamState::idle; }

  [[nodiscard]] StreamState state() const { return state_; }
  [[nodiscard]] double last_command() const { return last_; }

 private:
  SafetyAction on_stream(double t, double busy_until, const StreamTimeouts& to) {
    last_ = t > busy_until ? t : busy_until;
    deadline_ = to.deadline;
    hold_time_ = to.hold;
    const StreamState before = state_;
    state_ = StreamState::active;
    return before == StreamState::idle ? SafetyAction::start_run : SafetyAction::none;
  }
  SafetyAction enter_hold(double t) {
    state_ = StreamState::hold;
    hold_start_ = t;
    return SafetyAction::enter_hold;
  }
  StreamTimeouts commands_;
  StreamTimeouts teleop_;
  double deadline_;  // of the stream that runs
  double hold_time_;
  StreamState state_ = StreamState::idle;
  double last_ = 0.0;
  double hold_start_ = 0.0;
};

}  // namespace phalanx::bridge
