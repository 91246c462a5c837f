#pragma once
// A metric as report text: fixed decimals, or a placeholder where the run did
// not measure it (NaN: no rise time, a run that is missing). One formatter
// for the experiment's reports, findings, family and admittance tables.
#include <cmath>
#include <cstdio>
#include <string>

namespace phalanx::experiment {

[[nodiscard]] inline std::string fixed_text(double v, int digits, const char* nan_text = "n/a") {
  if (std::isnan(v)) return nan_text;
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace phalanx::experiment
