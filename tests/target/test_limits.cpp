// control/limits on target: saturate() in float and Q16.
#include "control/fixed/fixed.hpp"
#include "control/limits/saturation.hpp"
#include "tests/target/harness/ttest.hpp"

using phalanx::control::saturate;
using phalanx::fixed::Q16;

TEST(saturate_limits_and_flags_float) {
  volatile float x = 1.7F;
  const auto s = saturate(static_cast<float>(x), 1.0F);
  ASSERT_EQ(s.value, 1.0F);
  ASSERT_TRUE(s.saturated);
  const auto on_bound = saturate(1.0F, -1.0F, 1.0F);
  ASSERT_EQ(on_bound.value, 1.0F);
  ASSERT_FALSE(on_bound.saturated);
}

TEST(saturate_limits_and_flags_q16) {
  volatile std::int32_t raw = Q16(-3.5).raw();
  const auto s = saturate(Q16::from_raw(raw), Q16(-2.0), Q16(2.0));
  ASSERT_EQ(s.value.raw(), Q16(-2.0).raw());
  ASSERT_TRUE(s.saturated);
  const auto inside = saturate(Q16(0.25), Q16(1.0));
  ASSERT_EQ(inside.value.raw(), Q16(0.25).raw());
  ASSERT_FALSE(inside.saturated);
}
