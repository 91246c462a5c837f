// The glove station on DDS (issue 12, `glove teleop --dds`), in one process
// on a domain of its own: a TeleopStation publishes mapped glove angles, a
// DdsBridge on the simulated hand (paced to the wall clock) shapes them.
//   - the references the bridge sends are what local teleoperation's
//     ReferenceShaper makes of the same samples at the same times (clamp,
//     low-pass, rate limit), to 1e-9 rad; samples beyond the ranges are
//     clamped, never refused;
//   - a station that stops publishing leaves every finger idle (RPDO2 idle on
//     the bus) within teleop_stall_timeout + 2 loop periods of bus time;
//   - a hand without the glove's five fingers is refused by name.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "firmware/canopen/pdo_layout.hpp"
#include "host_tools/bridge/bridge_error.hpp"
#include "host_tools/bridge/dds_bridge.hpp"
#include "host_tools/bridge/teleop_station.hpp"
#include "host_tools/bridge/topics.hpp"
#include "host_tools/bus/sim_hand_bus.hpp"
#include "host_tools/glove/teleop_shaping.hpp"

namespace {

namespace bridge = phalanx::bridge;
namespace glove = phalanx::glove;
namespace pdo = phalanx::canopen::pdo;

// Domains of their own (ctest runs the tests of this file in parallel).
constexpr std::uint32_t kDomain = 71;
constexpr std::uint32_t kSlowDomain = 72;
// Local teleop's default is 50 ms; a loaded 2-core CI host can deschedule
// this process that long between two samples (the stream would be stopped
// and restarted, correctly, but then the comparison means nothing): 300 ms.
constexpr float kStall = 0.3F;

struct Rig {
  explicit Rig(std::uint32_t domain = kDomain)
      : bus(phalanx::board::sim_hand::SimHandOptions{}, true), b(bus, bus.hand().options().hand, options(domain)) {
    b.link().set_tap([this](const phalanx::drivers::CanFrame& f, bool sent) {
      if (sent && (f.id & 0x780U) == 0x300U && f.len == 1 && f.data[0] == pdo::kCommandIdle) {
        ++idle_frames;
        idle_at = seconds();
      }
    });
    b.prepare();
  }
  static bridge::BridgeOptions options(std::uint32_t domain) {
    bridge::BridgeOptions o;
    o.hand_name = "teleop_test";
    o.domain = domain;
    o.params.teleop_stall_timeout = kStall;
    return o;
  }
  double seconds() { return static_cast<double>(bus.now().count()) * 1e-6; }
  phalanx::host::SimHandBus bus;
  bridge::DdsBridge b;
  int idle_frames = 0;
  double idle_at = -1.0;
};

TEST(BridgeTeleop, ShapesAsLocalTeleopAndIdlesAfterTheStallTimeout) {
  Rig rig;
  bridge::TeleopStationOptions so;
  so.hand_name = "teleop_test";
  so.domain = kDomain;
  so.station = "glove_pc";
  bridge::TeleopStation station(rig.bus.hand().options().hand, so);
  // The station waits for the bridge's status to count its writer: the bridge
  // runs meanwhile (this thread).
  std::atomic<int> matched{-1};
  std::thread waiter([&] { matched.store(station.wait_for_bridge() ? 1 : 0); });
  while (matched.load() < 0) rig.b.step();
  waiter.join();
  ASSERT_EQ(matched.load(), 1);

  // The ranges the bridge clamps into (the fingers' committed ones), in glove order.
  const bridge::JointMap& jm = rig.b.joints();
  glove::HandRanges ranges{};
  for (std::size_t j = 0; j < jm.size(); ++j) {
    const auto& s = jm.slot(j);
    const auto& r = rig.b.link().fingers()[s.finger].ranges;
    ranges[s.finger][s.axis] = {r.lo[s.axis], r.hi[s.axis]};
  }
  const glove::HandMap map = glove::nominal_map(ranges);
  glove::ReferenceShaper local(map, ranges, bridge::BridgeParams{}.teleop_shaping());

  // The stream starts from references the test knows: one joint command of
  // the same station (mid-range everywhere) puts the fingers in run there.
  {
    const auto names = bridge::topic_names("teleop_test");
    const dds_entity_t p = dds_create_participant(kDomain, nullptr, nullptr);
    const dds_entity_t t =
        dds_create_topic(p, bridge::ros::kFloat64MultiArrayDesc, names.joint_commands.c_str(), nullptr, nullptr);
    const bridge::Qos qos = bridge::command_writer_qos(0.05);
    const dds_entity_t w = dds_create_writer(p, t, qos.get(), nullptr);
    for (int i = 0; i < 5000; ++i) {
      dds_publication_matched_status_t st{};
      if (dds_get_publication_matched_status(w, &st) >= 0 && st.current_count > 0) break;
      rig.b.step();
    }
    std::vector<double> mid(jm.size());
    glove::HandJoints present{};
    for (std::size_t j = 0; j < jm.size(); ++j) {
      const auto& s = jm.slot(j);
      mid[j] = 0.5 * (ranges[s.finger][s.axis].lo + ranges[s.finger][s.axis].hi);
      present[s.finger][s.axis] = mid[j];
    }
    std::string label = "station/glove_pc";
    bridge::ros::MultiArrayDimension dim{label.data(), static_cast<std::uint32_t>(mid.size()), 1};
    bridge::ros::Float64MultiArray m{};
    bridge::ros::lend(m.layout.dim, std::span<bridge::ros::MultiArrayDimension>(&dim, 1));
    bridge::ros::lend(m.data, std::span<double>(mid));
    // Written more than once: the bridge's reader may match this writer after the first.
    for (int i = 0; i < 400 && rig.b.stats().commands_accepted == 0; ++i) {
      if (i % 20 == 0) dds_write(w, &m);
      rig.b.step();
    }
    ASSERT_GT(rig.b.stats().commands_accepted, 0U) << rig.b.stats().last_refusal;
    dds_delete(p);
    local.reset(present);
  }

  // 150 samples at 100 Hz: a sweep that leaves the flexion range at its top
  // (clamped) and moves faster than velocity_max at first (the approach).
  constexpr int kSamples = 150;
  const std::int64_t t0 = dds_time();
  double worst = 0.0;
  std::uint64_t accepted = rig.b.stats().commands_accepted;
  for (int k = 0; k < kSamples; ++k) {
    const std::int64_t ts = t0 + static_cast<std::int64_t>(k) * 10'000'000;
    while (dds_time() < ts) rig.b.step();
    glove::HandJoints q{};
    for (std::size_t f = 0; f < glove::kFingers; ++f) {
      const double u = static_cast<double>(k) / kSamples;
      q[f][0] = ranges[f][0].lo + (ranges[f][0].hi - ranges[f][0].lo) * u;
      q[f][1] = 0.5 * (ranges[f][1].lo + ranges[f][1].hi);
      q[f][2] = ranges[f][2].lo + (ranges[f][2].hi - ranges[f][2].lo) * (1.3 * u);  // beyond the top from 77 %
    }
    const glove::GloveSample g = glove::sample_for(map, q, static_cast<std::uint64_t>(ts / 1000));
    const glove::HandJoints mapped = glove::apply(map, g);
    station.publish(mapped, ts);
    const glove::HandJoints& want = local.shape(g);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (rig.b.stats().commands_accepted == accepted && std::chrono::steady_clock::now() < until) rig.b.step();
    ASSERT_EQ(rig.b.stats().commands_accepted, accepted + 1) << "sample " << k << ": " << rig.b.stats().last_refusal;
    accepted = rig.b.stats().commands_accepted;
    for (std::size_t j = 0; j < jm.size(); ++j) {
      const auto& s = jm.slot(j);
      worst = std::max(worst, std::abs(rig.b.references()[j] - want[s.finger][s.axis]));
    }
  }
  EXPECT_LT(worst, 1e-9) << "the bridge's teleop shaping differs from local teleop's";
  // And it did move: every flexion reference ended at the top of its range (clamped there).
  for (std::size_t j = 0; j < jm.size(); ++j) {
    const auto& s = jm.slot(j);
    if (s.axis == 2) {
      EXPECT_NEAR(rig.b.references()[j], ranges[s.finger][2].hi, 1e-9) << jm.names()[j];
    }
  }
  EXPECT_GT(local.clamps().samples_clamped, 0U);  // the sweep did leave the range
  EXPECT_EQ(rig.b.stats().commands_refused, 0U);
  EXPECT_EQ(rig.idle_frames, 0);

  // The station stops: every finger idle within the stall timeout (+ 2 loops).
  const double last = rig.seconds();
  const double bound = static_cast<double>(kStall) + 2.0 * static_cast<double>(bridge::BridgeParams{}.loop_period);
  while (!rig.b.idle() && rig.seconds() < last + 1.0) rig.b.step();
  ASSERT_TRUE(rig.b.idle());
  EXPECT_EQ(rig.idle_frames, 5);
  EXPECT_LE(rig.idle_at - last, bound);
  // (`last` is read after the step that took the sample: up to one loop late.)
  EXPECT_GE(rig.idle_at - last, static_cast<double>(kStall) - static_cast<double>(bridge::BridgeParams{}.loop_period));
  std::printf(
      "teleop over DDS: %d samples, worst difference to local teleop %.3g rad, idle %.1f ms after the "
      "last sample (bound %.1f ms)\n",
      kSamples, worst, (rig.idle_at - last) * 1e3, bound * 1e3);
}

// The slow values by SDO (hand_link.hpp): one read per slow_poll_period, in
// turn over the fingers' CRC, three motor temperatures and five CAN counters;
// after one round (5 x 9 x 50 ms = 2.25 s) every finger has all of them, and
// the status topic carries them.
TEST(BridgeSlowValues, TemperaturesAndCanCountersReachTheStatus) {
  Rig rig(kSlowDomain);
  const auto names = bridge::topic_names("teleop_test");
  const dds_entity_t p = dds_create_participant(kSlowDomain, nullptr, nullptr);
  const dds_entity_t t = dds_create_topic(p, bridge::ros::kDiagnosticArrayDesc, names.status.c_str(), nullptr, nullptr);
  const bridge::Qos qos = bridge::default_qos();
  const dds_entity_t r = dds_create_reader(p, t, qos.get(), nullptr);
  const double p_read = static_cast<double>(bridge::BridgeParams{}.slow_poll_period);
  const double round = p_read * static_cast<double>(bridge::kSlowValues * rig.b.link().fingers().size());
  const double t0 = rig.seconds();
  while (rig.seconds() < t0 + round + 0.6) rig.b.step();  // + one status period
  for (const bridge::FingerLink& f : rig.b.link().fingers()) {
    EXPECT_TRUE(f.poll_error.empty()) << f.name << ": " << f.poll_error;
    EXPECT_TRUE(f.have_temperature) << f.name;
    EXPECT_TRUE(f.have_can) << f.name;
    EXPECT_GE(f.slow_reads, bridge::kSlowValues) << f.name;
    for (const double c : f.temperature_c) EXPECT_NEAR(c, 25.0, 5.0) << f.name;  // the plant's ambient
    EXPECT_EQ(f.can.tec, 0U);
    EXPECT_EQ(f.can.bus_off_events, 0U);
  }
  // The last status sample: every finger's temperatures as numbers, not "-".
  std::string seen;
  int numbers = 0;
  void* buf[8] = {};
  dds_sample_info_t info[8];
  const dds_return_t n = dds_take(r, buf, info, 8, 8);
  ASSERT_GT(n, 0);
  for (dds_return_t i = 0; i < n; ++i) {
    if (!info[i].valid_data) continue;
    const auto* a = static_cast<const bridge::ros::DiagnosticArray*>(buf[i]);
    numbers = 0;
    for (std::uint32_t k = 0; k < a->status._length; ++k) {
      const auto& st = a->status._buffer[k];
      for (std::uint32_t v = 0; v < st.values._length; ++v) {
        const std::string key = st.values._buffer[v].key;
        const std::string value = st.values._buffer[v].value;
        if (key == "temperature_motor2_degC" && value != "-") ++numbers;
        if (key == "can_rec" && value == "0") ++numbers;
        if (key == "temperature_motor2_degC") seen = value;
      }
    }
  }
  dds_return_loan(r, buf, n);
  dds_delete(p);
  EXPECT_EQ(numbers, 10) << "5 fingers x (temperature, can_rec) in the last status; motor 2: " << seen;
  std::printf("slow values: one round in %.2f s of bus time; motor 2 of the little finger %s degC\n", round,
              seen.c_str());
}

TEST(BridgeTeleop, AHandWithoutTheGlovesFingersIsRefused) {
  phalanx::board::sim_hand::HandDescription hand = phalanx::board::sim_hand::default_hand();
  hand.fingers[2].name = "middle_b";
  bridge::TeleopStationOptions so;
  so.domain = kDomain;
  try {
    bridge::TeleopStation s(hand, so);
    FAIL() << "accepted";
  } catch (const bridge::BridgeError& e) {
    EXPECT_NE(std::string(e.what()).find("'middle_b' is none of the glove's"), std::string::npos) << e.what();
  }
}

}  // namespace
