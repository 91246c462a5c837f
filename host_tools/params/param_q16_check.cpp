#include "host_tools/params/param_q16_check.hpp"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "control/admittance/admittance.hpp"
#include "control/finger/representability_check.hpp"
#include "control/fixed/fixed.hpp"
#include "control/trajectory/reference_rate_limiter.hpp"

namespace phalanx::host {
namespace {

/// "name = ..." (spaces allowed before the '=').
bool is_assignment_to(std::string_view line, std::string_view name) {
  if (!line.starts_with(name)) return false;
  const std::string_view rest = line.substr(name.size());
  const std::size_t k = rest.find_first_not_of(" \t");
  return k != std::string_view::npos && rest[k] == '=';
}

/// 1-based line of a dotted key ("controller.frs_base.nominal_inertia_2") in
/// a TOML or JSON text: the first line naming the leaf after the lines that
/// open its groups, in order ("[controller.frs_base]" in TOML, "frs_base":
/// in JSON). 0 when not found. Both forms are written by this tool with one
/// key per line; the loader has already accepted the text.
std::uint32_t line_of_key(std::string_view text, const std::string& key, bool json) {
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  const std::string table = "[" + key.substr(0, key.rfind('.')) + "]";
  std::size_t part = json ? 0 : parts.size() - 1;
  bool in_table = json;
  std::uint32_t line = 1;
  for (std::size_t pos = 0; pos <= text.size();) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view l = text.substr(pos, end - pos);
    const std::size_t first = l.find_first_not_of(" \t");
    l = first == std::string_view::npos ? std::string_view{} : l.substr(first);
    if (!json && l.starts_with('[')) {
      in_table = l.starts_with(table);
    } else if (in_table) {
      const std::string& want = parts[part];
      const bool hit = json ? l.starts_with("\"" + want + "\"") : is_assignment_to(l, want);
      if (hit) {
        if (part + 1 == parts.size()) return line;
        ++part;
      }
    }
    pos = end + 1;
    ++line;
  }
  return 0;
}

/// The first derived constant of the set that does not fit Q16: its key
/// (below "controller.") and the reason; an empty key when everything fits.
/// Beyond check_representable: the units that check their own coefficients
/// and that a set can make too fine (the admittance's per-joint filter,
/// control/admittance/admittance.hpp), and the firmware's reference rate
/// limiter (limits.velocity_max per loop period, finger_app.hpp), so that a
/// set the finger would refuse at apply time is refused here.
std::pair<std::string, std::string> first_misfit(const firmware::FirmwareParams& p) {
  const control::FingerControllerConfig& c = p.controller;
  if (const control::Validation v = control::check_representable<fixed::Q16>(c); !v.ok()) {
    return {std::string(v.field), std::string(v.reason)};
  }
  control::AdmittanceConfig adm = c.admittance;
  adm.sample_period = c.sample_period;  // as FingerController::configure sets it
  if (const control::Validation v = control::Admittance<fixed::Q16>{}.configure(adm); !v.ok()) {
    return {"admittance." + std::string(v.field), std::string(v.reason)};
  }
  control::ReferenceRateLimiterConfig lim;
  lim.velocity_max = c.limits.velocity_max;
  lim.sample_period = 1.0F / p.loop.rate_hz;
  if (const control::Validation v = control::ReferenceRateLimiter<fixed::Q16>{}.configure(lim); !v.ok()) {
    return {"limits.velocity_max", std::string(v.reason) + " at loop.rate_hz"};
  }
  return {};
}

}  // namespace

std::optional<ParamError> check_fixed_point(const ParamSetFile& set, std::string_view text) {
  const auto [key, reason] = first_misfit(set.params);
  if (key.empty()) return std::nullopt;
  ParamError e;
  e.file = set.source;
  e.key = "controller." + key;
  const bool json = set.source.size() >= 5 && set.source.ends_with(".json");
  e.line = text.empty() ? 0 : line_of_key(text, e.key, json);
  e.reason =
      reason + " in the finger's Q16 build (Cortex-M3); every set must fit it, the host cannot tell the builds apart";
  return e;
}

}  // namespace phalanx::host
