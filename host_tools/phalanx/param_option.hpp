#pragma once
// --param NAME=VALUE onto a host tool's own parameter set (the bridge's, the
// dashboard's): unknown names and values that are not numbers are refused with
// the known names; the set's ranges are checked by its validate() afterwards.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

#include "control/params/param.hpp"
#include "host_tools/phalanx/can_context.hpp"

namespace phalanx::cli {

/// `what` names the set in the message ("bridge", "ui").
template <class Params>
void apply_param_option(Params& p, const std::string& item, std::string_view what) {
  const std::size_t eq = item.find('=');
  if (eq == std::string::npos) throw BadInput("--param " + item + ": NAME=VALUE");
  const std::string name = item.substr(0, eq);
  const std::string text = item.substr(eq + 1);
  float value = 0.0F;
  try {
    std::size_t used = 0;
    value = std::stof(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw BadInput("--param " + name + ": '" + text + "' is not a number");
  }
  bool found = false;
  std::string known;
  auto visit = [&](const control::ParamMeta& m, float& field) {
    known += (known.empty() ? "" : ", ") + std::string(m.name);
    if (m.name == name) {
      field = value;
      found = true;
    }
  };
  Params::visit_params(p, visit);
  if (!found) throw BadInput("--param " + name + ": no such " + std::string(what) + " parameter (" + known + ")");
}

}  // namespace phalanx::cli
