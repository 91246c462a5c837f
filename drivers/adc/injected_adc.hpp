#pragma once
// ADC1 / ADC2 of the STM32G4 in injected mode: up to four channels converted
// as one sequence on every trigger from a PWM timer (TRGOx/TRGO2), results
// left in JDR1..4 and read by polling JEOS (no DMA needed for four values).
//
// Finger board use: ADC1 samples the three joint torque sensors and the die
// temperature, triggered by TIM1 TRGO2 at the PWM counter peak; the 1 kHz
// sampling interrupt reads the latest completed sequence (latest()/poll()).
//
// Start-up (RM0440 21.4.6-21.4.9): leave deep power-down, enable the
// regulator and wait t_ADCVREG_STUP (20 us), calibrate single-ended, enable
// and wait ADRDY, program the sequence and arm JADSTART.
// The board selects the clock (ADC12 common CCR.CKMODE = HCLK/4) and the
// temperature sensor path (CCR.VSENSESEL) through configure_common().
#include <array>
#include <cstdint>
#include <span>

#include "drivers/adc/adc_registers.hpp"

namespace phalanx::drivers::adc {

struct AdcChannel {
  std::uint8_t channel = 1;  // ADCx_INn, 1..18
  SampleTime sample_time = SampleTime::c47_5;
};

struct InjectedAdcConfig {
  std::array<AdcChannel, 4> channels{};
  std::uint8_t count = 1;  // 1..4
  std::uint8_t trigger = jext::TIM1_TRGO2;
  bool software_trigger = false;                  // JEXTEN = 00: start each sequence with start()
  std::uint32_t regulator_wait_loops = 20 * 170;  // >= 20 us at 170 MHz (one loop >= 1 cycle)
  std::uint32_t timeout_loops = 1'000'000;
};

enum class AdcInitResult : std::uint8_t { ok = 0, bad_config, calibration_timeout, ready_timeout };

/// Common (ADC1/2 pair) settings: clock HCLK/4, temperature sensor and VREFINT paths on.
void configure_common(AdcCommonRegisters& common, bool temperature_sensor, bool vrefint);

class InjectedAdc {
 public:
  explicit InjectedAdc(AdcRegisters& regs) : regs_(regs) {}
  InjectedAdc(const InjectedAdc&) = delete;
  InjectedAdc& operator=(const InjectedAdc&) = delete;

  [[nodiscard]] AdcInitResult init(const InjectedAdcConfig& config);

  /// Software start of one injected sequence (also re-arms the hardware trigger).
  void start() { regs_.CR = (regs_.CR & ~kCrW1S) | cr::JADSTART; }

  /// If a sequence completed since the last call, copies it to `latest` and
  /// returns true.
  [[nodiscard]] bool poll() {
    if ((regs_.ISR & isr::JEOS) == 0) return false;
    regs_.ISR = isr::JEOS | isr::JEOC;  // write 1 to clear
    for (std::uint8_t i = 0; i < count_; ++i) latest_[i] = static_cast<std::uint16_t>(regs_.JDR[i] & 0xFFFFu);
    ++sequences_;
    return true;
  }
  [[nodiscard]] std::uint16_t latest(std::size_t rank) const { return rank < 4 ? latest_[rank] : 0; }
  [[nodiscard]] std::span<const std::uint16_t> results() const { return {latest_.data(), count_}; }
  [[nodiscard]] std::uint32_t sequences() const { return sequences_; }

  /// JSQR value for a configuration (exposed for tests).
  [[nodiscard]] static std::uint32_t jsqr_value(const InjectedAdcConfig& c);

 private:
  // CR bits that software sets to request an action (writing 0 is a no-op,
  // but writing 1 back by RMW would re-trigger them): masked out of RMW.
  static constexpr std::uint32_t kCrW1S =
      cr::ADEN | cr::ADDIS | cr::ADSTART | cr::JADSTART | cr::ADSTP | cr::JADSTP | cr::ADCAL;

  AdcRegisters& regs_;
  std::array<std::uint16_t, 4> latest_{};
  std::uint8_t count_ = 0;
  std::uint32_t sequences_ = 0;
};

/// Die temperature from the factory calibration (RM0440 21.4.31; the
/// calibration words TS_CAL1/TS_CAL2 at 0x1FFF'75A8 / 0x1FFF'75CA, taken at
/// 30 / 130 degC with VREF+ = 3.0 V per the G474 datasheet). `vdda_mv` is the
/// actual reference voltage. All values parameters, nothing read here.
struct TemperatureCalibration {
  std::uint16_t ts_cal1 = 1034;  // typical; read from 0x1FFF'75A8 on the target
  std::uint16_t ts_cal2 = 1380;  // typical; read from 0x1FFF'75CA
  float cal1_temp_c = 30.0f;
  float cal2_temp_c = 130.0f;
  float cal_vdda_mv = 3000.0f;
};
inline constexpr std::uintptr_t kTsCal1Address = 0x1FFF'75A8u;
inline constexpr std::uintptr_t kTsCal2Address = 0x1FFF'75CAu;
inline constexpr std::uintptr_t kVrefintCalAddress = 0x1FFF'75AAu;

[[nodiscard]] constexpr float temperature_c(std::uint16_t raw, float vdda_mv, const TemperatureCalibration& cal) {
  const float scaled = static_cast<float>(raw) * vdda_mv / cal.cal_vdda_mv;  // raw as if at VDDA = cal voltage
  const float slope =
      (cal.cal2_temp_c - cal.cal1_temp_c) / (static_cast<float>(cal.ts_cal2) - static_cast<float>(cal.ts_cal1));
  return cal.cal1_temp_c + (scaled - static_cast<float>(cal.ts_cal1)) * slope;
}

}  // namespace phalanx::drivers::adc
