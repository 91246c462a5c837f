#include <gtest/gtest.h>

#include "control/fixed/fixed.hpp"

using phalanx::fixed::Q16;

TEST(Fixed, SmokeArithmetic) {
  EXPECT_DOUBLE_EQ((Q16(1.5) * Q16(2.0)).to_double(), 3.0);
  EXPECT_EQ((Q16::max() + Q16(1)).raw(), Q16::max().raw());
}
