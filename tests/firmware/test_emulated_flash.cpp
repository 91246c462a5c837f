#include "drivers/flash/emulated_flash.hpp"

#include <gtest/gtest.h>

#include <array>

namespace {
using namespace phalanx::drivers;

std::array<std::uint8_t, 16> pattern(std::uint8_t seed) {
  std::array<std::uint8_t, 16> p{};
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<std::uint8_t>(seed + 17U * i);
  return p;
}

TEST(EmulatedFlash, StartsErasedAndProgramsDoubleWords) {
  EmulatedFlash f(64, 4);
  EXPECT_EQ(f.page_size(), 64U);
  EXPECT_EQ(f.page_count(), 4U);
  EXPECT_EQ(f.size_bytes(), 256U);
  for (const auto b : f.cells()) EXPECT_EQ(b, 0xFF);
  const auto p = pattern(3);
  ASSERT_EQ(f.program(64, p.data(), 16), FlashStatus::ok);
  std::array<std::uint8_t, 16> back{};
  ASSERT_EQ(f.read(64, back.data(), 16), FlashStatus::ok);
  EXPECT_EQ(back, p);
  EXPECT_EQ(f.op_count(), 1U);
}

TEST(EmulatedFlash, RefusesMisalignedOutOfRangeAndNotErased) {
  EmulatedFlash f(64, 2);
  const auto p = pattern(1);
  EXPECT_EQ(f.program(4, p.data(), 8), FlashStatus::misaligned);
  EXPECT_EQ(f.program(8, p.data(), 12), FlashStatus::misaligned);
  EXPECT_EQ(f.program(128, p.data(), 8), FlashStatus::out_of_range);
  EXPECT_EQ(f.program(120, p.data(), 16), FlashStatus::out_of_range);
  EXPECT_EQ(f.erase(2), FlashStatus::out_of_range);
  std::array<std::uint8_t, 8> out{};
  EXPECT_EQ(f.read(125, out.data(), 8), FlashStatus::out_of_range);
  ASSERT_EQ(f.program(8, p.data(), 8), FlashStatus::ok);
  // Second dword already programmed: the first of this call is written, then refused.
  EXPECT_EQ(f.program(0, p.data(), 16), FlashStatus::not_erased);
  EXPECT_EQ(f.cells()[0], p[0]);
  ASSERT_EQ(f.erase(0), FlashStatus::ok);
  EXPECT_EQ(f.cells()[8], 0xFF);
  EXPECT_EQ(f.program(0, p.data(), 16), FlashStatus::ok);
  EXPECT_EQ(f.erase_count(0), 1U);
}

TEST(EmulatedFlash, PowerCutTearsTheChosenOperationAndStopsEverything) {
  EmulatedFlash f(64, 2);
  std::array<std::uint8_t, 32> data{};
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i);
  Tear tear{TearMode::chosen, 2, false, EraseEffect::untouched};
  f.arm_power_cut(1, tear);
  EXPECT_EQ(f.erase(0), FlashStatus::ok);                             // op 0 completes
  EXPECT_EQ(f.program(0, data.data(), 32), FlashStatus::power_lost);  // op 1 torn: 2 of 4 dwords
  EXPECT_FALSE(f.powered());
  for (std::size_t i = 0; i < 16; ++i) EXPECT_EQ(f.cells()[i], data[i]);
  for (std::size_t i = 16; i < 32; ++i) EXPECT_EQ(f.cells()[i], 0xFF);
  std::array<std::uint8_t, 8> out{};
  EXPECT_EQ(f.read(0, out.data(), 8), FlashStatus::power_lost);
  EXPECT_EQ(f.erase(1), FlashStatus::power_lost);
  f.reboot();
  EXPECT_TRUE(f.powered());
  EXPECT_EQ(f.op_count(), 0U);
  EXPECT_EQ(f.read(0, out.data(), 8), FlashStatus::ok);
  EXPECT_EQ(out[3], 3);
  EXPECT_EQ(f.program(16, data.data() + 16, 16), FlashStatus::ok);  // the rest is still erased
}

TEST(EmulatedFlash, PartialDoubleWordOnlyClearsBits) {
  for (std::uint32_t seed = 1; seed < 50; ++seed) {
    EmulatedFlash f(64, 1, seed);
    const std::array<std::uint8_t, 8> data{0x00, 0x0F, 0xF0, 0x55, 0xAA, 0x12, 0xFF, 0x80};
    f.arm_power_cut(0, Tear{TearMode::chosen, 0, true, EraseEffect::untouched});
    EXPECT_EQ(f.program(0, data.data(), 8), FlashStatus::power_lost);
    for (std::size_t i = 0; i < 8; ++i) {
      // Every bit is either still 1 or already at its target.
      EXPECT_EQ(f.cells()[i] & data[i], data[i]);
    }
  }
}

TEST(EmulatedFlash, TornEraseEffects) {
  const auto p = pattern(9);
  auto programmed = [&] {
    EmulatedFlash f(16, 1, 5);
    EXPECT_EQ(f.program(0, p.data(), 16), FlashStatus::ok);
    return f;
  };
  {
    auto f = programmed();
    f.arm_power_cut(0, Tear{TearMode::chosen, 0, false, EraseEffect::untouched});
    EXPECT_EQ(f.erase(0), FlashStatus::power_lost);
    for (std::size_t i = 0; i < 16; ++i) EXPECT_EQ(f.cells()[i], p[i]);
  }
  {
    auto f = programmed();
    f.arm_power_cut(0, Tear{TearMode::chosen, 0, false, EraseEffect::complete});
    EXPECT_EQ(f.erase(0), FlashStatus::power_lost);
    for (std::size_t i = 0; i < 16; ++i) EXPECT_EQ(f.cells()[i], 0xFF);
  }
  {
    auto f = programmed();
    f.arm_power_cut(0, Tear{TearMode::chosen, 0, false, EraseEffect::bits_set});
    EXPECT_EQ(f.erase(0), FlashStatus::power_lost);
    bool changed = false;
    for (std::size_t i = 0; i < 16; ++i) {
      EXPECT_EQ(f.cells()[i] & p[i], p[i]);  // erase only sets bits
      changed = changed || f.cells()[i] != p[i];
    }
    EXPECT_TRUE(changed);
  }
}

TEST(EmulatedFlash, CopyIsASnapshot) {
  EmulatedFlash f(16, 2);
  const auto p = pattern(2);
  ASSERT_EQ(f.program(0, p.data(), 16), FlashStatus::ok);
  EmulatedFlash g = f;
  ASSERT_EQ(g.erase(0), FlashStatus::ok);
  EXPECT_EQ(f.cells()[0], p[0]);
  EXPECT_EQ(g.cells()[0], 0xFF);
}
}  // namespace
