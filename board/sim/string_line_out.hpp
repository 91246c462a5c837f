#pragma once
// The host's sink for the one-line scenario reports (put_scenario_line,
// put_app_scenario_line): text(), real() and dec() appended to a string.
// The targets write the same line through their semihosting console.
#include <cstdio>
#include <string>

namespace phalanx::sim {

struct StringLineOut {
  std::string s;
  StringLineOut& text(const char* t) {
    s += t;
    return *this;
  }
  StringLineOut& real(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    s += buf;
    return *this;
  }
  StringLineOut& dec(long long v) {
    s += std::to_string(v);
    return *this;
  }
};

}  // namespace phalanx::sim
