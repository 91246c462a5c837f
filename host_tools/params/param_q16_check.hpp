#pragma once
// A parameter set must fit the fixed-point build of the finger before it is
// flashed (issue 9). The host cannot tell from a node's identity whether the
// finger runs the float build (Cortex-M4F) or the Q15.16 one (Cortex-M3, no
// FPU), and a set file is meant for either: so every set is checked against
// Q16, the narrower of the two (for float everything fits). The check is the
// controller's own (control/finger/representability_check.hpp: the nominal
// inertias and their reciprocals, the FRS weights, gains and 1/w1, the PD
// gains, kt and 1/kt, the duty and torque limits), plus the admittance's
// own filter check (its per-joint cut-off min(k / damping, torque_cutoff))
// and the firmware's reference rate limiter (limits.velocity_max / rate),
// so that what the host accepts is what the finger's Q16 build applies.
#include <optional>

#include "host_tools/params/param_set_file.hpp"

namespace phalanx::host {

/// The error, naming the parameter ("controller.frs_base.nominal_inertia_2")
/// with the file and the line of its key, when a derived constant of the set
/// does not fit Q16; nothing when the set fits. `text` is the file's text
/// (TOML or JSON, by set.source's extension) for the line; empty: line 0.
[[nodiscard]] std::optional<ParamError> check_fixed_point(const ParamSetFile& set, std::string_view text = {});

}  // namespace phalanx::host
