// Injected ADC: sequence register, result polling, temperature conversion.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "drivers/adc/injected_adc.hpp"

using namespace phalanx::drivers::adc;

TEST(Adc, JsqrForTorqueAndTemperature) {
  InjectedAdcConfig c{};
  c.count = 4;
  c.channels = {{{11, SampleTime::c47_5},
                 {12, SampleTime::c47_5},
                 {15, SampleTime::c47_5},
                 {kChannelTemperature, SampleTime::c247_5}}};
  c.trigger = jext::TIM1_TRGO2;
  const std::uint32_t v = InjectedAdc::jsqr_value(c);
  EXPECT_EQ(v & 0x3u, 3u);          // JL = 4 - 1
  EXPECT_EQ((v >> 2) & 0x1Fu, 8u);  // JEXTSEL = TIM1_TRGO2
  EXPECT_EQ((v >> 7) & 0x3u, 1u);   // rising edge
  EXPECT_EQ((v >> 9) & 0x1Fu, 11u);
  EXPECT_EQ((v >> 15) & 0x1Fu, 12u);
  EXPECT_EQ((v >> 21) & 0x1Fu, 15u);
  EXPECT_EQ((v >> 27) & 0x1Fu, 16u);
}

TEST(Adc, InitCalibratesEnablesAndArms) {
  AdcRegisters r{};
  r.CR = cr::DEEPPWD;  // reset state
  std::atomic<bool> stop{false};
  std::atomic<bool> running{false};
  std::thread hw([&] {  // minimal hardware model: calibration ends, ADC becomes ready
    running = true;
    while (!stop) {
      const std::uint32_t c = r.CR;
      if ((c & cr::ADCAL) != 0) r.CR = c & ~cr::ADCAL;
      if ((c & cr::ADEN) != 0) r.ISR = r.ISR | isr::ADRDY;
    }
  });
  InjectedAdcConfig c{};
  c.count = 2;
  c.channels[0] = {3, SampleTime::c24_5};
  c.channels[1] = {16, SampleTime::c640_5};
  c.timeout_loops = 500'000'000;  // the model thread may be scheduled late
  while (!running) std::this_thread::yield();
  const AdcInitResult res = InjectedAdc(r).init(c);
  stop = true;
  hw.join();
  ASSERT_EQ(res, AdcInitResult::ok);
  EXPECT_EQ(r.CR & cr::DEEPPWD, 0u);
  EXPECT_NE(r.CR & cr::ADVREGEN, 0u);
  // ADEN was seen by the model (ADRDY came up); the later JADSTART write
  // masks the read-set bits (writing 0 to them is a no-op on the chip).
  EXPECT_NE(r.CR & cr::JADSTART, 0u);
  EXPECT_EQ((r.SMPR1 >> 9) & 7u, 3u);   // channel 3
  EXPECT_EQ((r.SMPR2 >> 18) & 7u, 7u);  // channel 16
  EXPECT_EQ(r.JSQR, InjectedAdc::jsqr_value(c));
}

TEST(Adc, BadConfigRefused) {
  AdcRegisters r{};
  InjectedAdcConfig c{};
  c.count = 5;
  EXPECT_EQ(InjectedAdc(r).init(c), AdcInitResult::bad_config);
  c.count = 1;
  c.channels[0].channel = 19;
  EXPECT_EQ(InjectedAdc(r).init(c), AdcInitResult::bad_config);
}

TEST(Adc, CalibrationTimeoutReported) {
  AdcRegisters r{};  // nothing clears ADCAL
  InjectedAdcConfig c{};
  c.timeout_loops = 100;
  c.regulator_wait_loops = 1;
  EXPECT_EQ(InjectedAdc(r).init(c), AdcInitResult::calibration_timeout);
}

TEST(Adc, PollReadsSequenceOnJeos) {
  AdcRegisters r{};
  InjectedAdc adc(r);
  InjectedAdcConfig c{};
  c.count = 3;
  c.timeout_loops = 1;
  (void)adc.init(c);  // times out in calibration; count is set
  EXPECT_FALSE(adc.poll());
  r.JDR[0] = 100;
  r.JDR[1] = 200;
  r.JDR[2] = 4095;
  r.ISR = isr::JEOS;
  ASSERT_TRUE(adc.poll());
  EXPECT_EQ(adc.latest(0), 100u);
  EXPECT_EQ(adc.latest(2), 4095u);
  EXPECT_EQ(adc.results().size(), 3u);
  EXPECT_EQ(adc.sequences(), 1u);
}

TEST(Adc, TemperatureFromCalibration) {
  TemperatureCalibration cal{};
  cal.ts_cal1 = 1000;
  cal.ts_cal2 = 1400;
  EXPECT_FLOAT_EQ(temperature_c(1000, 3000.0f, cal), 30.0f);
  EXPECT_FLOAT_EQ(temperature_c(1400, 3000.0f, cal), 130.0f);
  EXPECT_NEAR(temperature_c(1100, 3000.0f, cal), 55.0f, 1e-4f);
  // Same raw at VDDA 3.3 V is a higher voltage: 1000 * 1.1 = 1100 -> 55 degC
  EXPECT_NEAR(temperature_c(1000, 3300.0f, cal), 55.0f, 1e-3f);
}

TEST(Adc, CommonClockAndSensorPaths) {
  AdcCommonRegisters cm{};
  configure_common(cm, true, false);
  EXPECT_EQ(cm.CCR, ccr::CKMODE_HclkDiv4 | ccr::VSENSESEL);
}
