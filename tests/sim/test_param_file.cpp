// The generic TOML binder, on a small Config with every field kind: float,
// double, bool, enum, nested groups, a cross-field validate().
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "board/sim/param_file.hpp"

namespace {

using phalanx::control::ParamMeta;
using phalanx::control::Validation;
using phalanx::sim::ParamError;
using phalanx::sim::ParamLoadResult;

enum class Mode : std::uint8_t { off, coulomb, coulomb_viscous };
constexpr std::string_view kModeNames[] = {"off", "coulomb", "coulomb_viscous"};

struct Inner {
  double c = 0.32;
  float b = 0.39F;
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v(ParamMeta{"c", "N m", 0.0F, 10.0F, "Coulomb level"}, self.c);
    v(ParamMeta{"b", "N m s/rad", 0.0F, 10.0F, "viscous coefficient"}, self.b);
  }
  [[nodiscard]] Validation validate() const {
    if (const Validation r = phalanx::sim::validate_ranges(*this); !r.ok()) return r;
    if (static_cast<double>(b) > 5.0 * c) return Validation::fail("b", "must not exceed 5 c");
    return Validation::pass();
  }
};

struct Friction {
  Inner motor2{};
  Inner motor3{0.53, 0.42F};
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v.group("motor2", self.motor2);
    v.group("motor3", self.motor3);
  }
  [[nodiscard]] Validation validate() const { return phalanx::sim::validate_ranges(*this); }
};

struct TestConfig {
  float kp = 7.2F;
  double angle = 0.5;     // rad
  double vmax = 6.0;      // rad/s
  double length = 0.055;  // m
  bool enabled = true;
  Mode mode = Mode::coulomb_viscous;
  Friction friction{};
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v(ParamMeta{"kp", "N m/rad", 0.0F, 1.0e3F, "proportional gain"}, self.kp);
    v(ParamMeta{"angle", "rad", -1.0F, 1.0F, "an angle"}, self.angle);
    v(ParamMeta{"vmax", "rad/s", 0.0F, 10.0F, "a speed"}, self.vmax);
    v(ParamMeta{"length", "m", 0.0F, 0.2F, "a length"}, self.length);
    v(ParamMeta{"enabled", "", 0.0F, 1.0F, "on"}, self.enabled);
    v(ParamMeta{"mode", "", 0.0F, 2.0F, "model", kModeNames, 3}, self.mode);
    v.group("friction", self.friction);
  }
  [[nodiscard]] Validation validate() const { return phalanx::sim::validate_ranges(*this); }
};

bool same(const TestConfig& a, const TestConfig& b) {
  return a.kp == b.kp && a.angle == b.angle && a.vmax == b.vmax && a.length == b.length && a.enabled == b.enabled &&
         a.mode == b.mode && a.friction.motor2.c == b.friction.motor2.c && a.friction.motor2.b == b.friction.motor2.b &&
         a.friction.motor3.c == b.friction.motor3.c && a.friction.motor3.b == b.friction.motor3.b;
}

// Line numbers below refer to this text (line 1 = "kp = ...").
const std::string kGood =
    "kp = { value = 7.2, unit = \"N m/rad\" }\n"     // 1
    "angle = { value = 0.5, unit = \"rad\" }\n"      // 2
    "vmax = { value = 6, unit = \"rad/s\" }\n"       // 3
    "length = { value = 0.055, unit = \"m\" }\n"     // 4
    "enabled = true\n"                               // 5
    "mode = \"coulomb_viscous\"\n"                   // 6
    "[friction.motor2]\n"                            // 7
    "c = { value = 0.32, unit = \"N m\" }\n"         // 8
    "b = { value = 0.39, unit = \"N m s/rad\" }\n"   // 9
    "[friction.motor3]\n"                            // 10
    "c = { value = 0.53, unit = \"N m\" }\n"         // 11
    "b = { value = 0.42, unit = \"N m s/rad\" }\n";  // 12

std::string replace_line(const std::string& text, int line, const std::string& with) {
  std::string out;
  int n = 1;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    const std::string l = text.substr(pos, end - pos);
    out += (n == line ? with : l) + "\n";
    pos = end + 1;
    ++n;
  }
  return out;
}

TestConfig modified() {
  TestConfig c;
  c.kp = 1.0F;
  c.angle = -0.25;
  c.friction.motor3.c = 9.0;
  c.enabled = false;
  return c;
}

/// Loads text into a modified config and checks: exactly one error, naming
/// file, line, key, reason; the config untouched.
void expect_error(const std::string& text, std::uint32_t line, const std::string& key, const std::string& reason_part) {
  TestConfig cfg = modified();
  const ParamLoadResult r = phalanx::sim::load_param_string(text, "test.toml", cfg);
  ASSERT_FALSE(r.ok()) << text;
  ASSERT_EQ(r.errors.size(), 1U) << r.to_string();
  const ParamError& e = r.errors[0];
  EXPECT_EQ(e.file, "test.toml");
  EXPECT_EQ(e.line, line) << r.to_string();
  EXPECT_EQ(e.key, key) << r.to_string();
  EXPECT_NE(e.reason.find(reason_part), std::string::npos) << r.to_string();
  EXPECT_TRUE(same(cfg, modified())) << "config changed on error";
  // The message carries all of it.
  const std::string msg = e.to_string();
  EXPECT_NE(msg.find("test.toml:" + std::to_string(line)), std::string::npos) << msg;
  EXPECT_NE(msg.find(key), std::string::npos) << msg;
}

TEST(ParamFile, LoadsGoodFile) {
  TestConfig cfg = modified();
  const ParamLoadResult r = phalanx::sim::load_param_string(kGood, "good.toml", cfg);
  ASSERT_TRUE(r.ok()) << r.to_string();
  EXPECT_TRUE(same(cfg, TestConfig{}));
  EXPECT_EQ(cfg.kp, 7.2F);
  EXPECT_EQ(cfg.vmax, 6.0);  // an integer value is accepted for a number
}

TEST(ParamFile, RoundTripDefaults) {
  const std::string text = phalanx::sim::write_param_string(TestConfig{}, "title");
  TestConfig cfg = modified();
  const ParamLoadResult r = phalanx::sim::load_param_string(text, "rt.toml", cfg);
  ASSERT_TRUE(r.ok()) << r.to_string() << "\n" << text;
  EXPECT_TRUE(same(cfg, TestConfig{}));
  EXPECT_EQ(phalanx::sim::write_param_string(cfg, "title"), text);
}

TEST(ParamFile, RoundTripIsBitExact) {
  TestConfig c;
  c.kp = 0.1F + 0.2F;
  c.angle = 0.1 + 0.2;  // 0.30000000000000004
  c.vmax = std::nextafter(6.0, 7.0);
  c.length = 1.0 / 3.0 * 0.1;
  c.friction.motor2.b = 1.0F / 3.0F;
  c.friction.motor2.c = 1.0 / 7.0;
  c.friction.motor3.c = 5e-300;
  c.friction.motor3.b = 0.0F;
  c.mode = Mode::off;
  c.enabled = false;
  TestConfig back;
  const std::string text = phalanx::sim::write_param_string(c);
  const ParamLoadResult r = phalanx::sim::load_param_string(text, "x", back);
  ASSERT_TRUE(r.ok()) << r.to_string() << "\n" << text;
  EXPECT_TRUE(same(back, c)) << text;
}

TEST(ParamFile, FileRoundTripAndThrowingReader) {
  const auto path = std::filesystem::temp_directory_path() / "phalanx_test_param_file.toml";
  phalanx::sim::write_param_file(path, modified());
  const auto back = phalanx::sim::read_param_file<TestConfig>(path);
  EXPECT_TRUE(same(back, modified()));
  std::filesystem::remove(path);
  try {
    (void)phalanx::sim::read_param_file<TestConfig>(path);
    FAIL() << "expected ParamFileError";
  } catch (const phalanx::sim::ParamFileError& e) {
    ASSERT_EQ(e.errors().size(), 1U);
    EXPECT_EQ(e.errors()[0].line, 0U);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(ParamFile, UnitConversions) {
  std::string t = kGood;
  t = replace_line(t, 2, "angle = { value = 45, unit = \"deg\" }");
  t = replace_line(t, 3, "vmax = { value = 180, unit = \"deg/s\" }");
  t = replace_line(t, 4, "length = { value = 55, unit = \"mm\" }");
  TestConfig cfg;
  ASSERT_TRUE(phalanx::sim::load_param_string(t, "u", cfg).ok());
  EXPECT_NEAR(cfg.angle, std::numbers::pi / 4.0, 1e-15);
  EXPECT_NEAR(cfg.vmax, std::numbers::pi, 1e-15);
  EXPECT_NEAR(cfg.length, 0.055, 1e-17);
  // The range applies after conversion: 90 deg = 1.57 rad > 1 rad.
  expect_error(replace_line(kGood, 2, "angle = { value = 90, unit = \"deg\" }"), 2, "angle", "above its maximum");
}

TEST(ParamFile, MissingKey) {
  expect_error(replace_line(kGood, 8, ""), 7, "friction.motor2.c", "missing key");
  expect_error(replace_line(kGood, 5, ""), 1, "enabled", "missing key");
}

TEST(ParamFile, MissingTable) {
  std::string t = replace_line(kGood, 10, "");
  t = replace_line(t, 11, "");
  t = replace_line(t, 12, "");
  expect_error(t, 7, "friction.motor3", "missing table");
}

TEST(ParamFile, UnknownKey) {
  expect_error(kGood + "extra = 1\n", 13, "friction.motor3.extra", "unknown key");
  expect_error(replace_line(kGood, 6, "mode = \"coulomb_viscous\"\nki = { value = 1, unit = \"\" }"), 7, "ki",
               "unknown key");
  expect_error(replace_line(kGood, 8, "c = { value = 0.32, unit = \"N m\", typo = 1 }"), 8, "friction.motor2.c.typo",
               "unknown key");
  expect_error(kGood + "[friction.motor4]\n", 13, "friction.motor4", "unknown key");
}

TEST(ParamFile, WrongUnit) {
  expect_error(replace_line(kGood, 8, "c = { value = 0.32, unit = \"N mm\" }"), 8, "friction.motor2.c",
               "does not match the declared unit \"N m\"");
  expect_error(replace_line(kGood, 2, "angle = { value = 0.5, unit = \"m\" }"), 2, "angle", "declared unit \"rad\"");
  expect_error(replace_line(kGood, 8, "c = { value = 0.32 }"), 8, "friction.motor2.c", "missing 'unit'");
}

TEST(ParamFile, OutOfRange) {
  expect_error(replace_line(kGood, 11, "c = { value = 10.5, unit = \"N m\" }"), 11, "friction.motor3.c",
               "above its maximum");
  expect_error(replace_line(kGood, 1, "kp = { value = -1, unit = \"N m/rad\" }"), 1, "kp", "below its minimum");
  expect_error(replace_line(kGood, 1, "kp = { value = nan, unit = \"N m/rad\" }"), 1, "kp", "not a number");
}

TEST(ParamFile, CrossFieldValidation) {
  // b = 3 > 5 c = 1.6: Inner::validate() fails, reported at the key of b.
  expect_error(replace_line(kGood, 9, "b = { value = 3, unit = \"N m s/rad\" }"), 9, "friction.motor2.b",
               "must not exceed 5 c");
}

TEST(ParamFile, SyntaxError) {
  TestConfig cfg = modified();
  const ParamLoadResult r = phalanx::sim::load_param_string(
      replace_line(kGood, 9, "b = { value = 0.39, unit = \"N m s/rad\""), "test.toml", cfg);
  ASSERT_EQ(r.errors.size(), 1U);
  EXPECT_EQ(r.errors[0].file, "test.toml");
  EXPECT_EQ(r.errors[0].line, 9U) << r.to_string();
  EXPECT_NE(r.errors[0].reason.find("syntax error"), std::string::npos);
  EXPECT_TRUE(same(cfg, modified()));
  // A duplicate key is a syntax error too.
  const ParamLoadResult d = phalanx::sim::load_param_string(kGood + "c = { value = 1, unit = \"N m\" }\n", "t", cfg);
  ASSERT_EQ(d.errors.size(), 1U);
  EXPECT_EQ(d.errors[0].line, 13U) << d.to_string();
}

TEST(ParamFile, WrongType) {
  expect_error(replace_line(kGood, 5, "enabled = 1"), 5, "enabled", "expected true or false");
  expect_error(replace_line(kGood, 1, "kp = 7.2"), 1, "kp", "expected { value");
  expect_error(replace_line(kGood, 1, "kp = { value = \"7.2\", unit = \"N m/rad\" }"), 1, "kp",
               "value must be a number");
  expect_error(replace_line(kGood, 6, "mode = 2"), 6, "mode", "expected one of");
  expect_error(replace_line(kGood, 6, "mode = \"viscous\""), 6, "mode", "is not one of: off, coulomb");
  const std::string head = kGood.substr(0, kGood.find("[friction"));
  expect_error(head + "friction = 3\n", 7, "friction", "expected a table");
}

TEST(ParamFile, ReportsSeveralErrors) {
  std::string t = replace_line(kGood, 1, "kp = { value = -1, unit = \"N m/rad\" }");
  t = replace_line(t, 8, "");
  t += "zzz = true\n";
  TestConfig cfg;
  const ParamLoadResult r = phalanx::sim::load_param_string(t, "t", cfg);
  ASSERT_EQ(r.errors.size(), 3U) << r.to_string();
  EXPECT_EQ(r.errors[0].key, "kp");
  EXPECT_EQ(r.errors[1].key, "friction.motor2.c");
  EXPECT_EQ(r.errors[2].key, "friction.motor3.zzz");
}

TEST(ParamFile, Json) {
  const nlohmann::json j = phalanx::sim::params_to_json(TestConfig{});
  EXPECT_EQ(j["friction"]["motor2"]["c"]["value"].get<double>(), 0.32);
  EXPECT_EQ(j["friction"]["motor2"]["b"]["value"].get<double>(), 0.39);  // float shown by its shortest text
  EXPECT_EQ(j["friction"]["motor2"]["b"]["unit"].get<std::string>(), "N m s/rad");
  EXPECT_EQ(j["enabled"].get<bool>(), true);
  EXPECT_EQ(j["mode"].get<std::string>(), "coulomb_viscous");
  EXPECT_FALSE(j["kp"].contains("help"));
  const nlohmann::json m = phalanx::sim::params_to_json(TestConfig{}, true);
  EXPECT_EQ(m["kp"]["max"].get<double>(), 1000.0);
  EXPECT_EQ(m["kp"]["help"].get<std::string>(), "proportional gain");
}

}  // namespace
