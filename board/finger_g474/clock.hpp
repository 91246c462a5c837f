#pragma once
// Clock tree of the finger board (RM0440 chapter 7):
//
//   HSE 8 MHz crystal (parameter) --/M=2--> 4 MHz --xN=85--> VCO 340 MHz
//     --/R=2--> PLLR 170 MHz = SYSCLK = HCLK = PCLK1 = PCLK2
//     --/Q=4--> PLLQ  85 MHz (enabled, available as an FDCAN kernel clock)
//   FDCAN kernel = PCLK1 170 MHz (CCIPR.FDCANSEL = 10)
//   timers: APB prescalers 1 -> TIM clocks 170 MHz
//   ADC12: synchronous HCLK/4 = 42.5 MHz (ADC common CCR.CKMODE = 11)
//   IWDG: LSI 32 kHz
// Limits: VCO input 2.66..16 MHz, VCO 96..344 MHz, PLLR <= 170 MHz.
// Fallback: if the HSE does not start within the timeout, HSI16 /4 x85 /2
// gives the same 170 MHz (1 % HSI accuracy: fine for CAN at 1 Mbit/s only
// on a short bus; the application gets told via ClockStatus).
//
// 170 MHz needs range 1 boost mode (PWR_CR5.R1MODE = 0) and 4 flash wait
// states (RM0440 table 9: 136 < HCLK <= 170 MHz in boost -> LATENCY 4).
// When switching to > 80 MHz the AHB prescaler is first set to /2 for at
// least 1 us (RM0440 7.2.7), then back to /1.
#include <cstdint>

namespace phalanx::board::g474 {

struct ClockConfig {
  std::uint32_t hse_hz = 8'000'000;
  bool hse_bypass = false;   // external clock instead of a crystal
  std::uint32_t pll_m = 2;   // divider 1..16
  std::uint32_t pll_n = 85;  // multiplier 8..127
  std::uint32_t pll_r = 2;   // 2, 4, 6, 8
  std::uint32_t pll_q = 4;   // 2, 4, 6, 8
  std::uint32_t hse_timeout_loops = 200'000;
  // HSI16 fallback PLL (4 MHz at the VCO input too).
  std::uint32_t hsi_pll_m = 4;
};

[[nodiscard]] constexpr std::uint32_t pll_output_hz(std::uint32_t in_hz, std::uint32_t m, std::uint32_t n,
                                                    std::uint32_t div) {
  return in_hz / m * n / div;
}
[[nodiscard]] constexpr bool pll_valid(std::uint32_t in_hz, std::uint32_t m, std::uint32_t n, std::uint32_t r) {
  const std::uint32_t vin = in_hz / m;
  const std::uint32_t vco = vin * n;
  return m >= 1 && m <= 16 && n >= 8 && n <= 127 && vin >= 2'660'000 && vin <= 16'000'000 && vco >= 96'000'000 &&
         vco <= 344'000'000 && (r == 2 || r == 4 || r == 6 || r == 8) && vco / r <= 170'000'000;
}
/// Flash wait states in range 1 boost mode (RM0440 table 9).
[[nodiscard]] constexpr std::uint32_t flash_latency_boost(std::uint32_t hclk_hz) {
  return hclk_hz <= 34'000'000    ? 0
         : hclk_hz <= 68'000'000  ? 1
         : hclk_hz <= 102'000'000 ? 2
         : hclk_hz <= 136'000'000 ? 3
                                  : 4;
}

inline constexpr ClockConfig kDefaultClock{};
inline constexpr std::uint32_t kSysclkHz =
    pll_output_hz(kDefaultClock.hse_hz, kDefaultClock.pll_m, kDefaultClock.pll_n, kDefaultClock.pll_r);
static_assert(kSysclkHz == 170'000'000);
static_assert(pll_valid(kDefaultClock.hse_hz, kDefaultClock.pll_m, kDefaultClock.pll_n, kDefaultClock.pll_r));
static_assert(pll_valid(16'000'000, kDefaultClock.hsi_pll_m, kDefaultClock.pll_n, kDefaultClock.pll_r));
static_assert(flash_latency_boost(kSysclkHz) == 4);
inline constexpr std::uint32_t kPclk1Hz = kSysclkHz;
inline constexpr std::uint32_t kTimerClockHz = kSysclkHz;

enum class ClockStatus : std::uint8_t { hse_pll = 0, hsi_pll_fallback, failed };

/// Brings the chip from reset (HSI16, range 1 normal, 0 WS) to 170 MHz.
ClockStatus init_clocks(const ClockConfig& config = kDefaultClock);

}  // namespace phalanx::board::g474
