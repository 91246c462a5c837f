// Teleoperation from a live glove (host_tools/glove/live_source.hpp, issue
// 11): the simulated glove on a pseudo-terminal, read by the GloveReader,
// drives the simulated hand paced in real time (the glove has its own
// clock). Mid-session the glove is unplugged ('e' 'g' records) or stalls
// (no records): every finger must be idle within the stall timeout + 10 ms
// of the last sample. About 1.5 s of wall time per case.
#include <gtest/gtest.h>

#include "board/sim_hand/sim_hand.hpp"
#include "host_tools/bus/sim_hand_bus.hpp"
#include "host_tools/canopen/finger_move.hpp"
#include "host_tools/glove/live_source.hpp"
#include "host_tools/glove/sim_glove.hpp"
#include "host_tools/glove/teleop_synthetic.hpp"

namespace phalanx::glove {
namespace {

constexpr std::size_t kSamplesBeforeFault = 50;  // 0.5 s of glove at 100 Hz
constexpr double kStopSlackS = 0.010;            // the bound: stall timeout + 10 ms
// Longer than the default 50 ms: on a loaded 2-core host the glove's and the
// reader's threads can be descheduled for tens of ms, which would end the
// session as a stall before the fault under test.
constexpr float kStallTimeoutS = 0.2F;

enum class Fault { unplug, stall };

struct LiveRun {
  TeleopResult result;
  std::vector<firmware::Mode> modes_after;
  std::size_t samples_at_fault = 0;
};

LiveRun run_live(Fault fault) {
  SimGlove sim(SimGloveConfig{}, synthetic_signal());
  EXPECT_EQ(sim.start(), "");
  ReaderConfig rc;
  rc.path = sim.device();
  GloveReader reader(rc);
  EXPECT_EQ(reader.connect(), "");

  board::sim_hand::SimHandOptions o;
  host::SimHandBus bus(o, true);
  std::vector<TeleopFinger> fingers;
  for (const auto& f : o.hand.fingers) fingers.push_back({f.name, f.node});
  const HandRanges ranges = default_ranges();
  LiveRun run;
  TeleopOptions opt;
  opt.shaping.stall_timeout = kStallTimeoutS;
  opt.on_references = [&](const HandJoints& /*sent*/) {
    if (++run.samples_at_fault != kSamplesBeforeFault) return;
    if (fault == Fault::unplug) sim.set_unplugged(true);
    if (fault == Fault::stall) sim.set_stalled(true);
  };
  TeleopSession session(bus, fingers, nominal_map(ranges), ranges, opt);
  BusReferenceSink sink(bus, nodes_of(fingers), session.ranges());
  LiveSource source(reader);
  run.result = session.run(source, sink);
  source.stop();
  reader.close();
  sim.stop();
  for (const auto& f : o.hand.fingers) run.modes_after.push_back(host::read_finger_state(bus, f.node).mode);
  return run;
}

void expect_safe_stop(const LiveRun& run, const std::string& reason_part) {
  const TeleopResult& r = run.result;
  ASSERT_TRUE(r.failure.empty()) << r.failure;
  EXPECT_NE(r.stop_reason.find(reason_part), std::string::npos) << r.stop_reason;
  EXPECT_GE(r.samples, kSamplesBeforeFault);
  EXPECT_TRUE(r.idle_at_end);
  const double bound = static_cast<double>(kStallTimeoutS) + kStopSlackS;
  std::printf("%s: %zu samples, idle %.1f ms after the last sample (bound %.1f ms), latency p50 %.3f ms\n",
              r.stop_reason.c_str(), r.samples, r.stop_after_last_sample_s * 1e3, bound * 1e3,
              r.latency.percentile(50.0) * 1e-3);
  ::testing::Test::RecordProperty("stop_after_last_sample_us", static_cast<int>(r.stop_after_last_sample_s * 1e6));
  EXPECT_LE(r.stop_after_last_sample_s, bound);
  for (const firmware::Mode mode : run.modes_after) EXPECT_EQ(mode, firmware::Mode::idle);
}

TEST(TeleopLive, UnpluggedGloveStopsEveryFingerWithinTheStallTimeout) {
  expect_safe_stop(run_live(Fault::unplug), "unplugged");
}

TEST(TeleopLive, StalledLiveGloveStopsEveryFingerWithinTheStallTimeout) {
  expect_safe_stop(run_live(Fault::stall), "stalled");
}

}  // namespace
}  // namespace phalanx::glove
