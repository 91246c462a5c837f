#include "firmware/params/parameter_store.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

#include "drivers/flash/emulated_flash.hpp"
#include "params_test_config.hpp"

namespace {
using namespace phalanx::firmware;
using phalanx::drivers::EmulatedFlash;
using phalanx::drivers::EraseEffect;
using phalanx::drivers::Tear;
using phalanx::drivers::TearMode;
using phalanx::test::numbered_config;
using phalanx::test::TestConfig;

using Store = ParameterStore<TestConfig>;
constexpr std::uint16_t kSchema = 3;

struct Geometry {
  const char* name;
  std::size_t page_size;
  std::size_t page_count;
  SlotLayout layout;
};

// Slot bytes for TestConfig: 32 + 24 = 56.
static_assert(Store::kSlotBytes == 56);

const Geometry kGeometries[] = {
    {"16B pages, 4 per slot", 16, 8, {0, 4, 4}},
    {"24B pages, 3 per slot", 24, 6, {0, 3, 3}},
    {"64B pages, 1 per slot", 64, 2, {0, 1, 1}},
    {"2KiB pages (G4), gaps", 2048, 5, {1, 3, 1}},
};

// Writes a slot by hand from the documented layout (independent of the store).
void write_slot(EmulatedFlash& f, std::size_t base, const TestConfig& c, std::uint32_t seq,
                std::uint16_t schema = kSchema) {
  ImageBuffer<TestConfig> img{};
  serialize(c, schema, seq, std::span<std::uint8_t, image_size_v<TestConfig>>(img));
  std::vector<std::uint8_t> slot(Store::kSlotBytes, 0xFF);
  std::copy_n(img.begin(), kImageHeaderSize, slot.begin());
  const std::uint32_t commit[2] = {kCommitMagic,
                                   static_cast<std::uint32_t>(img[20] | img[21] << 8 | img[22] << 16 | img[23] << 24)};
  for (int w = 0; w < 2; ++w)
    for (int i = 0; i < 4; ++i)
      slot[24U + 4U * static_cast<unsigned>(w) + static_cast<unsigned>(i)] =
          static_cast<std::uint8_t>(commit[w] >> (8 * i));
  std::copy_n(img.begin() + kImageHeaderSize, payload_size_v<TestConfig>, slot.begin() + 32);
  const std::size_t page = f.page_size();
  for (std::size_t p = base / page; p * page < base + slot.size(); ++p) ASSERT_EQ(f.erase(p), FlashStatus::ok);
  ASSERT_EQ(f.program(base, slot.data(), slot.size()), FlashStatus::ok);
}

TEST(ParameterStore, EmptyFlashBootsDefaults) {
  EmulatedFlash f(64, 2);
  Store s(f, {0, 1, 1}, kSchema);
  TestConfig c = numbered_config(4);
  const BootReport r = s.boot(c);
  EXPECT_EQ(r.error, StoreError::ok);
  EXPECT_EQ(r.source, BootSource::defaults);
  EXPECT_FALSE(r.fell_back);
  EXPECT_EQ(r.a.state, SlotState::empty);
  EXPECT_EQ(r.b.state, SlotState::empty);
  EXPECT_EQ(c, TestConfig{});
  EXPECT_EQ(s.current_slot(), Slot::none);
}

TEST(ParameterStore, StoreBeforeBootAndBadLayoutRefused) {
  EmulatedFlash f(64, 4);
  Store s(f, {0, 1, 1}, kSchema);
  EXPECT_EQ(s.store(TestConfig{}).error, StoreError::not_booted);
  for (const SlotLayout bad :
       {SlotLayout{0, 0, 1}, SlotLayout{0, 1, 2}, SlotLayout{0, 4, 1}, SlotLayout{3, 0, 2}, SlotLayout{0, 1, 0}}) {
    Store b(f, bad, kSchema);
    TestConfig c{};
    EXPECT_EQ(b.boot(c).error, StoreError::bad_layout);
    EXPECT_EQ(b.store(TestConfig{}).error, StoreError::bad_layout);
  }
  EmulatedFlash small(32, 4);  // 32 B < 56 B slot
  Store t(small, {0, 1, 1}, kSchema);
  TestConfig c{};
  EXPECT_EQ(t.boot(c).error, StoreError::bad_layout);
  EXPECT_EQ(small.op_count(), 0U);
}

TEST(ParameterStore, OnFlashLayoutIsAsDocumented) {
  EmulatedFlash f(64, 2);
  Store s(f, {0, 1, 1}, kSchema);
  TestConfig c{};
  (void)s.boot(c);
  const TestConfig want = numbered_config(7);
  const StoreResult r = s.store(want);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.slot, Slot::a);
  EXPECT_EQ(r.sequence, 1U);
  EmulatedFlash g(64, 2);
  write_slot(g, 0, want, 1);
  EXPECT_EQ(f.cells(), g.cells());
  // 1 erase, 1 payload program, 1 header program, 1 commit program.
  f.reboot();
  (void)s.store(numbered_config(8));
  EXPECT_EQ(f.op_count(), 4U);
}

TEST(ParameterStore, RepeatedStoresAlternateSlotsAndSurviveReboots) {
  for (const Geometry& g : kGeometries) {
    SCOPED_TRACE(g.name);
    EmulatedFlash f(g.page_size, g.page_count);
    for (int i = 0; i < 12; ++i) {
      Store s(f, g.layout, kSchema);  // a fresh boot each time
      TestConfig booted{};
      const BootReport br = s.boot(booted);
      if (i == 0) {
        EXPECT_EQ(br.source, BootSource::defaults);
      } else {
        EXPECT_EQ(booted, numbered_config(i - 1));
        EXPECT_EQ(br.sequence, static_cast<std::uint32_t>(i));
        EXPECT_EQ(br.source, (i % 2 == 1) ? BootSource::slot_a : BootSource::slot_b);
        EXPECT_FALSE(br.fell_back);
      }
      const StoreResult r = s.store(numbered_config(i));
      ASSERT_TRUE(r.ok()) << to_string(r.error);
      EXPECT_EQ(r.slot, (i % 2 == 0) ? Slot::a : Slot::b);
      EXPECT_EQ(r.sequence, static_cast<std::uint32_t>(i + 1));
      // And a second store without reboot goes to the other slot.
      if (i == 11) {
        const StoreResult r2 = s.store(numbered_config(99));
        ASSERT_TRUE(r2.ok());
        EXPECT_NE(r2.slot, r.slot);
      }
    }
    const std::size_t pa = g.layout.first_page_a;
    const std::size_t pb = g.layout.first_page_b;
    EXPECT_EQ(f.erase_count(pa), 7U);  // stores 0,2,..,10 and the extra one -> a
    EXPECT_EQ(f.erase_count(pb), 6U);
  }
}

TEST(ParameterStore, SequenceNumberWraps) {
  EmulatedFlash f(64, 2);
  write_slot(f, 0, numbered_config(1), 0xFFFFFFFFU);
  Store s(f, {0, 1, 1}, kSchema);
  TestConfig c{};
  EXPECT_EQ(s.boot(c).source, BootSource::slot_a);
  const StoreResult r = s.store(numbered_config(2));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.slot, Slot::b);
  EXPECT_EQ(r.sequence, 0U);
  Store s2(f, {0, 1, 1}, kSchema);
  const BootReport br = s2.boot(c);
  EXPECT_EQ(br.source, BootSource::slot_b);
  EXPECT_EQ(c, numbered_config(2));
}

// Two good sets (A older, B newer), then the newer one damaged in flash:
// boot must fall back to the older one and say why.
class Damaged : public ::testing::Test {
 protected:
  void SetUp() override {
    Store s(f_, {0, 1, 1}, kSchema);
    TestConfig c{};
    (void)s.boot(c);
    ASSERT_TRUE(s.store(numbered_config(1)).ok());  // A, seq 1
    ASSERT_TRUE(s.store(numbered_config(2)).ok());  // B, seq 2
  }
  void expect_fallback(ParamError why, std::string_view field) {
    Store s(f_, {0, 1, 1}, kSchema);
    TestConfig c{};
    const BootReport r = s.boot(c);
    EXPECT_EQ(r.source, BootSource::slot_a);
    EXPECT_EQ(c, numbered_config(1));
    EXPECT_TRUE(r.fell_back);
    EXPECT_EQ(r.b.state, SlotState::rejected);
    EXPECT_EQ(r.b.image.error, why) << to_string(r.b.image.error);
    EXPECT_EQ(r.b.image.field, field);
    // The next store overwrites the damaged slot, never the good one.
    const StoreResult w = s.store(numbered_config(3));
    ASSERT_TRUE(w.ok());
    EXPECT_EQ(w.slot, Slot::b);
    EXPECT_EQ(w.sequence, 3U);
    Store s2(f_, {0, 1, 1}, kSchema);
    EXPECT_EQ(s2.boot(c).source, BootSource::slot_b);
    EXPECT_EQ(c, numbered_config(3));
  }
  EmulatedFlash f_{64, 2};
};

TEST_F(Damaged, BadPayloadCrc) {
  f_.flip_bits(64 + 32 + 5, 0x10);
  expect_fallback(ParamError::bad_crc, "payload");
}

TEST_F(Damaged, OutOfRangeValueWithValidCrc) {
  TestConfig bad = numbered_config(2);
  bad.kp = 5.0e3F;
  write_slot(f_, 64, bad, 2);
  expect_fallback(ParamError::out_of_range, "kp");
}

TEST_F(Damaged, CrossFieldInvalidWithValidCrc) {
  TestConfig bad = numbered_config(2);
  bad.kd = bad.kp * 2.0F;
  write_slot(f_, 64, bad, 2);
  expect_fallback(ParamError::invalid, "kd");
}

TEST_F(Damaged, WrongSchema) {
  write_slot(f_, 64, numbered_config(2), 2, kSchema + 1);
  expect_fallback(ParamError::wrong_schema, "schema_version");
}

TEST(ParameterStore, WrongSchemaEverywhereBootsDefaultsAndNextStoreWins) {
  EmulatedFlash f(64, 2);
  write_slot(f, 0, numbered_config(1), 40, kSchema - 1);
  write_slot(f, 64, numbered_config(2), 41, kSchema - 1);
  Store s(f, {0, 1, 1}, kSchema);
  TestConfig c = numbered_config(9);
  const BootReport r = s.boot(c);
  EXPECT_EQ(r.source, BootSource::defaults);
  EXPECT_TRUE(r.fell_back);
  EXPECT_EQ(r.a.image.error, ParamError::wrong_schema);
  EXPECT_EQ(r.b.image.error, ParamError::wrong_schema);
  EXPECT_EQ(c, TestConfig{});
  const StoreResult w = s.store(numbered_config(5));
  ASSERT_TRUE(w.ok());
  EXPECT_EQ(w.sequence, 42U);  // above everything readable
  Store s2(f, {0, 1, 1}, kSchema);
  EXPECT_NE(s2.boot(c).source, BootSource::defaults);
  EXPECT_EQ(c, numbered_config(5));
}

TEST(ParameterStore, InvalidSetIsRefusedWithoutTouchingFlash) {
  EmulatedFlash f(64, 2);
  Store s(f, {0, 1, 1}, kSchema);
  TestConfig c{};
  (void)s.boot(c);
  ASSERT_TRUE(s.store(numbered_config(1)).ok());
  f.reboot();
  const auto before = f.cells();
  TestConfig out_of_range = numbered_config(2);
  out_of_range.window.hi = 9.0F;
  StoreResult r = s.store(out_of_range);
  EXPECT_EQ(r.error, StoreError::invalid_config);
  EXPECT_EQ(r.param.error, ParamError::out_of_range);
  EXPECT_EQ(r.param.field, "hi");
  EXPECT_EQ(r.param.group, "window");
  TestConfig cross = numbered_config(2);
  cross.kd = cross.kp + 1.0F;
  r = s.store(cross);
  EXPECT_EQ(r.error, StoreError::invalid_config);
  EXPECT_EQ(r.param.error, ParamError::invalid);
  EXPECT_EQ(f.op_count(), 0U);
  EXPECT_EQ(f.cells(), before);
  EXPECT_EQ(s.current_slot(), Slot::a);
  Store s2(f, {0, 1, 1}, kSchema);
  (void)s2.boot(c);
  EXPECT_EQ(c, numbered_config(1));
}

// Cut exactly before the commit record: header and payload are complete and
// would pass every CRC, but without the commit record the slot is not booted.
TEST(ParameterStore, CompleteImageWithoutCommitRecordIsNeverBooted) {
  EmulatedFlash f(64, 2);
  {
    Store s(f, {0, 1, 1}, kSchema);
    TestConfig c{};
    (void)s.boot(c);
    ASSERT_TRUE(s.store(numbered_config(1)).ok());  // A
    f.reboot();
    f.arm_power_cut(3, Tear{TearMode::chosen, 0, false, EraseEffect::untouched});  // erase, payload, header | commit
    EXPECT_EQ(s.store(numbered_config(2)).flash, FlashStatus::power_lost);
  }
  f.reboot();
  TestConfig probe{};
  std::vector<std::uint8_t> img(f.cells().begin() + 64, f.cells().begin() + 64 + 24);
  img.insert(img.end(), f.cells().begin() + 64 + 32, f.cells().begin() + 64 + 32 + 22);
  EXPECT_TRUE(deserialize(std::span<const std::uint8_t>(img), kSchema, probe).ok());  // the image itself is whole
  Store s(f, {0, 1, 1}, kSchema);
  TestConfig c{};
  const BootReport r = s.boot(c);
  EXPECT_EQ(r.source, BootSource::slot_a);
  EXPECT_EQ(c, numbered_config(1));
  EXPECT_EQ(r.b.state, SlotState::uncommitted);
  EXPECT_TRUE(r.b.header_intact);
  EXPECT_EQ(r.b.sequence, 2U);
  EXPECT_FALSE(r.fell_back);
  const StoreResult w = s.store(numbered_config(3));
  ASSERT_TRUE(w.ok());
  EXPECT_EQ(w.slot, Slot::b);
}

// A device that silently drops bits while programming: the read-back catches it.
class LossyFlash final : public phalanx::drivers::FlashDevice {
 public:
  explicit LossyFlash(EmulatedFlash& inner) : inner_(inner) {}
  std::size_t page_size() const override { return inner_.page_size(); }
  std::size_t page_count() const override { return inner_.page_count(); }
  FlashStatus erase(std::size_t p) override { return inner_.erase(p); }
  FlashStatus program(std::size_t addr, const std::uint8_t* d, std::size_t n) override {
    std::vector<std::uint8_t> copy(d, d + n);
    if (addr % 64 >= 32) copy[0] = static_cast<std::uint8_t>(copy[0] & 0xFEU);  // payload page part
    return inner_.program(addr, copy.data(), n);
  }
  FlashStatus read(std::size_t addr, std::uint8_t* o, std::size_t n) override { return inner_.read(addr, o, n); }

 private:
  EmulatedFlash& inner_;
};

TEST(ParameterStore, VerifyCatchesABadDevice) {
  EmulatedFlash inner(64, 2);
  LossyFlash f(inner);
  Store s(f, {0, 1, 1}, kSchema);
  TestConfig c{};
  (void)s.boot(c);
  TestConfig want = numbered_config(1);
  want.kp = 11.0F;  // first payload byte has its low bit set? make sure it does:
  while ((std::bit_cast<std::uint32_t>(want.kp) & 1U) == 0U) want.kp = std::nextafter(want.kp, 100.0F);
  const StoreResult r = s.store(want);
  EXPECT_EQ(r.error, StoreError::verify_failed);
  EXPECT_EQ(r.param.error, ParamError::bad_crc);
  EXPECT_EQ(s.current_slot(), Slot::none);
}

// ---------------------------------------------------------------------------
// Power cut at every operation of a store, with torn-write variants.

std::vector<Tear> tear_variants() {
  std::vector<Tear> v;
  for (const EraseEffect e :
       {EraseEffect::untouched, EraseEffect::complete, EraseEffect::bits_set, EraseEffect::random_bytes}) {
    for (std::size_t k = 0; k <= 8; ++k) {
      for (const bool partial : {false, true}) v.push_back(Tear{TearMode::chosen, k, partial, e});
    }
  }
  for (int i = 0; i < 16; ++i) v.push_back(Tear{TearMode::random, 0, false, EraseEffect::untouched});
  return v;
}

struct SweepStats {
  std::size_t cut_points = 0;  // (history, op index) pairs
  std::size_t runs = 0;        // cut points x tear variants
  std::size_t booted_old = 0;
  std::size_t booted_new = 0;
};

void sweep(const Geometry& g, int history, SweepStats& stats) {
  SCOPED_TRACE(::testing::Message() << g.name << ", " << history << " stores before");
  EmulatedFlash base(g.page_size, g.page_count);
  {
    Store s(base, g.layout, kSchema);
    TestConfig c{};
    (void)s.boot(c);
    for (int i = 0; i < history; ++i) ASSERT_TRUE(s.store(numbered_config(i)).ok());
  }
  base.reboot();
  const TestConfig old_set = history > 0 ? numbered_config(history - 1) : TestConfig{};
  const TestConfig new_set = numbered_config(50 + history);

  std::size_t total_ops = 0;
  {
    EmulatedFlash f = base;
    Store s(f, g.layout, kSchema);
    TestConfig c{};
    (void)s.boot(c);
    ASSERT_TRUE(s.store(new_set).ok());
    total_ops = f.op_count();
  }
  const std::size_t pages = (Store::kSlotBytes + g.page_size - 1) / g.page_size;
  ASSERT_GE(total_ops, pages + 3U);

  const std::vector<Tear> tears = tear_variants();
  std::uint32_t seed = 1;
  for (std::size_t n = 0; n <= total_ops; ++n) {
    ++stats.cut_points;
    for (const Tear& tear : tears) {
      SCOPED_TRACE(::testing::Message() << "cut at op " << n << " of " << total_ops
                                        << ", tear k=" << tear.program_dwords << " partial=" << tear.partial_dword
                                        << " erase=" << static_cast<int>(tear.erase)
                                        << " random=" << (tear.mode == TearMode::random) << " seed=" << seed);
      ++stats.runs;
      EmulatedFlash f = base;
      f.reseed(seed++);
      f.arm_power_cut(n, tear);
      {
        Store s(f, g.layout, kSchema);
        TestConfig c{};
        (void)s.boot(c);
        const Slot before = s.current_slot();
        const StoreResult r = s.store(new_set);
        if (n < total_ops) {
          ASSERT_FALSE(r.ok());
          ASSERT_EQ(r.error, StoreError::flash_error);
          ASSERT_EQ(r.flash, FlashStatus::power_lost);
          ASSERT_EQ(s.current_slot(), before);  // RAM state still names the old set
        } else {
          ASSERT_TRUE(r.ok());
        }
      }
      f.reboot();
      Store s(f, g.layout, kSchema);
      TestConfig got = numbered_config(77);
      const BootReport br = s.boot(got);
      const bool is_old = got == old_set;
      const bool is_new = got == new_set;
      ASSERT_TRUE(is_old || is_new) << "booted a set that is neither the old nor the new one";
      ASSERT_FALSE(br.fell_back);
      if (history > 0) {
        ASSERT_NE(br.source, BootSource::defaults) << "lost the last good set";
      }
      if (is_new) {
        ASSERT_NE(br.source, BootSource::defaults);
      }
      if (n == total_ops) {
        ASSERT_TRUE(is_new);
      }
      (is_new ? stats.booted_new : stats.booted_old) += 1;

      // The store recovers: the next store succeeds and boots.
      const TestConfig next = numbered_config(90 + history);
      const StoreResult w = s.store(next);
      ASSERT_TRUE(w.ok()) << to_string(w.error);
      Store s2(f, g.layout, kSchema);
      ASSERT_NE(s2.boot(got).source, BootSource::defaults);
      ASSERT_EQ(got, next);
    }
  }
}

TEST(ParameterStorePowerCut, EveryOperationOfAStore) {
  SweepStats stats;
  for (const Geometry& g : kGeometries) {
    for (int history = 0; history <= 3; ++history) {
      sweep(g, history, stats);
      if (HasFatalFailure()) return;
    }
  }
  std::printf("power-cut sweep: %zu cut points, %zu runs (booted old %zu, new %zu)\n", stats.cut_points, stats.runs,
              stats.booted_old, stats.booted_new);
  RecordProperty("cut_points", static_cast<int>(stats.cut_points));
  RecordProperty("runs", static_cast<int>(stats.runs));
  EXPECT_GT(stats.booted_old, 0U);
  EXPECT_GT(stats.booted_new, 0U);
}

// Two interrupted stores in a row (random cut points and tears): the set
// booted is always one of those written, and never the defaults once a set
// was good.
TEST(ParameterStorePowerCut, RepeatedInterruptedStores) {
  std::mt19937 rng(12345);
  std::size_t runs = 0;
  for (const Geometry& g : kGeometries) {
    EmulatedFlash f(g.page_size, g.page_count, 7);
    {
      Store s(f, g.layout, kSchema);
      TestConfig c{};
      (void)s.boot(c);
      ASSERT_TRUE(s.store(numbered_config(0)).ok());
    }
    f.reboot();
    TestConfig last_good = numbered_config(0);
    TestConfig attempted = last_good;
    for (int round = 1; round <= 400; ++round) {
      ++runs;
      const std::size_t cut = rng() % 12U;
      f.arm_power_cut(cut, Tear{});
      f.reseed(static_cast<std::uint32_t>(rng()));
      Store s(f, g.layout, kSchema);
      TestConfig got{};
      const BootReport br = s.boot(got);
      ASSERT_NE(br.source, BootSource::defaults);
      ASSERT_TRUE(got == last_good || got == attempted) << g.name << " round " << round;
      last_good = got;  // what is bootable now is by definition the last good set
      attempted = numbered_config(round);
      const StoreResult r = s.store(attempted);
      if (r.ok()) last_good = attempted;
      f.reboot();
    }
  }
  std::printf("repeated interrupted stores: %zu\n", runs);
}

}  // namespace
