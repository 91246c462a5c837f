// The host's Q16 check before a parameter write (host_tools/params/
// param_q16_check.hpp): beyond the controller's derived constants it refuses
// what the finger's Q16 build would refuse at apply time, by name: the
// admittance's per-joint filter (a stiffness too soft for its damping) and
// the reference rate limiter's reach per period (velocity_max at the loop
// rate). The defaults pass.
#include <gtest/gtest.h>

#include <string>

#include "host_tools/params/param_q16_check.hpp"

namespace phalanx::host {
namespace {

ParamSetFile thumb() {
  ParamSetFile f;
  f.finger = "thumb";
  f.source = "thumb.toml";
  return f;
}

TEST(ParamQ16Check, TheDefaultsFit) { EXPECT_FALSE(check_fixed_point(thumb()).has_value()); }

TEST(ParamQ16Check, AnAdmittanceTooSoftForItsDampingIsRefusedByName) {
  ParamSetFile f = thumb();
  // k / damping = 0.15 / 0.7 = 0.21 rad/s: a filter coefficient of 2.1e-4
  // (14 raw steps), not within 2 % in Q16. The float build would take it.
  f.params.controller.admittance.stiffness_abd = 0.15F;
  const std::string text = "[meta]\nschema = 5\n[controller.admittance]\nstiffness_abd = 0.15\n";
  const auto e = check_fixed_point(f, text);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->key, "controller.admittance.stiffness_abd");
  EXPECT_EQ(e->line, 4U);
  EXPECT_NE(e->reason.find("Q16"), std::string::npos) << e->reason;
  // With less damping the same stiffness fits (0.75 rad/s, 49 raw steps).
  f.params.controller.admittance.damping = 0.2F;
  EXPECT_FALSE(check_fixed_point(f).has_value());
}

TEST(ParamQ16Check, AVelocityLimitTooFineForTheLoopRateIsRefusedByName) {
  ParamSetFile f = thumb();
  f.params.loop.rate_hz = 10000.0F;
  f.params.controller.sample_period = 1.0e-4F;
  EXPECT_FALSE(check_fixed_point(f).has_value());  // 6.3 rad/s: 41 raw steps per period
  f.params.controller.limits.velocity_max = 1.0F;  // 6.6 raw steps
  const auto e = check_fixed_point(f);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->key, "controller.limits.velocity_max");
}

}  // namespace
}  // namespace phalanx::host
