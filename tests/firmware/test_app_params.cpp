// Parameter sets and the running application: a committed set is applied at
// a cycle boundary, whole; boot takes the stored set from the emulated flash.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "app_test_support.hpp"

namespace phalanx::test {
namespace {

/// A valid set tagged with n in several fields of different blocks.
FirmwareParams tagged(int n) {
  FirmwareParams p{};
  const float f = static_cast<float>(n % 50);
  p.safety.heartbeat_timeout = 0.5F + 0.001F * f;  // long: the reader thread runs without heartbeats
  p.safety.temperature_max = 60.0F + f;
  p.controller.limits.velocity_max = 5.0F + 0.01F * f;
  p.identify.search_velocity = 0.2F + 0.01F * f;
  p.controller.pd.base.kp = 3.0F + f;
  return p;
}
int tag_of(const FirmwareParams& p) { return static_cast<int>(p.safety.temperature_max - 60.0F + 0.5F); }
bool consistent(const FirmwareParams& p) {
  const int n = tag_of(p);
  return image_of(p) == image_of(tagged(n));
}

TEST(AppParamsRuntime, CommitWhileRunningIsAppliedAtTheNextCycleBoundary) {
  HostSim sim;
  boot_to_idle(sim);
  sim.set_keepalive(5);
  ASSERT_TRUE(sim.submit(Command::set_mode(Mode::run)).ok());
  sim.run(20);
  const auto applied = sim.app().status().params_applied;
  FirmwareParams p{};
  p.safety.heartbeat_timeout = 0.035F;
  ASSERT_TRUE(sim.commit(p).ok());
  // Not yet: the loop has not reached a boundary.
  EXPECT_EQ(image_of(sim.app().active_parameters()), image_of(FirmwareParams{}));
  EXPECT_EQ(sim.app().safety().heartbeat_cycles(), 20U);
  sim.cycle();
  EXPECT_EQ(image_of(sim.app().active_parameters()), image_of(p));
  EXPECT_EQ(sim.app().safety().heartbeat_cycles(), 35U);
  EXPECT_EQ(sim.app().status().params_applied, applied + 1U);
  EXPECT_EQ(sim.app().mode(), Mode::run);  // the controller continues
}

TEST(AppParamsRuntime, RefusedSetChangesNothing) {
  HostSim sim;
  boot_to_idle(sim);
  FirmwareParams p{};
  p.safety.heartbeat_timeout = 5.0F;  // above its maximum
  const auto r = sim.commit(p);
  EXPECT_EQ(r.error, firmware::ParamError::out_of_range);
  EXPECT_EQ(r.field, "heartbeat_timeout");
  p = FirmwareParams{};
  p.loop.rate_hz = 5000.0F;  // controller.sample_period not following
  EXPECT_EQ(sim.commit(p).error, firmware::ParamError::invalid);
  sim.run(2);
  EXPECT_EQ(image_of(sim.app().active_parameters()), image_of(FirmwareParams{}));
  EXPECT_EQ(sim.app().status().params_applied, 1U);
}

TEST(AppParamsRuntime, RateChangeAtRunTimeReprogramsTheLoop) {
  HostSim sim;
  boot_to_idle(sim);
  ASSERT_EQ(sim.io().period_us(), 1000U);
  ASSERT_TRUE(sim.commit(firmware::params_at_rate(FirmwareParams{}, 4000.0F)).ok());
  sim.cycle();
  EXPECT_EQ(sim.io().period_us(), 250U);
  EXPECT_EQ(sim.app().period_us(), 250U);
}

// A writer thread commits numbered sets as fast as it can while the loop
// runs: every cycle sees one whole set (all tagged fields from the same n).
TEST(AppParamsRuntime, ConcurrentCommitsAreNeverSeenHalfWritten) {
  HostSim sim;
  boot_to_idle(sim);
  ASSERT_TRUE(sim.commit(tagged(0)).ok());
  sim.cycle();
  std::atomic<bool> stop{false};
  std::atomic<int> commits{0};
  // Commits only through the hand-over (the command side); the loop below is
  // the only reader.
  auto& handover = sim.app().parameters();
  std::thread writer([&] {
    int n = 1;
    while (!stop.load(std::memory_order_relaxed)) {
      handover.staging() = tagged(n++);
      if (handover.commit().ok()) commits.fetch_add(1, std::memory_order_relaxed);
    }
  });
  int changes = 0;
  int last = tag_of(sim.app().active_parameters());
  for (int k = 0; k < 20000; ++k) {
    sim.cycle();
    const FirmwareParams& active = sim.app().active_parameters();
    ASSERT_TRUE(consistent(active)) << "cycle " << k;
    // What the loop applied is what it holds: the safety monitor's timing.
    ASSERT_EQ(sim.app().safety().heartbeat_cycles(), firmware::cycles_for(active.safety.heartbeat_timeout, 1.0e-3F, 1));
    if (tag_of(active) != last) ++changes;
    last = tag_of(active);
  }
  stop = true;
  writer.join();
  EXPECT_GT(commits.load(), 100);
  EXPECT_GT(changes, 10);
  EXPECT_EQ(sim.app().fault(), FaultReason::none);
}

TEST(AppParamsBoot, BootPicksTheStoredSet) {
  HostSim sim;
  auto report = sim.boot();
  EXPECT_EQ(report.source, firmware::BootSource::defaults);
  FirmwareParams p = firmware::params_at_rate(FirmwareParams{}, 2000.0F);
  p.safety.heartbeat_timeout = 0.04F;
  p.controller.kind = control::ControllerKind::pd;
  ASSERT_TRUE(sim.store(p).ok());
  report = sim.power_cycle();
  EXPECT_NE(report.source, firmware::BootSource::defaults);
  EXPECT_EQ(image_of(sim.app().active_parameters()), image_of(p));
  EXPECT_EQ(sim.io().period_us(), 500U);
  EXPECT_EQ(sim.app().safety().heartbeat_cycles(), 80U);
  EXPECT_EQ(sim.app().mode(), Mode::idle);

  // A newer set, then a power cut during the store of a third: boot keeps
  // the newer one.
  FirmwareParams q = p;
  q.safety.heartbeat_timeout = 0.03F;
  ASSERT_TRUE(sim.store(q).ok());
  FirmwareParams r = q;
  r.safety.heartbeat_timeout = 0.025F;
  sim.flash().arm_power_cut(2);
  EXPECT_FALSE(sim.store(r).ok());
  report = sim.power_cycle();
  EXPECT_EQ(image_of(sim.app().active_parameters()), image_of(q));
  EXPECT_EQ(sim.app().safety().heartbeat_cycles(), 60U);
}

TEST(AppParamsBoot, CorruptNewestSlotFallsBackToTheOlder) {
  HostSim sim;
  (void)sim.boot();
  FirmwareParams p{};
  p.safety.temperature_max = 70.0F;
  ASSERT_TRUE(sim.store(p).ok());
  FirmwareParams q{};
  q.safety.temperature_max = 75.0F;
  const auto s = sim.store(q);
  ASSERT_TRUE(s.ok());
  // Flip a payload bit of the newest slot.
  const std::size_t base = sim.parameter_store().slot_base(s.slot);
  sim.flash().flip_bits(base + firmware::kSlotPayloadOffset + 3, 0x10);
  const auto report = sim.power_cycle();
  EXPECT_TRUE(report.fell_back);
  EXPECT_EQ(image_of(sim.app().active_parameters()), image_of(p));
}

}  // namespace
}  // namespace phalanx::test
