#pragma once
// The dashboard's messages (JSON, nlohmann-json), pure: a page's or an
// HTTP client's command into a Command (or the reason it is refused, with
// nothing done), and the telemetry batch the pages plot.
//
// Commands ({"cmd": ...}; angles in degrees at this edge):
//   {"cmd":"run"|"idle"|"clear_fault", "finger":"index"}
//   {"cmd":"jog", "finger":"index", "target_deg":[dist, abd, flex]}
//   {"cmd":"stop"}                                   every finger idle
//   {"cmd":"params", "finger":"index"}               the committed set as a table (a read)
//   {"cmd":"params_diff"|"params_commit", "finger":"index", "edits":{"key":"value",...}, "store":true}
//   {"cmd":"identify", "finger":"index", "motor":1|2|3}  identification of one motor (progress in the
//                                                    overview's "identify", the result from GET /api/identify)
// Telemetry batch: {"t":"tel","s":[[finger, t_s, rx_wall_ms, q0,q1,q2, r0,r1,r2,
//   v0,v1,v2, tau0,tau1,tau2, cross, mode], ...]}: degrees, deg/s, N m; a
//   reference of null when the finger is not driven.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "host_tools/ui/hand_session.hpp"

namespace phalanx::ui {

struct ParsedCommand {
  std::optional<Command> command;
  bool write = false;  // needs the token
  std::string error;   // why it was refused (empty when parsed)
};

/// `finger_index` names a finger; `owner` is the connection it came on.
[[nodiscard]] ParsedCommand parse_command(std::string_view text, const HandSession& session, std::uint64_t owner);

/// The telemetry batch of `samples` (JSON text).
[[nodiscard]] std::string telemetry_message(const std::vector<Sample>& samples);

/// {"t":"res","id":ID,"ok":..,"error":..,"data":..}
[[nodiscard]] std::string result_message(const CommandResult& r, const nlohmann::json& id);

}  // namespace phalanx::ui
