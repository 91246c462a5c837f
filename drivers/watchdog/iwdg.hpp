#pragma once
// Independent watchdog (IWDG) of the STM32G4 (RM0440 rev 8, chapter 42),
// clocked by the LSI (32 kHz typical, 29.5..34 kHz over temperature and
// supply: the real timeout is the nominal one within -6 %/+8.5 %).
//
// start(): KR = 0xCCCC (starts the counter and the LSI), KR = 0x5555 (unlock
// PR/RLR), PR, RLR, wait until SR.PVU/RVU = 0, KR = 0xAAAA (reload).
// kick(): KR = 0xAAAA. Once started it cannot be stopped except by reset.
// Template on the register block type so that host tests can record the key
// sequence.
#include <cstdint>

namespace phalanx::drivers::watchdog {

struct IwdgRegisters {
  volatile std::uint32_t KR;    // 0x00 key
  volatile std::uint32_t PR;    // 0x04 prescaler: divider 4 << PR
  volatile std::uint32_t RLR;   // 0x08 reload, 12 bits
  volatile std::uint32_t SR;    // 0x0C update flags
  volatile std::uint32_t WINR;  // 0x10 window
};
inline constexpr std::uintptr_t kIwdgBase = 0x4000'3000u;

namespace key {
inline constexpr std::uint32_t kStart = 0xCCCCu;
inline constexpr std::uint32_t kUnlock = 0x5555u;
inline constexpr std::uint32_t kReload = 0xAAAAu;
}  // namespace key

struct IwdgTiming {
  bool ok = false;
  std::uint32_t pr = 0;   // 0..6: divider 4..256
  std::uint32_t rlr = 0;  // 0..4095
};

/// Timeout = (RLR + 1) * (4 << PR) / f_LSI. Smallest prescaler that fits
/// (finest resolution); the timeout is rounded down, never longer than asked.
[[nodiscard]] constexpr IwdgTiming compute_iwdg(std::uint32_t timeout_ms, std::uint32_t lsi_hz = 32'000) {
  IwdgTiming t{};
  const std::uint64_t ticks_at_div1 = static_cast<std::uint64_t>(timeout_ms) * lsi_hz / 1000u;
  for (std::uint32_t pr = 0; pr <= 6; ++pr) {
    const std::uint64_t reload = ticks_at_div1 / (4u << pr);
    if (reload >= 1 && reload <= 4096) {
      t.ok = true;
      t.pr = pr;
      t.rlr = static_cast<std::uint32_t>(reload - 1);
      return t;
    }
  }
  return t;
}

template <class Regs = IwdgRegisters>
class Iwdg {
 public:
  explicit Iwdg(Regs& regs) : regs_(regs) {}

  [[nodiscard]] bool start(std::uint32_t timeout_ms, std::uint32_t lsi_hz = 32'000,
                           std::uint32_t timeout_loops = 1'000'000) {
    const IwdgTiming t = compute_iwdg(timeout_ms, lsi_hz);
    if (!t.ok) return false;
    regs_.KR = key::kStart;
    regs_.KR = key::kUnlock;
    regs_.PR = t.pr;
    regs_.RLR = t.rlr;
    bool updated = false;
    for (std::uint32_t i = 0; i < timeout_loops; ++i) {
      if ((static_cast<std::uint32_t>(regs_.SR) & 0x7u) == 0) {
        updated = true;
        break;
      }
    }
    regs_.KR = key::kReload;
    return updated;
  }
  void kick() { regs_.KR = key::kReload; }

 private:
  Regs& regs_;
};

}  // namespace phalanx::drivers::watchdog
