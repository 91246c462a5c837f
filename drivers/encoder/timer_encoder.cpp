#include "drivers/encoder/timer_encoder.hpp"

namespace phalanx::drivers::encoder {

using namespace tim;

void TimerEncoder::init(const EncoderConfig& c) {
  wide_ = c.counter_32bit;
  regs_.CR1 = 0;
  regs_.SMCR = smcr::SMS_Encoder3;
  const std::uint32_t f = (static_cast<std::uint32_t>(c.input_filter) & 0xFu) << ccmr::ICF_Pos;
  regs_.CCMR1 = (ccmr::CCS_InputTI | f) | ((ccmr::CCS_InputTI | f) << ccmr::kCh2Shift);
  regs_.CCER = (c.invert ? ccer::CCP : 0u) | ccer::CCE | (ccer::CCE << ccer::shift(2));
  regs_.PSC = 0;
  regs_.ARR = wide_ ? 0xFFFF'FFFFu : 0xFFFFu;
  regs_.CNT = 0;
  regs_.EGR = egr::UG;
  regs_.SR = 0;
  regs_.CR1 = cr1::CEN;
  last_ = 0;
  position_ = 0;
  velocity_.configure(c.velocity);
  velocity_.reset();
}

}  // namespace phalanx::drivers::encoder
