// IWDG: prescaler/reload computation and the key sequence.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "drivers/watchdog/iwdg.hpp"

using namespace phalanx::drivers::watchdog;

namespace {
struct Write {
  int reg;
  std::uint32_t value;
  bool operator==(const Write&) const = default;
};
struct Log {
  std::vector<Write> writes;
};
struct Reg {
  Log* log;
  int id;
  std::uint32_t v = 0;
  operator std::uint32_t() const { return v; }
  Reg& operator=(std::uint32_t x) {
    v = x;
    log->writes.push_back({id, x});
    return *this;
  }
};
struct FakeIwdg {
  Log log;
  Reg KR{&log, 0}, PR{&log, 1}, RLR{&log, 2}, SR{&log, 3}, WINR{&log, 4};
};
}  // namespace

TEST(Iwdg, Timing) {
  const IwdgTiming t50 = compute_iwdg(50);  // 1600 LSI ticks: /4 -> 400
  ASSERT_TRUE(t50.ok);
  EXPECT_EQ(t50.pr, 0u);
  EXPECT_EQ(t50.rlr, 399u);
  const IwdgTiming t2s = compute_iwdg(2000);  // 64000 ticks: /16 -> 4000
  EXPECT_EQ(t2s.pr, 2u);
  EXPECT_EQ(t2s.rlr, 3999u);
  EXPECT_TRUE(compute_iwdg(32000).ok);   // /256 x 4000
  EXPECT_FALSE(compute_iwdg(40000).ok);  // > 32.8 s
  EXPECT_FALSE(compute_iwdg(0).ok);
}

TEST(Iwdg, StartKeySequenceThenReload) {
  FakeIwdg f;
  Iwdg<FakeIwdg> w(f);
  ASSERT_TRUE(w.start(50));
  const std::vector<Write> expected{{0, 0xCCCC}, {0, 0x5555}, {1, 0}, {2, 399}, {0, 0xAAAA}};
  EXPECT_EQ(f.log.writes, expected);
  f.log.writes.clear();
  w.kick();
  EXPECT_EQ(f.log.writes, (std::vector<Write>{{0, 0xAAAA}}));
}

TEST(Iwdg, RealRegisterLayoutBuilds) {
  IwdgRegisters r{};
  Iwdg<> w(r);
  ASSERT_TRUE(w.start(100));
  EXPECT_EQ(r.KR, 0xAAAAu);
  EXPECT_EQ(r.RLR, 799u);
}
