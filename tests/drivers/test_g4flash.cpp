// STM32G4 flash driver against a small model of the flash interface: the
// key sequence unlocks CR, STRT erases the selected page, SR flags are
// write-1-to-clear, programming a double word only clears bits.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "drivers/flash/stm32g4_flash.hpp"

using namespace phalanx::drivers;
using namespace phalanx::drivers::g4flash;

namespace {

constexpr std::size_t kFlashBytes = 512 * 1024;

struct Model;
struct Reg {
  Model* m;
  int id;
  std::uint32_t v = 0;
  operator std::uint32_t() const { return v; }
  Reg& operator=(std::uint32_t x);
};

struct Model {
  std::vector<std::uint32_t> mem = std::vector<std::uint32_t>(kFlashBytes / 4, 0xFFFF'FFFFu);
  std::vector<std::uint32_t> keys;
  std::vector<std::uint32_t> erased_pages;  // physical page numbers
  bool wrong_key = false;
  std::uint32_t inject_sr_error = 0;
  Reg ACR{this, 0}, KEYR{this, 1}, SR{this, 2}, CR{this, 3}, ECCR{this, 4}, OPTR{this, 5};
  Model() {
    CR.v = cr::LOCK;
    OPTR.v = optr::DBANK;
  }
  void write(int id, std::uint32_t& v, std::uint32_t x) {
    switch (id) {
      case 1:  // KEYR
        keys.push_back(x);
        if (keys.size() >= 2 && keys[keys.size() - 2] == kKey1 && x == kKey2 && !wrong_key) {
          CR.v &= ~cr::LOCK;
        } else if (x != kKey1) {
          wrong_key = true;  // a wrong key locks until reset
        }
        v = x;
        break;
      case 2:  // SR: write 1 to clear
        v &= ~x;
        break;
      case 3: {                                                     // CR
        if ((CR.v & cr::LOCK) != 0 && (x & cr::LOCK) == 0) return;  // locked: ignored
        v = x;
        if ((x & cr::STRT) != 0 && (x & cr::PER) != 0) {
          const std::uint32_t page = ((x & cr::PNB_Msk) >> cr::PNB_Pos) + ((x & cr::BKER) != 0 ? 128u : 0u);
          erased_pages.push_back(page);
          for (std::size_t i = 0; i < 2048 / 4; ++i) mem[page * 512 + i] = 0xFFFF'FFFFu;
          SR.v |= sr::EOP | inject_sr_error;
          v &= ~cr::STRT;
        }
        break;
      }
      default:
        v = x;
    }
  }
  volatile std::uint32_t* memory() { return mem.data(); }
};

Reg& Reg::operator=(std::uint32_t x) {
  m->write(id, v, x);
  return *this;
}

}  // namespace

TEST(G4Flash, GeometryFromDbank) {
  Model m;
  Stm32g4Flash<Model> f(m, m.memory(), 252, 4);
  EXPECT_TRUE(f.dual_bank());
  EXPECT_EQ(f.page_size(), 2048u);
  EXPECT_EQ(f.page_count(), 4u);
  Model single;
  single.OPTR.v = 0;
  Stm32g4Flash<Model> s(single, single.memory(), 120, 20);
  EXPECT_EQ(s.page_size(), 4096u);
  EXPECT_EQ(s.page_count(), 8u);  // clipped to the 128 physical pages
}

TEST(G4Flash, EraseUnlocksWithKeySequenceSelectsBank2AndRelocks) {
  Model m;
  Stm32g4Flash<Model> f(m, m.memory(), 252, 4);
  m.mem[253 * 512 + 7] = 0x1234;
  ASSERT_EQ(f.erase(1), FlashStatus::ok);
  EXPECT_EQ(m.keys, (std::vector<std::uint32_t>{0x45670123u, 0xCDEF89ABu}));
  EXPECT_EQ(m.erased_pages, (std::vector<std::uint32_t>{253}));  // BKER = 1, PNB = 125
  EXPECT_EQ(m.mem[253 * 512 + 7], 0xFFFF'FFFFu);
  EXPECT_NE(m.CR.v & cr::LOCK, 0u);
  EXPECT_EQ(m.CR.v & (cr::PER | cr::PNB_Msk | cr::BKER), 0u);
  EXPECT_EQ(f.erase(4), FlashStatus::out_of_range);
}

TEST(G4Flash, EraseInBank1UsesPnbOnly) {
  Model m;
  Stm32g4Flash<Model> f(m, m.memory(), 100, 2);
  ASSERT_EQ(f.erase(1), FlashStatus::ok);
  EXPECT_EQ(m.erased_pages, (std::vector<std::uint32_t>{101}));
}

TEST(G4Flash, ProgramDoubleWordsAndReadBack) {
  Model m;
  Stm32g4Flash<Model> f(m, m.memory(), 252, 4);
  std::array<std::uint8_t, 16> data{};
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(0xA0 + i);
  ASSERT_EQ(f.program(2048 + 8, data.data(), data.size()), FlashStatus::ok);
  EXPECT_EQ(m.mem[(253 * 2048 + 8) / 4], 0xA3A2A1A0u);
  EXPECT_EQ(m.mem[(253 * 2048 + 12) / 4], 0xA7A6A5A4u);
  EXPECT_NE(m.CR.v & cr::LOCK, 0u);
  EXPECT_EQ(m.CR.v & cr::PG, 0u);
  std::array<std::uint8_t, 16> back{};
  ASSERT_EQ(f.read(2048 + 8, back.data(), back.size()), FlashStatus::ok);
  EXPECT_EQ(back, data);
  std::uint8_t odd[3];
  ASSERT_EQ(f.read(2048 + 9, odd, 3), FlashStatus::ok);
  EXPECT_EQ(odd[0], 0xA1);
  EXPECT_EQ(odd[2], 0xA3);
}

TEST(G4Flash, ProgramRefusesMisalignedOutOfRangeAndNotErased) {
  Model m;
  Stm32g4Flash<Model> f(m, m.memory(), 252, 4);
  std::array<std::uint8_t, 16> d{};
  EXPECT_EQ(f.program(4, d.data(), 8), FlashStatus::misaligned);
  EXPECT_EQ(f.program(0, d.data(), 12), FlashStatus::misaligned);
  EXPECT_EQ(f.program(4 * 2048 - 8, d.data(), 16), FlashStatus::out_of_range);
  ASSERT_EQ(f.program(8, d.data(), 8), FlashStatus::ok);
  // second double word not erased: the first of this call is written, then refused
  std::array<std::uint8_t, 16> e{};
  e.fill(0x11);
  EXPECT_EQ(f.program(0, e.data(), 16), FlashStatus::not_erased);
  EXPECT_EQ(m.mem[(252 * 2048) / 4], 0x11111111u);
  EXPECT_NE(m.CR.v & cr::LOCK, 0u);
}

TEST(G4Flash, ControllerErrorReported) {
  Model m;
  m.inject_sr_error = sr::WRPERR;
  Stm32g4Flash<Model> f(m, m.memory(), 252, 4);
  EXPECT_EQ(f.erase(0), FlashStatus::device_error);
  EXPECT_EQ(f.last_error(), sr::WRPERR);
  EXPECT_EQ(m.SR.v & sr::WRPERR, 0u);  // cleared for the next operation
}

TEST(G4Flash, WrongKeyStaysLocked) {
  Model m;
  m.wrong_key = true;
  Stm32g4Flash<Model> f(m, m.memory(), 252, 4);
  EXPECT_EQ(f.erase(0), FlashStatus::device_error);
  EXPECT_TRUE(m.erased_pages.empty());
}

TEST(G4Flash, UsableAsFlashDevice) {
  Model m;
  Stm32g4Flash<Model> f(m, m.memory(), 252, 4);
  FlashDevice& dev = f;
  EXPECT_EQ(dev.size_bytes(), 8192u);
  std::array<std::uint8_t, 8> d{1, 2, 3, 4, 5, 6, 7, 8};
  ASSERT_EQ(dev.erase(3), FlashStatus::ok);
  ASSERT_EQ(dev.program(3 * 2048, d.data(), 8), FlashStatus::ok);
  std::array<std::uint8_t, 8> r{};
  ASSERT_EQ(dev.read(3 * 2048, r.data(), 8), FlashStatus::ok);
  EXPECT_EQ(r, d);
}
