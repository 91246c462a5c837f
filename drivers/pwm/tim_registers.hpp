#pragma once
// STM32G4 timer register block (RM0440 rev 8: 28.6 TIM1/TIM8/TIM20 advanced,
// 29.5 TIM2/3/4/5 general purpose, 31.4 TIM6/7 basic). The general-purpose
// and basic timers use a subset of the advanced layout at the same offsets,
// so one overlay serves all of them (fields a timer lacks read as zero).
// Shared by drivers/pwm, drivers/encoder and the board's loop timer.
#include <cstddef>
#include <cstdint>

namespace phalanx::drivers::tim {

struct TimRegisters {
  volatile std::uint32_t CR1;    // 0x00
  volatile std::uint32_t CR2;    // 0x04
  volatile std::uint32_t SMCR;   // 0x08
  volatile std::uint32_t DIER;   // 0x0C
  volatile std::uint32_t SR;     // 0x10 (write 0 to clear)
  volatile std::uint32_t EGR;    // 0x14
  volatile std::uint32_t CCMR1;  // 0x18
  volatile std::uint32_t CCMR2;  // 0x1C
  volatile std::uint32_t CCER;   // 0x20
  volatile std::uint32_t CNT;    // 0x24
  volatile std::uint32_t PSC;    // 0x28
  volatile std::uint32_t ARR;    // 0x2C
  volatile std::uint32_t RCR;    // 0x30
  volatile std::uint32_t CCR1;   // 0x34
  volatile std::uint32_t CCR2;   // 0x38
  volatile std::uint32_t CCR3;   // 0x3C
  volatile std::uint32_t CCR4;   // 0x40
  volatile std::uint32_t BDTR;   // 0x44
  volatile std::uint32_t CCR5;   // 0x48
  volatile std::uint32_t CCR6;   // 0x4C
  volatile std::uint32_t CCMR3;  // 0x50
  volatile std::uint32_t DTR2;   // 0x54
  volatile std::uint32_t ECR;    // 0x58
  volatile std::uint32_t TISEL;  // 0x5C
  volatile std::uint32_t AF1;    // 0x60
  volatile std::uint32_t AF2;    // 0x64
};
static_assert(offsetof(TimRegisters, CCER) == 0x20);
static_assert(offsetof(TimRegisters, ARR) == 0x2C);
static_assert(offsetof(TimRegisters, CCR1) == 0x34);
static_assert(offsetof(TimRegisters, BDTR) == 0x44);
static_assert(offsetof(TimRegisters, AF2) == 0x64);

inline constexpr std::uintptr_t kTim1Base = 0x4001'2C00u;
inline constexpr std::uintptr_t kTim8Base = 0x4001'3400u;
inline constexpr std::uintptr_t kTim20Base = 0x4001'5000u;
inline constexpr std::uintptr_t kTim2Base = 0x4000'0000u;  // 32-bit counter
inline constexpr std::uintptr_t kTim3Base = 0x4000'0400u;
inline constexpr std::uintptr_t kTim4Base = 0x4000'0800u;
inline constexpr std::uintptr_t kTim5Base = 0x4000'0C00u;  // 32-bit counter
inline constexpr std::uintptr_t kTim6Base = 0x4000'1000u;

namespace cr1 {
inline constexpr std::uint32_t CEN = 1u << 0;
inline constexpr std::uint32_t UDIS = 1u << 1;
inline constexpr std::uint32_t URS = 1u << 2;
inline constexpr std::uint32_t DIR = 1u << 4;
inline constexpr unsigned CMS_Pos = 5;
inline constexpr std::uint32_t CMS_Msk = 0x3u << CMS_Pos;
inline constexpr std::uint32_t CMS_Center1 = 0x1u << CMS_Pos;  // OC flags set while counting down
inline constexpr std::uint32_t ARPE = 1u << 7;
}  // namespace cr1

namespace cr2 {
inline constexpr unsigned MMS_Pos = 4;  // MMS[2:0]; MMS[3] is bit 25
inline constexpr std::uint32_t MMS_Msk = (0x7u << MMS_Pos) | (1u << 25);
inline constexpr std::uint32_t MMS_Update = 0x2u << MMS_Pos;
inline constexpr std::uint32_t OIS1 = 1u << 8;
inline constexpr std::uint32_t OIS1N = 1u << 9;
inline constexpr std::uint32_t OIS2 = 1u << 10;
inline constexpr std::uint32_t OIS2N = 1u << 11;
inline constexpr std::uint32_t OIS3 = 1u << 12;
inline constexpr std::uint32_t OIS3N = 1u << 13;
inline constexpr unsigned MMS2_Pos = 20;  // TRGO2 source (advanced timers)
inline constexpr std::uint32_t MMS2_Msk = 0xFu << MMS2_Pos;
inline constexpr std::uint32_t MMS2_OC4REF = 0x7u << MMS2_Pos;
}  // namespace cr2

namespace smcr {
inline constexpr std::uint32_t SMS_Msk = 0x7u | (1u << 16);
inline constexpr std::uint32_t SMS_Encoder3 = 0x3u;  // count on TI1 and TI2 edges (x4)
}  // namespace smcr

namespace dier {
inline constexpr std::uint32_t UIE = 1u << 0;
inline constexpr std::uint32_t BIE = 1u << 7;
}  // namespace dier

namespace sr {
inline constexpr std::uint32_t UIF = 1u << 0;
inline constexpr std::uint32_t BIF = 1u << 7;
}  // namespace sr

namespace egr {
inline constexpr std::uint32_t UG = 1u << 0;
inline constexpr std::uint32_t COMG = 1u << 5;
inline constexpr std::uint32_t BG = 1u << 7;
}  // namespace egr

namespace ccmr {  // per channel pair: channel 1/3 in bits 0..7, 2/4 in bits 8..15, OCxM[3] in bit 16/24
inline constexpr unsigned kCh2Shift = 8;
inline constexpr std::uint32_t CCS_Msk = 0x3u;
inline constexpr std::uint32_t CCS_InputTI = 0x1u;  // input, ICx mapped on TIx
inline constexpr std::uint32_t OCPE = 1u << 3;      // output compare preload
inline constexpr unsigned OCM_Pos = 4;
inline constexpr std::uint32_t OCM_Msk = (0x7u << OCM_Pos) | (1u << 16);
inline constexpr std::uint32_t OCM_ForceInactive = 0x4u << OCM_Pos;
inline constexpr std::uint32_t OCM_Pwm1 = 0x6u << OCM_Pos;  // active while CNT < CCR
inline constexpr std::uint32_t OCM_Pwm2 = 0x7u << OCM_Pos;  // active while CNT >= CCR
inline constexpr unsigned ICF_Pos = 4;                      // input filter (input mode)
inline constexpr std::uint32_t ICF_Msk = 0xFu << ICF_Pos;
}  // namespace ccmr

namespace ccer {  // channel n (1..4) at bit 4*(n-1)
inline constexpr std::uint32_t CCE = 1u << 0;
inline constexpr std::uint32_t CCP = 1u << 1;
inline constexpr std::uint32_t CCNE = 1u << 2;
inline constexpr std::uint32_t CCNP = 1u << 3;
[[nodiscard]] constexpr unsigned shift(unsigned channel) { return 4u * (channel - 1u); }
}  // namespace ccer

namespace bdtr {
inline constexpr std::uint32_t DTG_Msk = 0xFFu;
inline constexpr std::uint32_t LOCK_Msk = 0x3u << 8;
inline constexpr std::uint32_t OSSI = 1u << 10;  // off-state (MOE = 0): drive idle levels
inline constexpr std::uint32_t OSSR = 1u << 11;  // off-state (MOE = 1, CCxE = 0)
inline constexpr std::uint32_t BKE = 1u << 12;   // break input enable
inline constexpr std::uint32_t BKP = 1u << 13;   // break polarity: 1 = active high
inline constexpr std::uint32_t AOE = 1u << 14;   // automatic output enable (kept 0: latched)
inline constexpr std::uint32_t MOE = 1u << 15;   // main output enable
inline constexpr unsigned BKF_Pos = 16;          // break filter
inline constexpr std::uint32_t BKF_Msk = 0xFu << BKF_Pos;
}  // namespace bdtr

}  // namespace phalanx::drivers::tim
