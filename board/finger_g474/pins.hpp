#pragma once
// Pin map of the finger board.
//
// ASSUMPTION: no schematic exists yet. The assignment below uses pins that
// carry the wanted alternate function on the STM32G474 (datasheet DS12288,
// table "Alternate function"), chosen to avoid conflicts in an LQFP100
// package; verify every line against the schematic and the datasheet before
// powering a real board (the TIM20 pins in particular).
#include <array>
#include <cstdint>

namespace phalanx::board::g474 {

enum Port : std::uint8_t { A = 0, B, C, D, E, F, G };
enum class PinMode : std::uint8_t { input = 0, output = 1, alternate = 2, analog = 3 };

struct Pin {
  Port port;
  std::uint8_t pin;
  PinMode mode;
  std::uint8_t af;  // alternate function number (mode == alternate)
};

inline constexpr std::array<Pin, 6> kMotor0Pwm{{// TIM1 CH1/2/3, CH1N/2N/3N
                                                {A, 8, PinMode::alternate, 6},
                                                {A, 9, PinMode::alternate, 6},
                                                {A, 10, PinMode::alternate, 6},
                                                {B, 13, PinMode::alternate, 6},
                                                {B, 14, PinMode::alternate, 6},
                                                {B, 15, PinMode::alternate, 4}}};
inline constexpr std::array<Pin, 6> kMotor1Pwm{{// TIM8
                                                {C, 6, PinMode::alternate, 4},
                                                {C, 7, PinMode::alternate, 4},
                                                {C, 8, PinMode::alternate, 4},
                                                {C, 10, PinMode::alternate, 4},
                                                {C, 11, PinMode::alternate, 4},
                                                {C, 12, PinMode::alternate, 4}}};
inline constexpr std::array<Pin, 6> kMotor2Pwm{{// TIM20 (verify)
                                                {E, 2, PinMode::alternate, 6},
                                                {E, 3, PinMode::alternate, 6},
                                                {F, 2, PinMode::alternate, 2},
                                                {E, 4, PinMode::alternate, 6},
                                                {E, 5, PinMode::alternate, 6},
                                                {E, 6, PinMode::alternate, 6}}};
inline constexpr std::array<Pin, 6> kEncoders{{// TIM2 CH1/CH2, TIM3 CH1/CH2, TIM4 CH1/CH2
                                               {A, 15, PinMode::alternate, 1},
                                               {B, 3, PinMode::alternate, 1},
                                               {A, 6, PinMode::alternate, 2},
                                               {A, 7, PinMode::alternate, 2},
                                               {B, 6, PinMode::alternate, 2},
                                               {B, 7, PinMode::alternate, 2}}};
inline constexpr std::array<Pin, 2> kCan{{// FDCAN1 RX, TX
                                          {A, 11, PinMode::alternate, 9},
                                          {A, 12, PinMode::alternate, 9}}};
inline constexpr std::array<Pin, 3> kTorqueSensors{{// ADC1_IN11, ADC1_IN12, ADC1_IN15
                                                    {B, 12, PinMode::analog, 0},
                                                    {B, 1, PinMode::analog, 0},
                                                    {B, 0, PinMode::analog, 0}}};
inline constexpr std::array<std::uint8_t, 3> kTorqueChannels{11, 12, 15};

/// Configures one pin (speed: very high for PWM/CAN; push-pull, no pull).
void configure_pin(const Pin& p);
template <std::size_t N>
void configure_pins(const std::array<Pin, N>& pins) {
  for (const Pin& p : pins) configure_pin(p);
}

}  // namespace phalanx::board::g474
