#pragma once
// STM32G4 FDCAN message RAM: unlike the generic M_CAN the layout is fixed in
// silicon (RM0440 44.3.3, "Message RAM"), 212 words = 848 bytes per instance,
// FDCAN1 at 0x4000'A400, FDCAN2 at +0x350, FDCAN3 at +0x6A0:
//
//   offset  section                 elements x size
//   0x000   11-bit filters          28 x 1 word
//   0x070   29-bit filters           8 x 2 words
//   0x0B0   Rx FIFO 0                3 x 18 words (2 header + 64 data bytes)
//   0x188   Rx FIFO 1                3 x 18 words
//   0x260   Tx event FIFO            3 x 2 words
//   0x278   Tx buffers (FIFO/queue)  3 x 18 words
//   0x350   end
//
// Element formats (RM0440 44.3.3, figures "Rx FIFO element", "Tx buffer element"):
//   R0/T0: bits 28:0 ID (standard ID in 28:18), 29 RTR, 30 XTD, 31 ESI
//   R1:    15:0 RXTS, 19:16 DLC, 20 BRS, 21 FDF, 30:24 FIDX, 31 ANMF
//   T1:    19:16 DLC, 20 BRS, 21 FDF, 23 EFC, 31:24 MM
//   data bytes little-endian in the following words.
// Standard filter (1 word): 10:0 SFID2, 26:16 SFID1, 29:27 SFEC, 31:30 SFT.
// Extended filter (2 words): F0 28:0 EFID1, 31:29 EFEC; F1 28:0 EFID2, 31:30 EFT.
#include <cstddef>
#include <cstdint>

#include "drivers/can/can_frame.hpp"

namespace phalanx::drivers::fdcan {

namespace ram {
inline constexpr std::size_t kStdFilterWords = 0x000 / 4;
inline constexpr std::size_t kExtFilterWords = 0x070 / 4;
inline constexpr std::size_t kRxFifo0Words = 0x0B0 / 4;
inline constexpr std::size_t kRxFifo1Words = 0x188 / 4;
inline constexpr std::size_t kTxEventWords = 0x260 / 4;
inline constexpr std::size_t kTxBufferWords = 0x278 / 4;
inline constexpr std::size_t kTotalWords = 0x350 / 4;  // 212

inline constexpr std::size_t kStdFilters = 28;
inline constexpr std::size_t kExtFilters = 8;
inline constexpr std::size_t kRxFifoElements = 3;
inline constexpr std::size_t kTxEventElements = 3;
inline constexpr std::size_t kTxBuffers = 3;
inline constexpr std::size_t kElementWords = 18;
inline constexpr std::size_t kInstanceStrideBytes = 0x350;

static_assert(kStdFilterWords + kStdFilters * 1 == kExtFilterWords);
static_assert(kExtFilterWords + kExtFilters * 2 == kRxFifo0Words);
static_assert(kRxFifo0Words + kRxFifoElements * kElementWords == kRxFifo1Words);
static_assert(kRxFifo1Words + kRxFifoElements * kElementWords == kTxEventWords);
static_assert(kTxEventWords + kTxEventElements * 2 == kTxBufferWords);
static_assert(kTxBufferWords + kTxBuffers * kElementWords == kTotalWords);
}  // namespace ram

namespace element {
inline constexpr std::uint32_t ESI = 1u << 31;
inline constexpr std::uint32_t XTD = 1u << 30;
inline constexpr std::uint32_t RTR = 1u << 29;
inline constexpr std::uint32_t ID_Msk = 0x1FFF'FFFFu;
inline constexpr unsigned STDID_Pos = 18;
inline constexpr unsigned DLC_Pos = 16;
inline constexpr std::uint32_t DLC_Msk = 0xFu << DLC_Pos;
inline constexpr std::uint32_t BRS = 1u << 20;
inline constexpr std::uint32_t FDF = 1u << 21;
inline constexpr std::uint32_t EFC = 1u << 23;
inline constexpr std::uint32_t RXTS_Msk = 0xFFFFu;
}  // namespace element

enum class FilterType : std::uint8_t { range = 0, dual = 1, classic = 2 /* id1 = id, id2 = mask */ };
enum class FilterTarget : std::uint8_t { disabled = 0, fifo0 = 1, fifo1 = 2, reject = 3 };

struct Filter {
  FilterType type = FilterType::classic;
  FilterTarget target = FilterTarget::fifo0;
  std::uint32_t id1 = 0;
  std::uint32_t id2 = 0;
};

[[nodiscard]] constexpr std::uint32_t encode_std_filter(const Filter& f) {
  return (static_cast<std::uint32_t>(f.type) << 30) | (static_cast<std::uint32_t>(f.target) << 27) |
         ((f.id1 & 0x7FFu) << 16) | (f.id2 & 0x7FFu);
}
[[nodiscard]] constexpr std::uint32_t encode_ext_filter_f0(const Filter& f) {
  return (static_cast<std::uint32_t>(f.target) << 29) | (f.id1 & element::ID_Msk);
}
[[nodiscard]] constexpr std::uint32_t encode_ext_filter_f1(const Filter& f) {
  return (static_cast<std::uint32_t>(f.type) << 30) | (f.id2 & element::ID_Msk);
}

/// Writes a Tx buffer element (header + ceil(len/4) data words, padded with 0
/// up to the DLC length). `dst` points at the element's first word.
void write_tx_element(volatile std::uint32_t* dst, const CanFrame& f);

/// Reads an Rx FIFO element into `f`.
void read_rx_element(const volatile std::uint32_t* src, CanFrame& f);

}  // namespace phalanx::drivers::fdcan
