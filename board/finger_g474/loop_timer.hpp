#pragma once
// TIM6 (basic timer) as the fixed-rate loop clock: 1 MHz tick (PSC = f/1 MHz - 1),
// update interrupt every ARR + 1 ticks. 1 kHz default, up to 10 kHz and more.
#include <cstdint>

#include "drivers/pwm/tim_registers.hpp"

namespace phalanx::board::g474 {

struct LoopTimerSetup {
  bool ok = false;
  std::uint32_t psc = 0;
  std::uint32_t arr = 0;
};

[[nodiscard]] constexpr LoopTimerSetup loop_timer_setup(std::uint32_t timer_clock_hz, std::uint32_t rate_hz) {
  LoopTimerSetup s{};
  if (rate_hz == 0 || timer_clock_hz % 1'000'000 != 0 || 1'000'000 % rate_hz != 0) return s;
  s.psc = timer_clock_hz / 1'000'000 - 1;
  s.arr = 1'000'000 / rate_hz - 1;
  s.ok = s.arr >= 1 && s.arr <= 0xFFFF;
  return s;
}
static_assert(loop_timer_setup(170'000'000, 1000).psc == 169 && loop_timer_setup(170'000'000, 1000).arr == 999);
static_assert(loop_timer_setup(170'000'000, 10'000).arr == 99);

inline bool start_loop_timer(drivers::tim::TimRegisters& t, std::uint32_t timer_clock_hz, std::uint32_t rate_hz) {
  const LoopTimerSetup s = loop_timer_setup(timer_clock_hz, rate_hz);
  if (!s.ok) return false;
  using namespace drivers::tim;
  t.CR1 = 0;
  t.PSC = s.psc;
  t.ARR = s.arr;
  t.EGR = egr::UG;
  t.SR = 0;
  t.DIER = dier::UIE;
  t.CR1 = cr1::ARPE | cr1::URS | cr1::CEN;  // URS: only overflow raises the interrupt
  return true;
}

}  // namespace phalanx::board::g474
