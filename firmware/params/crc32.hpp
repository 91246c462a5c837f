#pragma once
// CRC-32 as used by IEEE 802.3, zlib and PNG: reflected, polynomial
// 0xEDB88320, initial value and final xor 0xFFFFFFFF ("123456789" ->
// 0xCBF43926). Table-driven; the 1 KiB table is built at compile time and
// lives in flash on the target.
#include <array>
#include <cstddef>
#include <cstdint>

namespace phalanx::firmware {

namespace detail {
constexpr std::array<std::uint32_t, 256> make_crc32_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256U; ++i) {
    std::uint32_t c = i;
    for (int bit = 0; bit < 8; ++bit) c = (c & 1U) != 0U ? (c >> 1U) ^ 0xEDB88320U : c >> 1U;
    table[i] = c;
  }
  return table;
}
inline constexpr std::array<std::uint32_t, 256> kCrc32Table = make_crc32_table();
}  // namespace detail

/// Running CRC: start with kCrc32Init, feed any number of chunks with
/// crc32_update(), finish with crc32_final().
inline constexpr std::uint32_t kCrc32Init = 0xFFFFFFFFU;

[[nodiscard]] constexpr std::uint32_t crc32_update(std::uint32_t state, const std::uint8_t* data, std::size_t len) {
  for (std::size_t i = 0; i < len; ++i) state = detail::kCrc32Table[(state ^ data[i]) & 0xFFU] ^ (state >> 8U);
  return state;
}

[[nodiscard]] constexpr std::uint32_t crc32_final(std::uint32_t state) { return state ^ 0xFFFFFFFFU; }

/// CRC-32 of one buffer.
[[nodiscard]] constexpr std::uint32_t crc32(const std::uint8_t* data, std::size_t len) {
  return crc32_final(crc32_update(kCrc32Init, data, len));
}

}  // namespace phalanx::firmware
