#pragma once
// Quadrature encoder on a general-purpose timer of the STM32G4 (TIM2/5:
// 32-bit counter; TIM3/4: 16-bit), encoder mode 3 (x4: both edges of TI1 and
// TI2), free running over the full counter range.
//
// update() is called once per sample (the 1 kHz sampling interrupt): it reads
// CNT, extends it to a 32-bit signed position by the wrap-around difference
// (valid while the shaft moves less than half the counter range per sample:
// 32 767 counts per ms for the 16-bit timers), and runs the velocity
// estimator (backward difference + first-order low-pass).
// The board enables the timer clock and puts the A/B pins in their AF.
#include <cstdint>

#include "drivers/encoder/velocity_estimator.hpp"
#include "drivers/pwm/tim_registers.hpp"

namespace phalanx::drivers::encoder {

struct EncoderConfig {
  bool counter_32bit = false;     // TIM2/TIM5
  bool invert = false;            // count the other way (CC1P)
  std::uint8_t input_filter = 3;  // ICxF, 0..15 (3: f_CK_INT, N = 8)
  VelocityConfig velocity{};
};

class TimerEncoder {
 public:
  explicit TimerEncoder(tim::TimRegisters& regs) : regs_(regs) {}
  TimerEncoder(const TimerEncoder&) = delete;
  TimerEncoder& operator=(const TimerEncoder&) = delete;

  void init(const EncoderConfig& config);

  /// Sample: returns the position in counts.
  std::int32_t update() {
    const std::uint32_t cnt = regs_.CNT;
    std::int32_t delta = 0;
    if (wide_) {
      delta = static_cast<std::int32_t>(cnt - last_);  // two's complement wrap (C++20)
    } else {
      delta = static_cast<std::int16_t>(static_cast<std::uint16_t>((cnt - last_) & 0xFFFFu));
    }
    last_ = cnt;
    position_ = static_cast<std::int32_t>(static_cast<std::uint32_t>(position_) + static_cast<std::uint32_t>(delta));
    velocity_.update(delta);
    return position_;
  }
  [[nodiscard]] std::int32_t position() const { return position_; }
  [[nodiscard]] float velocity() const { return velocity_.velocity(); }  // counts/s
  /// Sets the current position (e.g. after homing) without a velocity jump.
  void set_position(std::int32_t p) { position_ = p; }
  void configure_velocity(const VelocityConfig& c) { velocity_.configure(c); }

 private:
  tim::TimRegisters& regs_;
  VelocityEstimator velocity_{};
  std::uint32_t last_ = 0;
  std::int32_t position_ = 0;
  bool wide_ = false;
};

}  // namespace phalanx::drivers::encoder
