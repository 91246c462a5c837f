#pragma once
// Register map of the parts of QEMU's MPS2 (AN385 / AN386) that the emulated
// boards use: the Cortex-M system control space and the CMSDK APB dual timer.
// Addresses from the ARMv7-M ARM (SCS) and QEMU's hw/arm/mps2.c / the CMSDK
// TRM (peripherals). Both FPGA images share this map.
#include <cstdint>

namespace phalanx::board::mps2 {

inline volatile std::uint32_t& reg(std::uintptr_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(addr); }

/// The FPGA system clock: CPU clock, SysTick processor clock, APB timers.
inline constexpr std::uint32_t kSysClkHz = 25'000'000;

// --- System control block ---------------------------------------------
inline constexpr std::uintptr_t kScbIcsr = 0xE000'ED04;    // interrupt control and state
inline constexpr std::uint32_t kIcsrPendStSet = 1U << 26;  // set SysTick pending
inline constexpr std::uint32_t kIcsrPendSvSet = 1U << 28;  // set PendSV pending
inline constexpr std::uintptr_t kScbShpr3 = 0xE000'ED20;   // SysTick / PendSV priority
inline constexpr std::uintptr_t kScbShcsr = 0xE000'ED24;   // fault handler enables
inline constexpr std::uintptr_t kScbCfsr = 0xE000'ED28;    // configurable fault status
inline constexpr std::uintptr_t kScbHfsr = 0xE000'ED2C;    // hard fault status
inline constexpr std::uintptr_t kScbMmfar = 0xE000'ED34;
inline constexpr std::uintptr_t kScbBfar = 0xE000'ED38;
inline constexpr std::uintptr_t kScbCcr = 0xE000'ED14;
inline constexpr std::uintptr_t kScbCpacr = 0xE000'ED88;  // coprocessor (FPU) access
inline constexpr std::uint32_t kCcrDiv0Trp = 1U << 4;
inline constexpr std::uint32_t kShcsrFaultEnables = (1U << 16) | (1U << 17) | (1U << 18);  // MemManage, Bus, Usage

// --- SysTick -------------------------------------------------------------
inline constexpr std::uintptr_t kSysTickCsr = 0xE000'E010;
inline constexpr std::uintptr_t kSysTickRvr = 0xE000'E014;
inline constexpr std::uintptr_t kSysTickCvr = 0xE000'E018;
inline constexpr std::uint32_t kSysTickEnable = 1U << 0;
inline constexpr std::uint32_t kSysTickTickInt = 1U << 1;
inline constexpr std::uint32_t kSysTickClkSourceCpu = 1U << 2;  // processor clock, not the reference clock

// --- CMSDK APB dual timer (timer 1 at +0x00, timer 2 at +0x20) ----------
inline constexpr std::uintptr_t kDualTimer = 0x4000'2000;
inline constexpr std::uintptr_t kDualTimer1Load = kDualTimer + 0x00;
inline constexpr std::uintptr_t kDualTimer1Value = kDualTimer + 0x04;
inline constexpr std::uintptr_t kDualTimer1Control = kDualTimer + 0x08;
inline constexpr std::uint32_t kTimerCtrlSize32 = 1U << 1;  // 32-bit counter (else 16)
inline constexpr std::uint32_t kTimerCtrlEnable = 1U << 7;  // free-running mode when bit 6 is clear

}  // namespace phalanx::board::mps2
