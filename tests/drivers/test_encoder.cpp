// Timer encoder and velocity estimator.
#include <gtest/gtest.h>

#include "drivers/encoder/timer_encoder.hpp"

using namespace phalanx::drivers::encoder;
using namespace phalanx::drivers::tim;

TEST(Encoder, InitSelectsEncoderModeX4) {
  TimRegisters r{};
  TimerEncoder e(r);
  EncoderConfig c{};
  c.input_filter = 3;
  e.init(c);
  EXPECT_EQ(r.SMCR, 3u);
  EXPECT_EQ(r.CCMR1, 0x3131u);  // CC1S = CC2S = 01 (TI), IC1F = IC2F = 3
  EXPECT_EQ(r.CCER, 0x11u);
  EXPECT_EQ(r.ARR, 0xFFFFu);
  EXPECT_EQ(r.CR1 & cr1::CEN, cr1::CEN);
}

TEST(Encoder, SixteenBitWrapExtendsPosition) {
  TimRegisters r{};
  TimerEncoder e(r);
  e.init(EncoderConfig{});
  r.CNT = 0xFFF0;  // -16
  EXPECT_EQ(e.update(), -16);
  r.CNT = 0x0010;  // +32 through the wrap
  EXPECT_EQ(e.update(), 16);
  for (int i = 0; i < 10; ++i) {  // many revolutions forward
    r.CNT = (r.CNT + 30000u) & 0xFFFFu;
    e.update();
  }
  EXPECT_EQ(e.position(), 16 + 300000);
}

TEST(Encoder, ThirtyTwoBitCounter) {
  TimRegisters r{};
  TimerEncoder e(r);
  EncoderConfig c{};
  c.counter_32bit = true;
  e.init(c);
  EXPECT_EQ(r.ARR, 0xFFFF'FFFFu);
  r.CNT = 0xFFFF'FFFEu;
  EXPECT_EQ(e.update(), -2);
}

TEST(Velocity, BackwardDifferenceWithoutFilter) {
  VelocityEstimator v({0.001f, 1.0f});
  EXPECT_FLOAT_EQ(v.update(5), 5000.0f);
  EXPECT_FLOAT_EQ(v.update(-2), -2000.0f);
}

TEST(Velocity, LowPassStepResponse) {
  const float alpha = lowpass_alpha(50.0f, 0.001f);  // wT = 0.314
  EXPECT_NEAR(alpha, 0.2391f, 1e-3f);
  VelocityEstimator v({0.001f, alpha});
  float out = 0.0f;
  for (int k = 0; k < 200; ++k) out = v.update(10);
  EXPECT_NEAR(out, 10000.0f, 1e-2f);
  v.reset();
  EXPECT_NEAR(v.update(10), alpha * 10000.0f, 1e-2f);
}

TEST(Velocity, EncoderFeedsEstimator) {
  TimRegisters r{};
  TimerEncoder e(r);
  EncoderConfig c{};
  c.velocity = {0.001f, 1.0f};
  e.init(c);
  r.CNT = 4;
  e.update();
  EXPECT_FLOAT_EQ(e.velocity(), 4000.0f);
}
