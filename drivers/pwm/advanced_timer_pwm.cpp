#include "drivers/pwm/advanced_timer_pwm.hpp"

namespace phalanx::drivers::pwm {

using namespace tim;

bool AdvancedTimerPwm::init(const PwmConfig& c) {
  timing_ = compute_pwm_timing(c.timer_clock_hz, c.pwm_hz, c.deadtime_ns);
  if (!timing_.ok) return false;
  arr_ = timing_.arr;
  max_duty_ = c.max_duty < 0.0f ? 0.0f : (c.max_duty > 1.0f ? 1.0f : c.max_duty);
  max_compare_ = arr_;

  regs_.CR1 = 0;   // counter stopped while configuring
  regs_.BDTR = 0;  // MOE off first (no-op after reset)
  regs_.PSC = timing_.psc;
  regs_.ARR = arr_;
  regs_.RCR = 0;

  const std::uint32_t pwm1 = ccmr::OCM_Pwm1 | ccmr::OCPE;
  const std::uint32_t pwm2 = ccmr::OCM_Pwm2 | ccmr::OCPE;
  regs_.CCMR1 = pwm1 | (pwm1 << ccmr::kCh2Shift);
  regs_.CCMR2 = pwm1 | (pwm2 << ccmr::kCh2Shift);  // CH3 = phase W, CH4 = ADC trigger

  const std::uint32_t half = arr_ / 2;
  regs_.CCR1 = half;
  regs_.CCR2 = half;
  regs_.CCR3 = half;
  regs_.CCR4 = arr_ - 1;

  ccer_pol_ = 0;
  ccer_all_ = 0;
  for (unsigned ch = 1; ch <= 3; ++ch) {
    std::uint32_t bits = ccer::CCE | ccer::CCNE;
    if (c.high_side_active_low) bits |= ccer::CCP;
    if (c.low_side_active_low) bits |= ccer::CCNP;
    ccer_all_ |= bits << ccer::shift(ch);
    ccer_pol_ |= (bits & (ccer::CCP | ccer::CCNP)) << ccer::shift(ch);
  }
  regs_.CCER = ccer_all_;

  // Idle (MOE = 0) levels: gate off, whatever the driver polarity.
  std::uint32_t cr2_val = 0;
  if (c.high_side_active_low) cr2_val |= cr2::OIS1 | cr2::OIS2 | cr2::OIS3;
  if (c.low_side_active_low) cr2_val |= cr2::OIS1N | cr2::OIS2N | cr2::OIS3N;
  if (c.adc_trigger) cr2_val |= cr2::MMS2_OC4REF;
  regs_.CR2 = cr2_val;

  std::uint32_t bdtr_val = (timing_.dtg & bdtr::DTG_Msk) | bdtr::OSSI | bdtr::OSSR;
  if (c.break_input) {
    bdtr_val |= bdtr::BKE | ((static_cast<std::uint32_t>(c.break_filter) & 0xFu) << bdtr::BKF_Pos);
    if (c.break_active_high) bdtr_val |= bdtr::BKP;
  }
  if (c.lock) bdtr_val |= 0x1u << 8;  // LOCK level 1
  bdtr_off_ = bdtr_val;
  regs_.BDTR = bdtr_off_;
  enabled_ = false;
  six_step_ = false;

  regs_.EGR = egr::UG;  // load PSC/ARR/CCR preloads
  regs_.SR = 0;
  regs_.CR1 = cr1::CMS_Center1 | cr1::ARPE | cr1::CEN;
  return true;
}

void AdvancedTimerPwm::apply_six_step(const SixStepPattern& p, float duty) {
  std::uint32_t ccer_val = ccer_pol_;
  std::array<std::uint32_t, 3> cmp{0, 0, 0};
  if (!p.valid) {
    // invalid hall code: all three phases floating (gates held off)
    for (unsigned ch = 1; ch <= 3; ++ch) ccer_val |= ccer::CCE << ccer::shift(ch);
  } else {
    for (unsigned i = 0; i < 3; ++i) {
      const unsigned ch = i + 1;
      switch (p.phase[i]) {
        case PhaseDrive::pwm_high:
          cmp[i] = to_compare(duty);
          ccer_val |= (ccer::CCE | ccer::CCNE) << ccer::shift(ch);  // synchronous rectification
          break;
        case PhaseDrive::low:
          cmp[i] = 0;  // PWM mode 1 with CCR = 0: OCx inactive, OCxN active -> low side on
          ccer_val |= (ccer::CCE | ccer::CCNE) << ccer::shift(ch);
          break;
        case PhaseDrive::floating:
          // CCR = 0 keeps OCxREF inactive; CCxE = 1, CCxNE = 0 with OSSR = 1
          // drives OCxN at its inactive level: both gates actively held off
          // (CCxE = CCxNE = 0 would release the pins to Hi-Z instead).
          cmp[i] = 0;
          ccer_val |= ccer::CCE << ccer::shift(ch);
          break;
      }
    }
  }
  regs_.CCR1 = cmp[0];
  regs_.CCR2 = cmp[1];
  regs_.CCR3 = cmp[2];
  regs_.CCER = ccer_val;
  six_step_ = true;
}

}  // namespace phalanx::drivers::pwm
