#include "firmware/params/active_parameters.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "params_test_config.hpp"

namespace {
using namespace phalanx::firmware;
using phalanx::control::ParamMeta;
using phalanx::control::Validation;
using phalanx::test::numbered_config;
using phalanx::test::TestConfig;

TEST(ParameterHandover, StartsWithTheInitialSet) {
  ParameterHandover<TestConfig> h(numbered_config(1));
  EXPECT_EQ(h.acquire_at_cycle_boundary(), numbered_config(1));
  EXPECT_FALSE(h.changed_at_last_acquire());
  EXPECT_FALSE(h.pending());
}

TEST(ParameterHandover, CommitIsSeenAtTheNextBoundaryOnly) {
  ParameterHandover<TestConfig> h(numbered_config(1));
  const TestConfig& before = h.acquire_at_cycle_boundary();
  h.staging().kp = 42.0F;  // one field at a time, as SDO writes do
  h.staging().window.lo = -0.25F;
  EXPECT_EQ(before, numbered_config(1)) << "the active set changed while staging";
  ASSERT_TRUE(h.commit().ok());
  EXPECT_TRUE(h.pending());
  EXPECT_EQ(before.kp, numbered_config(1).kp) << "the active set changed before a cycle boundary";
  const TestConfig& after = h.acquire_at_cycle_boundary();
  EXPECT_TRUE(h.changed_at_last_acquire());
  EXPECT_EQ(after.kp, 42.0F);
  EXPECT_EQ(after.window.lo, -0.25F);
  EXPECT_EQ(&after, &h.active());
  EXPECT_FALSE(h.pending());
  (void)h.acquire_at_cycle_boundary();
  EXPECT_FALSE(h.changed_at_last_acquire());
  EXPECT_EQ(h.active().kp, 42.0F);
}

TEST(ParameterHandover, NewestOfSeveralCommitsWins) {
  ParameterHandover<TestConfig> h(numbered_config(0));
  for (int i = 1; i <= 5; ++i) {
    h.staging() = numbered_config(i);
    ASSERT_TRUE(h.commit().ok());
  }
  EXPECT_EQ(h.acquire_at_cycle_boundary(), numbered_config(5));
  EXPECT_EQ(h.commit_count(), 5U);
}

TEST(ParameterHandover, RefusedCommitChangesNeitherActiveNorPending) {
  ParameterHandover<TestConfig> h(numbered_config(1));
  (void)h.acquire_at_cycle_boundary();
  h.staging() = numbered_config(2);
  ASSERT_TRUE(h.commit().ok());  // pending, not yet acquired

  h.staging().kp = 5.0e3F;  // out of range
  ParamResult r = h.commit();
  EXPECT_EQ(r.error, ParamError::out_of_range);
  EXPECT_EQ(r.field, "kp");
  h.discard_staging();
  EXPECT_EQ(h.staging(), numbered_config(2));

  h.staging().kd = h.staging().kp + 1.0F;  // cross-field
  r = h.commit();
  EXPECT_EQ(r.error, ParamError::invalid);
  EXPECT_EQ(r.field, "kd");

  h.staging() = numbered_config(3);
  h.staging().window.hi = h.staging().window.lo;  // nested cross-field
  r = h.commit();
  EXPECT_EQ(r.error, ParamError::invalid);
  EXPECT_EQ(r.field, "hi");

  EXPECT_EQ(h.active(), numbered_config(1));  // active unchanged
  EXPECT_TRUE(h.pending());
  EXPECT_EQ(h.acquire_at_cycle_boundary(), numbered_config(2));  // pending unchanged
  EXPECT_EQ(h.commit_count(), 1U);
  EXPECT_EQ(h.last_committed(), numbered_config(2));

  // And with nothing pending, active stays put across boundaries.
  h.staging().gain = 99.0F;
  EXPECT_EQ(h.commit().error, ParamError::out_of_range);
  EXPECT_EQ(h.acquire_at_cycle_boundary(), numbered_config(2));
  EXPECT_FALSE(h.changed_at_last_acquire());
}

// A wide set whose every field is written separately; valid only if all
// fields are equal, so that a half-edited staging set is refused by commit().
struct Row {
  float a = 0.0F, b = 0.0F, c = 0.0F, d = 0.0F;
  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"a", "", 0.0F, 1.0e8F, ""}, self.a);
    v(ParamMeta{"b", "", 0.0F, 1.0e8F, ""}, self.b);
    v(ParamMeta{"c", "", 0.0F, 1.0e8F, ""}, self.c);
    v(ParamMeta{"d", "", 0.0F, 1.0e8F, ""}, self.d);
  }
  [[nodiscard]] Validation validate() const { return phalanx::control::validate_ranges(*this); }
};

struct WideConfig {
  static constexpr int kRows = 8;
  Row rows[kRows];
  float tail = 0.0F;

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v.group("row0", self.rows[0]);
    v.group("row1", self.rows[1]);
    v.group("row2", self.rows[2]);
    v.group("row3", self.rows[3]);
    v.group("row4", self.rows[4]);
    v.group("row5", self.rows[5]);
    v.group("row6", self.rows[6]);
    v.group("row7", self.rows[7]);
    v(ParamMeta{"tail", "", 0.0F, 1.0e8F, ""}, self.tail);
  }
  template <class F>
  void for_each(F&& f) {
    for (Row& r : rows) {
      f(r.a);
      f(r.b);
      f(r.c);
      f(r.d);
    }
    f(tail);
  }
  template <class F>
  void for_each(F&& f) const {
    const_cast<WideConfig*>(this)->for_each([&](float& x) { f(static_cast<const float&>(x)); });
  }
  [[nodiscard]] Validation validate() const {
    if (const auto r = phalanx::control::validate_ranges(*this); !r.ok()) return r;
    bool same = true;
    for_each([&](const float& x) { same = same && x == tail; });
    return same ? Validation::pass() : Validation::fail("tail", "fields differ");
  }
};

TEST(ParameterHandover, ConcurrentWriterNeverShowsAMixedSet) {
  // Bounded: at least kCommits commits and kChanges set changes seen by the
  // reader, and never past kMaxCommits (values stay exact in float). Both
  // sides yield now and then so that they interleave even on one core.
  constexpr std::uint32_t kCommits = 100000;
  constexpr std::uint64_t kChanges = 5000;
  constexpr std::uint32_t kMaxCommits = 1U << 23U;
  ParameterHandover<WideConfig> h{};
  std::atomic<bool> done{false};
  std::atomic<bool> reader_quit{false};
  std::atomic<std::uint64_t> reader_changes{0};
  std::uint32_t refused = 0;
  std::uint32_t accepted = 0;

  std::thread writer([&] {
    for (std::uint32_t i = 1; i <= kMaxCommits; ++i) {
      const float v = static_cast<float>(i);
      // Every 5th set is first committed half-edited: it must be refused.
      if (i % 5 == 0) {
        int k = 0;
        h.staging().for_each([&](float& x) {
          if (k++ % 2 == 0) x = v;
        });
        if (!h.commit().ok()) ++refused;
        h.discard_staging();
      }
      h.staging().for_each([&](float& x) { x = v; });  // field by field, as SDO writes
      if (!h.commit().ok()) std::abort();
      ++accepted;
      if (i % 8 == 0) std::this_thread::yield();
      if (reader_quit.load(std::memory_order_relaxed)) break;
      if (i >= kCommits && reader_changes.load(std::memory_order_relaxed) >= kChanges) break;
    }
    done.store(true, std::memory_order_release);
  });

  std::uint64_t cycles = 0;
  std::uint64_t changes = 0;
  float last = 0.0F;
  bool mixed = false;
  bool backwards = false;
  for (;;) {
    const bool finished = done.load(std::memory_order_acquire);
    const WideConfig& cfg = h.acquire_at_cycle_boundary();
    // Volatile reads: the compiler may not merge the two passes below.
    const auto seen = [](const float& x) { return *static_cast<const volatile float*>(&x); };
    const float first = seen(cfg.tail);
    cfg.for_each([&](const float& x) { mixed = mixed || seen(x) != first; });
    // "The control step": some work, then read the set again; nobody may
    // have written it meanwhile.
    volatile std::uint32_t spin = 0;
    for (int k = 0; k < 64; ++k) spin = spin + 1U;
    cfg.for_each([&](const float& x) { mixed = mixed || seen(x) != first; });
    backwards = backwards || first < last;
    if (h.changed_at_last_acquire()) ++changes;
    last = first;
    ++cycles;
    reader_changes.store(changes, std::memory_order_relaxed);
    if (cycles % 64 == 0) std::this_thread::yield();
    if (mixed || backwards || finished) break;
  }
  reader_quit.store(true, std::memory_order_relaxed);
  writer.join();
  // After the writer is done, the next boundary brings the final set.
  if (!mixed && !backwards) {
    EXPECT_EQ(h.acquire_at_cycle_boundary().tail, static_cast<float>(accepted));
    EXPECT_EQ(refused, accepted / 5);
  }
  EXPECT_FALSE(mixed) << "the loop saw a half-written set";
  EXPECT_FALSE(backwards) << "the loop saw an older set after a newer one";
  EXPECT_EQ(h.commit_count(), accepted);
  std::printf("handover: %u commits (+%u refused), %llu reader cycles, %llu set changes seen\n", accepted, refused,
              static_cast<unsigned long long>(cycles), static_cast<unsigned long long>(changes));
  EXPECT_GE(accepted, kCommits);
  EXPECT_TRUE(changes >= kChanges || accepted == kMaxCommits);
}

}  // namespace
