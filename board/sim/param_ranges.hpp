#pragma once
// Range validation for host-side Configs whose fields may be double.
//
// control::validate_ranges (control/params/param.hpp) only knows float, bool
// and enum fields: a double field there is an ambiguous overload (double ->
// float and double -> bool are both standard conversions). The simulated
// plant is host-only and keeps its state in double, so this is the same
// checker with a double overload. The declared range (ParamMeta::min/max) is
// float; a double field is compared against the float bounds widened to
// double, so a bound means exactly what it says for either field type.
#include <cmath>
#include <concepts>
#include <string_view>
#include <type_traits>

#include "control/params/param.hpp"

namespace phalanx::sim {

namespace detail {

template <class C>
concept HasValidate = requires(const C& c) {
  { c.validate() } -> std::same_as<control::Validation>;
};

struct RangeCheckerF64 {
  control::Validation result;

  template <class T>
  requires(std::is_same_v<T, float> || std::is_same_v<T, double>) void check(const control::ParamMeta& m, T v) {
    if (!result.ok()) return;
    if (std::isnan(v)) {
      result = control::Validation::fail(m.name, "not a number");
    } else if (v < static_cast<T>(m.min)) {
      result = control::Validation::fail(m.name, "below its minimum");
    } else if (v > static_cast<T>(m.max)) {
      result = control::Validation::fail(m.name, "above its maximum");
    }
  }
  void operator()(const control::ParamMeta& m, const float& v) { check(m, v); }
  void operator()(const control::ParamMeta& m, const double& v) { check(m, v); }
  void operator()(const control::ParamMeta&, const bool&) {}
  template <typename E>
  requires std::is_enum_v<E>
  void operator()(const control::ParamMeta& m, const E& v) {
    if (!result.ok()) return;
    const auto i = static_cast<std::underlying_type_t<E>>(v);
    if (i < 0 || static_cast<unsigned>(i) >= m.choice_count) {
      result = control::Validation::fail(m.name, "not one of its choices");
    }
  }
  template <typename C>
  void group(std::string_view, const C& sub) {
    if (!result.ok()) return;
    if constexpr (HasValidate<C>) {
      result = sub.validate();
    } else {
      C::visit_params(sub, *this);
    }
  }
};

}  // namespace detail

/// Every field of cfg against its declared range, float and double alike;
/// nested groups through their own validate() when they have one.
template <typename Config>
[[nodiscard]] control::Validation validate_ranges(const Config& cfg) {
  detail::RangeCheckerF64 checker{};
  Config::visit_params(cfg, checker);
  return checker.result;
}

}  // namespace phalanx::sim
