// The dashboard's messages (see ui_messages.hpp).
#include "host_tools/ui/ui_messages.hpp"

#include <cmath>
#include <cstdio>

#include "host_tools/canopen/joint_motion.hpp"

namespace phalanx::ui {

ParsedCommand parse_command(std::string_view text, const HandSession& session, std::uint64_t owner) {
  ParsedCommand out;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    out.error = std::string("malformed message (not JSON): ") + e.what();
    return out;
  }
  if (!j.is_object() || !j.contains("cmd") || !j["cmd"].is_string()) {
    out.error = "malformed message: no \"cmd\" string";
    return out;
  }
  const std::string cmd = j["cmd"].get<std::string>();
  Command c;
  c.owner = owner;
  static const std::vector<std::pair<std::string, Command::Kind>> kinds{{"run", Command::Kind::run},
                                                                        {"idle", Command::Kind::idle},
                                                                        {"clear_fault", Command::Kind::clear_fault},
                                                                        {"jog", Command::Kind::jog},
                                                                        {"stop", Command::Kind::stop},
                                                                        {"params", Command::Kind::params_table},
                                                                        {"params_diff", Command::Kind::params_diff},
                                                                        {"params_commit", Command::Kind::params_commit},
                                                                        {"identify", Command::Kind::identify}};
  bool known = false;
  for (const auto& [name, kind] : kinds) {
    if (name == cmd) {
      c.kind = kind;
      known = true;
    }
  }
  if (!known) {
    out.error = "unknown command '" + cmd + "'";
    return out;
  }
  // Reads: the table and the diff (nothing is written); everything else writes.
  out.write = c.kind != Command::Kind::params_table && c.kind != Command::Kind::params_diff;
  if (c.kind != Command::Kind::stop) {
    if (!j.contains("finger") || !j["finger"].is_string()) {
      out.error = cmd + ": no \"finger\" name";
      return out;
    }
    const std::string name = j["finger"].get<std::string>();
    const auto i = session.finger_index(name);
    if (!i) {
      out.error = cmd + ": no finger '" + name + "'";
      return out;
    }
    c.finger = *i;
  }
  if (c.kind == Command::Kind::jog) {
    const auto& t = j.contains("target_deg") ? j["target_deg"] : nlohmann::json();
    if (!t.is_array() || t.size() != 3) {
      out.error = "jog: \"target_deg\" must be [dist, abd, flex] in degrees";
      return out;
    }
    for (std::size_t a = 0; a < 3; ++a) {
      if (!t[a].is_number() || !std::isfinite(t[a].get<double>())) {
        out.error = "jog: target_deg[" + std::to_string(a) + "] is not a finite number";
        return out;
      }
      c.target[a] = host::rad(t[a].get<double>());
    }
  }
  if (c.kind == Command::Kind::identify) {
    const auto& m = j.contains("motor") ? j["motor"] : nlohmann::json();
    if (!m.is_number_integer() || m.get<int>() < 1 || m.get<int>() > 3) {
      out.error = "identify: \"motor\" must be 1, 2 or 3 (1 = distal, 2, 3 = base)";
      return out;
    }
    c.motor = static_cast<std::uint8_t>(m.get<int>() - 1);
  }
  if (c.kind == Command::Kind::params_diff || c.kind == Command::Kind::params_commit) {
    if (!j.contains("edits") || !j["edits"].is_object()) {
      out.error = cmd + ": \"edits\" must be an object {key: value}";
      return out;
    }
    c.edits = j["edits"];
    if (j.contains("store")) {
      if (!j["store"].is_boolean()) {
        out.error = cmd + ": \"store\" must be true or false";
        return out;
      }
      c.store = j["store"].get<bool>();
    }
  }
  out.command = c;
  return out;
}

namespace {

void put(std::string& s, double v, const char* fmt) {
  if (!std::isfinite(v)) {
    s += "null";
    return;
  }
  char b[32];
  std::snprintf(b, sizeof b, fmt, v);
  s += b;
}

}  // namespace

std::string telemetry_message(const std::vector<Sample>& samples) {
  std::string s = R"({"t":"tel","s":[)";
  s.reserve(samples.size() * 128 + 32);
  bool first = true;
  for (const Sample& x : samples) {
    if (!first) s += ',';
    first = false;
    s += '[';
    s += std::to_string(x.finger);
    s += ',';
    put(s, x.t_s, "%.4f");
    s += ',';
    put(s, x.rx_wall_ms, "%.2f");
    for (const auto* v : {&x.q, &x.ref}) {
      for (const double a : *v) {
        s += ',';
        put(s, host::deg(a), "%.3f");
      }
    }
    for (const double a : x.qd) {
      s += ',';
      put(s, host::deg(a), "%.2f");
    }
    for (const double a : x.tau) {
      s += ',';
      put(s, a, "%.4f");
    }
    s += ',';
    put(s, host::deg(x.cross), "%.4f");
    s += ',';
    s += std::to_string(x.mode);
    s += ']';
  }
  s += "]}";
  return s;
}

std::string result_message(const CommandResult& r, const nlohmann::json& id) {
  nlohmann::json j;
  j["t"] = "res";
  j["id"] = id;
  j["ok"] = r.ok;
  j["error"] = r.error;
  j["data"] = r.data;
  return j.dump();
}

}  // namespace phalanx::ui
