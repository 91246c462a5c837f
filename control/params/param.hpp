#pragma once
// Typed parameters: one description per parameter (name, unit, range, help),
// written once beside the field it describes and used by everything that
// touches parameters: range validation, parameter files on the host, the
// firmware's parameter store and the CAN object dictionary.
//
// A Config struct describes itself with a static visitor:
//
//   struct Config {
//     float kp = 7.2F;   // default lives on the field
//     bool enabled = true;
//     template <class Self, class V> static constexpr void visit_params(Self& self, V& v) {
//       v(ParamMeta{"kp", "N m/rad", 0.0F, 1.0e3F, "proportional gain"}, self.kp);
//       v(ParamMeta{"enabled", "", 0.0F, 1.0F, "compensation on"}, self.enabled);
//       v.group("sub", self.sub);                       // nested Config
//     }
//     Validation validate() const;                     // ranges + cross-field checks
//   };
//
// Self is Config or const Config, so one visitor serves reading and writing.
// Field types: float, bool, and enums
// (range = [0, count-1], names in ParamMeta::choices).
#include <cstdint>
#include <string_view>
#include <type_traits>

namespace phalanx::control {

struct ParamMeta {
  std::string_view name;
  std::string_view unit;  // SI, spelt as in the parameter files ("N m s/rad")
  float min;
  float max;
  std::string_view help;
  const std::string_view* choices = nullptr;  // enum names, index = value
  std::uint8_t choice_count = 0;
};

/// Result of a validation: ok, or the offending field and a reason that a
/// person can act on. Never allocates (both are static strings).
struct [[nodiscard]] Validation {
  std::string_view field;
  std::string_view reason;
  [[nodiscard]] constexpr bool ok() const { return reason.empty(); }
  [[nodiscard]] static constexpr Validation pass() { return {}; }
  [[nodiscard]] static constexpr Validation fail(std::string_view f, std::string_view r) { return {f, r}; }
};

namespace detail {
struct RangeChecker {
  Validation result;
  std::string_view group_name;

  void operator()(const ParamMeta& m, const float& v) {
    if (!result.ok()) return;
    if (__builtin_isnan(v)) {
      result = Validation::fail(m.name, "not a number");
    } else if (v < m.min) {
      result = Validation::fail(m.name, "below its minimum");
    } else if (v > m.max) {
      result = Validation::fail(m.name, "above its maximum");
    }
  }
  void operator()(const ParamMeta&, const bool&) {}
  template <typename E>
  requires std::is_enum_v<E>
  void operator()(const ParamMeta& m, const E& v) {
    if (!result.ok()) return;
    const auto i = static_cast<std::underlying_type_t<E>>(v);
    if (i < 0 || static_cast<unsigned>(i) >= m.choice_count)
      result = Validation::fail(m.name, "not one of its choices");
  }
  template <typename C>
  void group(std::string_view, const C& sub) {
    if (!result.ok()) return;
    result = sub.validate();
  }
};
}  // namespace detail

/// Checks every field of cfg against its declared range (and every nested
/// group's own validate()). Configs call this first in their validate().
template <typename Config>
[[nodiscard]] constexpr Validation validate_ranges(const Config& cfg) {
  detail::RangeChecker checker{};
  Config::visit_params(cfg, checker);
  return checker.result;
}

}  // namespace phalanx::control
