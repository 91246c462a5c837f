#pragma once
// A parameter set of our own for the firmware/params tests: floats with
// ranges, a bool, an enum, a nested group, and a cross-field rule.
#include <cstdint>
#include <string_view>

#include "control/params/param.hpp"

namespace phalanx::test {

using control::ParamMeta;
using control::Validation;

enum class Shape : std::uint8_t { off = 0, soft = 1, hard = 2 };
inline constexpr std::string_view kShapeNames[] = {"off", "soft", "hard"};

struct Window {
  float lo = -1.0F;  // rad
  float hi = 1.0F;   // rad

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"lo", "rad", -3.0F, 3.0F, "lower end"}, self.lo);
    v(ParamMeta{"hi", "rad", -3.0F, 3.0F, "upper end"}, self.hi);
  }
  [[nodiscard]] Validation validate() const {
    if (const auto r = control::validate_ranges(*this); !r.ok()) return r;
    if (!(lo < hi)) return Validation::fail("hi", "must be above lo");
    return Validation::pass();
  }
  friend bool operator==(const Window&, const Window&) = default;
};

struct TestConfig {
  float kp = 7.2F;    // N m/rad
  float kd = 0.1F;    // N m s/rad
  float gain = 1.0F;  // -
  bool enabled = true;
  Shape shape = Shape::soft;
  Window window;

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"kp", "N m/rad", 0.0F, 1.0e3F, "proportional gain"}, self.kp);
    v(ParamMeta{"kd", "N m s/rad", 0.0F, 1.0e2F, "derivative gain"}, self.kd);
    v(ParamMeta{"gain", "", -10.0F, 10.0F, "output gain"}, self.gain);
    v(ParamMeta{"enabled", "", 0.0F, 1.0F, "output on"}, self.enabled);
    v(ParamMeta{"shape", "", 0.0F, 2.0F, "shape", kShapeNames, 3}, self.shape);
    v.group("window", self.window);
  }
  /// Cross-field: kd may not exceed kp (an arbitrary rule for the tests).
  [[nodiscard]] Validation validate() const {
    if (const auto r = control::validate_ranges(*this); !r.ok()) return r;
    if (kd > kp) return Validation::fail("kd", "must not exceed kp");
    return Validation::pass();
  }
  friend bool operator==(const TestConfig&, const TestConfig&) = default;
};

/// A distinct valid set per n (n small).
inline TestConfig numbered_config(int n) {
  TestConfig c;
  c.kp = 10.0F + static_cast<float>(n);
  c.kd = 0.5F + 0.25F * static_cast<float>(n % 8);
  c.gain = -5.0F + 0.5F * static_cast<float>(n % 20);
  c.enabled = (n % 2) == 0;
  c.shape = static_cast<Shape>(n % 3);
  c.window.lo = -2.0F + 0.125F * static_cast<float>(n % 8);
  c.window.hi = 2.0F;
  return c;
}

}  // namespace phalanx::test
