#include "firmware/params/crc32.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace {
using phalanx::firmware::crc32;
using phalanx::firmware::crc32_final;
using phalanx::firmware::crc32_update;
using phalanx::firmware::kCrc32Init;

std::uint32_t crc_of(const char* s) { return crc32(reinterpret_cast<const std::uint8_t*>(s), std::strlen(s)); }

TEST(Crc32, CheckValue) { EXPECT_EQ(crc_of("123456789"), 0xCBF43926U); }

TEST(Crc32, KnownVectors) {
  EXPECT_EQ(crc_of(""), 0x00000000U);
  EXPECT_EQ(crc_of("a"), 0xE8B7BE43U);
  EXPECT_EQ(crc_of("abc"), 0x352441C2U);
  EXPECT_EQ(crc_of("The quick brown fox jumps over the lazy dog"), 0x414FA339U);
  const std::uint8_t zeros[32] = {};
  EXPECT_EQ(crc32(zeros, sizeof zeros), 0x190A55ADU);
  std::uint8_t ff[32];
  std::memset(ff, 0xFF, sizeof ff);
  EXPECT_EQ(crc32(ff, sizeof ff), 0xFF6CAB0BU);
}

TEST(Crc32, ComputedAtCompileTime) {
  constexpr std::uint8_t digits[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  static_assert(crc32(digits, sizeof digits) == 0xCBF43926U);
}

TEST(Crc32, IncrementalEqualsOneShot) {
  const char* s = "The quick brown fox jumps over the lazy dog";
  const auto* p = reinterpret_cast<const std::uint8_t*>(s);
  const std::size_t n = std::strlen(s);
  for (std::size_t split = 0; split <= n; ++split) {
    const std::uint32_t st = crc32_update(crc32_update(kCrc32Init, p, split), p + split, n - split);
    EXPECT_EQ(crc32_final(st), 0x414FA339U) << split;
  }
}
}  // namespace
