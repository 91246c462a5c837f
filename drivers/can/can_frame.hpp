#pragma once
// One CAN / CAN FD frame as every CAN driver of ours sees it (FDCAN on the
// finger board, SocketCAN and the simulated bus on the host).
//
// Plain aggregate, no heap, trivially copyable: it can sit in a fixed ring
// buffer or be memcpy'd. `len` is the payload length in bytes (0..8 classic,
// 0..8/12/16/20/24/32/48/64 FD); the 4-bit DLC code on the wire is derived
// with dlc_from_len()/len_from_dlc().
#include <array>
#include <cstdint>

namespace phalanx::drivers {

struct CanFrame {
  static constexpr std::uint32_t kMaxStandardId = 0x7FFu;
  static constexpr std::uint32_t kMaxExtendedId = 0x1FFF'FFFFu;
  static constexpr std::uint8_t kMaxClassicLen = 8;
  static constexpr std::uint8_t kMaxFdLen = 64;

  std::uint32_t id = 0;         // 11-bit (extended == false) or 29-bit identifier
  bool extended = false;        // 29-bit identifier
  bool fd = false;              // CAN FD frame format (FDF)
  bool brs = false;             // bit-rate switch in the data phase (FD only)
  bool rtr = false;             // remote request (classic only)
  std::uint8_t len = 0;         // payload bytes, see valid_len()
  std::uint32_t timestamp = 0;  // receive time stamp, driver units (FDCAN: bit times of TSCV)
  std::array<std::uint8_t, kMaxFdLen> data{};
};

/// DLC code (0..15) -> payload length. Classic frames saturate at 8.
[[nodiscard]] constexpr std::uint8_t len_from_dlc(std::uint8_t dlc, bool fd) {
  constexpr std::array<std::uint8_t, 16> kFd{0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  const std::uint8_t code = static_cast<std::uint8_t>(dlc & 0x0Fu);
  if (!fd) return code > 8 ? std::uint8_t{8} : code;
  return kFd[code];
}

/// Payload length -> smallest DLC code that carries it (FD lengths round up,
/// the driver pads with zeros). Lengths above 64 give 15.
[[nodiscard]] constexpr std::uint8_t dlc_from_len(std::uint8_t len) {
  if (len <= 8) return len;
  if (len <= 12) return 9;
  if (len <= 16) return 10;
  if (len <= 20) return 11;
  if (len <= 24) return 12;
  if (len <= 32) return 13;
  if (len <= 48) return 14;
  return 15;
}

/// True if `len` is a length the frame format can carry exactly.
[[nodiscard]] constexpr bool valid_len(std::uint8_t len, bool fd) {
  if (!fd) return len <= CanFrame::kMaxClassicLen;
  return len <= CanFrame::kMaxFdLen && len_from_dlc(dlc_from_len(len), true) == len;
}

/// True if the frame is well formed: id in range, len valid, no FD+RTR, no BRS
/// without FD.
[[nodiscard]] constexpr bool valid_frame(const CanFrame& f) {
  const std::uint32_t max_id = f.extended ? CanFrame::kMaxExtendedId : CanFrame::kMaxStandardId;
  if (f.id > max_id) return false;
  if (f.fd && f.rtr) return false;
  if (f.brs && !f.fd) return false;
  return valid_len(f.len, f.fd);
}

}  // namespace phalanx::drivers
