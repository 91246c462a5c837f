#pragma once
// Three complementary PWM pairs on one advanced timer (TIM1, TIM8 or TIM20
// of the STM32G474) for one BLDC motor.
//
//   channel 1/1N = phase U, 2/2N = V, 3/3N = W: PWM mode 1, preloaded
//   center-aligned mode 1, f_pwm = f_clk / (2 (PSC+1) ARR); 170 MHz, 20 kHz -> ARR 4250
//   dead time from BDTR.DTG (rounded up); 500 ns at 170 MHz = 85 ticks
//   channel 4 (internal, no pin): PWM mode 2 at CCR4 = ARR - 1, so OC4REF
//     rises at the counter peak (all low sides on: quietest instant) and
//     TRGO2 = OC4REF starts the ADC injected sequence there
//   safe state: BDTR.MOE = 0 with OSSI = 1: every output at its idle level
//     (OISx/OISxN = gate off), after a dead time; AOE = 0 so only software
//     turns outputs back on; an optional hardware break input (BKIN) clears
//     MOE without software
//   LOCK level 1 (optional) freezes DTG, BKE/BKP, AOE and OISx after init
//
// The board enables the timer clock and puts the six pins in their
// alternate function; the gate-driver enable pin (if any) is the board's.
// enable()/disable() write BDTR in one store (no read-modify-write), so a
// disable() from an interrupt cannot be undone by a half-finished enable().
#include <array>
#include <cstdint>

#include "drivers/pwm/pwm_math.hpp"
#include "drivers/pwm/pwm_output.hpp"
#include "drivers/pwm/tim_registers.hpp"

namespace phalanx::drivers::pwm {

struct PwmConfig {
  std::uint32_t timer_clock_hz = 170'000'000;  // APB2 timer clock
  std::uint32_t pwm_hz = 20'000;
  std::uint32_t deadtime_ns = 500;
  bool high_side_active_low = false;  // gate driver input polarity
  bool low_side_active_low = false;
  bool break_input = false;  // BKIN pin: hardware safe state
  bool break_active_high = false;
  std::uint8_t break_filter = 0;  // BDTR.BKF, 0..15
  bool adc_trigger = true;        // TRGO2 = OC4REF at the counter peak
  bool lock = true;               // BDTR.LOCK = 1 after configuration
  float max_duty = 0.97f;         // leaves the bootstrap capacitors time to recharge
};

class AdvancedTimerPwm final : public PwmOutput {
 public:
  explicit AdvancedTimerPwm(tim::TimRegisters& regs) : regs_(regs) {}
  AdvancedTimerPwm(const AdvancedTimerPwm&) = delete;
  AdvancedTimerPwm& operator=(const AdvancedTimerPwm&) = delete;
  ~AdvancedTimerPwm() = default;

  /// Configures and starts the counter with outputs off (MOE = 0) and all
  /// duties at 50 %. False if the frequency or dead time cannot be met.
  [[nodiscard]] bool init(const PwmConfig& config);

  void set_duty(float u, float v, float w) override {
    if (six_step_) restore_ccer();
    regs_.CCR1 = to_compare(u);
    regs_.CCR2 = to_compare(v);
    regs_.CCR3 = to_compare(w);
  }
  /// Raw compare values (0..period()).
  void set_compare(std::uint32_t u, std::uint32_t v, std::uint32_t w) {
    if (six_step_) restore_ccer();
    regs_.CCR1 = u > max_compare_ ? max_compare_ : u;
    regs_.CCR2 = v > max_compare_ ? max_compare_ : v;
    regs_.CCR3 = w > max_compare_ ? max_compare_ : w;
  }
  /// Sinusoidal / space-vector drive: voltage vector in units of the bus voltage.
  void set_voltage_alpha_beta(float alpha, float beta) {
    const auto d = svpwm_duties(alpha, beta);
    set_duty(d[0], d[1], d[2]);
  }
  /// Six-step drive: one phase PWM (complementary), one held low, one floating.
  /// An invalid pattern (hall code 0 or 7) floats all three phases.
  void apply_six_step(const SixStepPattern& pattern, float duty);

  void enable() override {
    regs_.SR = ~tim::sr::BIF;  // a break that happened while off is acknowledged here
    regs_.BDTR = bdtr_off_ | tim::bdtr::MOE;
    enabled_ = true;
  }
  void disable() override {
    regs_.BDTR = bdtr_off_;
    enabled_ = false;
  }
  /// False after a hardware break even if enable() was called.
  [[nodiscard]] bool enabled() const override { return enabled_ && (regs_.BDTR & tim::bdtr::MOE) != 0; }

  [[nodiscard]] std::uint32_t period() const { return arr_; }
  [[nodiscard]] const PwmTiming& timing() const { return timing_; }

 private:
  [[nodiscard]] std::uint32_t to_compare(float duty) const {
    const float d = duty < 0.0f ? 0.0f : (duty > max_duty_ ? max_duty_ : duty);
    return static_cast<std::uint32_t>(d * static_cast<float>(arr_) + 0.5f);
  }
  void restore_ccer() {
    regs_.CCER = ccer_all_;
    six_step_ = false;
  }

  tim::TimRegisters& regs_;
  PwmTiming timing_{};
  std::uint32_t arr_ = 0;
  std::uint32_t max_compare_ = 0;
  float max_duty_ = 0.97f;
  std::uint32_t bdtr_off_ = 0;  // BDTR with MOE = 0
  std::uint32_t ccer_all_ = 0;  // all three pairs enabled
  std::uint32_t ccer_pol_ = 0;  // polarity bits only
  bool enabled_ = false;
  bool six_step_ = false;
};

}  // namespace phalanx::drivers::pwm
