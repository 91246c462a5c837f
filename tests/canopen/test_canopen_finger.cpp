// The finger node end to end (firmware/canopen/canopen_finger.hpp) on the
// simulated plant: exact frames of boot-up, heartbeat, NMT, SDO (through the
// real SdoServer), PDOs, SYNC and EMCY, with the loop running.
#include "firmware/canopen/canopen_finger.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "board/host_sim/host_sim.hpp"
#include "canopen_test_support.hpp"

namespace {

using namespace phalanx::canopen;
using namespace phalanx::canopen::test;
using phalanx::board::host_sim::HostSim;
using phalanx::drivers::CanFrame;
using phalanx::firmware::Mode;
using Finger = CanopenFinger<HostSim::App, HostSim::Store>;

class Node : public ::testing::Test {
 protected:
  void SetUp() override {
    boot_ = sim_.boot();
    make();
  }
  void make() {
    node_ = std::make_unique<Finger>(config_, sim_.app(), sim_.parameter_store(), boot_);
    node_->start(now(), sink_);
  }
  std::uint32_t now() { return static_cast<std::uint32_t>(sim_.io().time_us()); }
  void send(const CanFrame& f) { node_->on_frame(f, now(), sink_); }
  // Runs the loop for `ms` cycles (1 kHz), polling the node after each.
  void run_ms(int ms) {
    for (int i = 0; i < ms; ++i) {
      sim_.cycle();
      node_->poll(now(), sink_);
    }
  }
  std::vector<std::string> frames_with_id(std::uint32_t id) {
    std::vector<std::string> out;
    for (const auto& f : sink_.frames)
      if (f.id == id) out.push_back(to_text(f));
    return out;
  }
  std::size_t count(std::uint32_t id) { return frames_with_id(id).size(); }
  // Expedited SDO, the frames of CiA 301 7.2.4.3.
  std::string sdo_upload(std::uint16_t index, std::uint8_t sub) {
    sink_.frames.clear();
    send(
        frame(0x601, {0x40, static_cast<std::uint8_t>(index), static_cast<std::uint8_t>(index >> 8), sub, 0, 0, 0, 0}));
    return sink_.frames.size() == 1 ? to_text(sink_.frames[0]) : "none";
  }
  std::string sdo_download(std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t n) {
    sink_.frames.clear();
    const auto cs = static_cast<std::uint8_t>(0x23U | ((4U - n) << 2U));
    send(frame(0x601, {cs, static_cast<std::uint8_t>(index), static_cast<std::uint8_t>(index >> 8), sub,
                       static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
                       static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 24)}));
    return sink_.frames.size() == 1 ? to_text(sink_.frames[0]) : "none";
  }
  void nmt(std::uint8_t cs, std::uint8_t node = 1) { send(frame(0x000, {cs, node})); }

  HostSim sim_{};
  phalanx::firmware::BootReport boot_{};
  CanopenNodeConfig config_{};
  std::unique_ptr<Finger> node_;
  RecordingSink sink_;
};

TEST_F(Node, BootUpThenHeartbeatPreOperationalWithoutPdos) {
  EXPECT_EQ(to_text(sink_.frames), (std::vector<std::string>{"701: 00"}));
  EXPECT_EQ(node_->state(), NmtState::pre_operational);
  sink_.frames.clear();
  run_ms(300);
  EXPECT_EQ(to_text(sink_.frames), (std::vector<std::string>{"701: 7F", "701: 7F", "701: 7F"}));
}

TEST_F(Node, OperationalSendsTheTpdosAtTheirEventTimes) {
  sink_.frames.clear();
  nmt(0x01);
  EXPECT_EQ(node_->state(), NmtState::operational);
  run_ms(80);
  EXPECT_EQ(count(0x181), 8U);
  EXPECT_EQ(count(0x281), 2U);
  EXPECT_EQ(count(0x381), 2U);
  EXPECT_EQ(count(0x481), 0U);  // FD only
  // TPDO1 = the telemetry snapshot, scaled
  const auto& t = sim_.app().telemetry();
  CanFrame expect{};
  expect.id = 0x181;
  expect.len = 8;
  pdo::TelemetryValues v{};
  for (int i = 0; i < 3; ++i) v.q[static_cast<std::size_t>(i)] = t.m.q(i);
  v.mode = static_cast<std::uint8_t>(Mode::idle);
  pdo::pack(pdo::kPdos[0], v, std::span<std::uint8_t>(expect.data.data(), 8));
  EXPECT_EQ(frames_with_id(0x181).back(), to_text(expect));
  run_ms(20);
  EXPECT_EQ(count(0x701), 1U);
  EXPECT_EQ(frames_with_id(0x701).back(), "701: 05");
}

TEST_F(Node, StoppedServesOnlyNmtAndHeartbeat) {
  nmt(0x01);
  nmt(0x02);
  EXPECT_EQ(node_->state(), NmtState::stopped);
  sink_.frames.clear();
  EXPECT_EQ(sdo_upload(0x1000, 0), "none");
  send(frame(0x301, {0x02}));  // RPDO2 run: ignored
  run_ms(100);
  EXPECT_EQ(to_text(sink_.frames), (std::vector<std::string>{"701: 04"}));
  EXPECT_EQ(sim_.app().mode(), Mode::idle);
  nmt(0x01, 0);  // start, to all nodes
  EXPECT_EQ(node_->state(), NmtState::operational);
  nmt(0x80, 0);
  EXPECT_EQ(node_->state(), NmtState::pre_operational);
  nmt(0x02, 2);  // another node
  EXPECT_EQ(node_->state(), NmtState::pre_operational);
}

TEST_F(Node, SdoThroughTheServer) {
  EXPECT_EQ(sdo_upload(0x1000, 0), "581: 43 00 10 00 00 00 00 00");
  EXPECT_EQ(sdo_upload(0x1017, 0), "581: 4B 17 10 00 64 00 00 00");
  EXPECT_EQ(sdo_upload(0x1018, 2), "581: 43 18 10 02 01 00 00 00");
  static_assert(phalanx::firmware::kFirmwareParamsSchema == 6, "the schema byte below");
  EXPECT_EQ(sdo_upload(0x2100, 7), "581: 4B 00 21 07 06 00 00 00");
  EXPECT_EQ(sdo_upload(0x1002, 0), "581: 80 02 10 00 00 00 02 06");          // no_object
  EXPECT_EQ(sdo_download(0x1000, 0, 1, 4), "581: 80 00 10 00 02 00 01 06");  // read_only
  // a parameter out of range: value_too_high 0x06090031
  const ParamEntry& rate = *FingerParameterObjects::find(0x2011, 1);
  EXPECT_EQ(sdo_download(rate.index, rate.sub, 0x471C4000U /* 40000 Hz */, 4), "581: 80 11 20 01 31 00 09 06");
  EXPECT_EQ(sdo_download(rate.index, rate.sub, 0x43FA0000U /* 500 Hz */, 4), "581: 60 11 20 01 00 00 00 00");
  // commit refused: sample_period no longer 1 / rate -> 0x08000020
  EXPECT_EQ(sdo_download(0x2100, 1, 1, 1), "581: 80 00 21 01 20 00 00 08");
  EXPECT_EQ(sdo_upload(0x2100, 2), "581: 4F 00 21 02 06 00 00 00");
  // segmented upload of the image: initiate response with its size
  const auto size = static_cast<std::uint32_t>(phalanx::firmware::image_size_v<phalanx::firmware::FirmwareParams>);
  CanFrame expect = frame(
      0x581, {0x41, 0x01, 0x21, 0x00, static_cast<std::uint8_t>(size), static_cast<std::uint8_t>(size >> 8), 0, 0});
  EXPECT_EQ(sdo_upload(0x2101, 0), to_text(expect));
}

TEST_F(Node, ResetCommunicationRestoresDefaultsAndSendsBootUp) {
  EXPECT_EQ(sdo_download(0x1017, 0, 20, 2), "581: 60 17 10 00 00 00 00 00");
  EXPECT_EQ(sdo_download(0x1800, 2, 1, 1), "581: 60 00 18 02 00 00 00 00");
  nmt(0x01);
  sink_.frames.clear();
  nmt(0x82);
  EXPECT_EQ(to_text(sink_.frames), (std::vector<std::string>{"701: 00"}));
  EXPECT_EQ(node_->state(), NmtState::pre_operational);
  EXPECT_EQ(sdo_upload(0x1017, 0), "581: 4B 17 10 00 64 00 00 00");
  EXPECT_EQ(sdo_upload(0x1800, 2), "581: 4F 00 18 02 FE 00 00 00");
  EXPECT_FALSE(node_->reset_node_requested());
}

TEST_F(Node, SyncDrivesSynchronousTpdos) {
  EXPECT_EQ(sdo_download(0x1800, 2, 2, 1), "581: 60 00 18 02 00 00 00 00");  // TPDO1 every 2nd SYNC
  nmt(0x01);
  sink_.frames.clear();
  send(frame(0x080, {}));  // SYNC
  EXPECT_EQ(count(0x181), 0U);
  send(frame(0x080, {}));
  EXPECT_EQ(count(0x181), 1U);
  send(frame(0x080, {}));
  send(frame(0x080, {}));
  EXPECT_EQ(count(0x181), 2U);
  run_ms(50);
  EXPECT_EQ(count(0x181), 2U);  // not on the timer
}

TEST_F(Node, RpdosCommandTheFingerAndSetTheReferenceScaled) {
  sim_.set_keepalive(1);
  nmt(0x01);
  send(frame(0x301, {0x02}));  // run
  run_ms(2);
  ASSERT_EQ(sim_.app().mode(), Mode::run);
  sink_.frames.clear();
  // 0.5 rad, 0.01 rad, 0.6545 rad: 5000, 100, 6545
  send(frame(0x201, {0x88, 0x13, 0x64, 0x00, 0x91, 0x19}));
  EXPECT_EQ(node_->dictionary().last_command_result(), phalanx::firmware::CommandError::ok);
  // A step command is ramped at limits.velocity_max (finger_app.hpp, "Reference
  // shaping"): dist 0.15 rad from the start pose in 25 cycles, then exactly the command.
  run_ms(30);
  EXPECT_NEAR(sim_.app().reference().theta(0), 0.5F, 1e-6F);
  EXPECT_NEAR(sim_.app().reference().theta(1), 0.01F, 1e-6F);
  EXPECT_NEAR(sim_.app().reference().theta(2), 0.6545F, 1e-6F);
  run_ms(20);
  const auto t1 = frames_with_id(0x181);
  ASSERT_GE(t1.size(), 2U);
  // status: outputs enabled, a reference accepted since the previous TPDO1 (first one only)
  EXPECT_EQ(t1[0].substr(t1[0].size() - 5), "02 05");
  EXPECT_EQ(t1[1].substr(t1[1].size() - 5), "02 01");
  // a reference out of range is refused, and counted as such
  send(frame(0x201, {0x30, 0x75, 0, 0, 0, 0}));  // 3.0 rad dist
  EXPECT_EQ(node_->dictionary().last_command_result(), phalanx::firmware::CommandError::reference_out_of_range);
  // a short RPDO: EMCY 0x8210
  sink_.frames.clear();
  send(frame(0x201, {0x30, 0x75}));
  EXPECT_EQ(frames_with_id(0x081), (std::vector<std::string>{"081: 10 82 11 00 00 00 00 00"}));
  send(frame(0x301, {0x01}));  // idle
  run_ms(1);
  EXPECT_EQ(sim_.app().mode(), Mode::idle);
}

TEST_F(Node, EmcyWhenAFaultIsLatchedAndWhenItIsCleared) {
  nmt(0x01);
  send(frame(0x301, {0x02}));  // run, and then no more commands: heartbeat timeout
  run_ms(60);
  ASSERT_EQ(sim_.app().mode(), Mode::fault);
  EXPECT_EQ(frames_with_id(0x081), (std::vector<std::string>{"081: 30 81 11 01 00 00 00 00"}));
  EXPECT_EQ(sdo_upload(0x1001, 0), "581: 4F 01 10 00 11 00 00 00");
  sink_.frames.clear();
  send(frame(0x301, {0x80}));  // clear fault
  run_ms(2);
  EXPECT_EQ(sim_.app().mode(), Mode::idle);
  EXPECT_EQ(frames_with_id(0x081), (std::vector<std::string>{"081: 00 00 00 00 00 00 00 00"}));
  EXPECT_EQ(sdo_upload(0x1001, 0), "581: 4F 01 10 00 00 00 00 00");
}

TEST_F(Node, LeavingOperationalWhileRunningGoesIdle) {
  sim_.set_keepalive(1);
  nmt(0x01);
  send(frame(0x301, {0x02}));
  run_ms(2);
  ASSERT_EQ(sim_.app().mode(), Mode::run);
  nmt(0x80);
  run_ms(1);
  EXPECT_EQ(sim_.app().mode(), Mode::idle);
}

TEST_F(Node, ResetNodeIsLeftToTheBoardWhichRebootsWithTheStoredSet) {
  const ParamEntry& tmax = *FingerParameterObjects::find(0x2010, 12);
  ASSERT_EQ(FingerParameterObjects::name(tmax), "safety.temperature_max");
  EXPECT_EQ(sdo_download(tmax.index, tmax.sub, 0x428C0000U /* 70 */, 4), "581: 60 10 20 0C 00 00 00 00");
  EXPECT_EQ(sdo_download(0x2100, 1, 1, 1), "581: 60 00 21 01 00 00 00 00");
  EXPECT_EQ(sdo_download(0x1010, 1, kSaveSignature, 4), "581: 60 10 10 01 00 00 00 00");
  sink_.frames.clear();
  nmt(0x81);
  EXPECT_TRUE(node_->reset_node_requested());
  EXPECT_EQ(sdo_upload(0x1000, 0), "none");
  // the board: power cycle, a new node
  node_.reset();
  boot_ = sim_.power_cycle();
  sink_.frames.clear();
  make();
  EXPECT_EQ(to_text(sink_.frames), (std::vector<std::string>{"701: 00"}));
  EXPECT_EQ(sdo_upload(tmax.index, tmax.sub), "581: 43 10 20 0C 00 00 8C 42");
  EXPECT_EQ(sim_.app().active_parameters().safety.temperature_max, 70.0F);
}

TEST_F(Node, BootUpIsRetriedWhenTheBusIsFull) {
  node_.reset();
  sink_.frames.clear();
  sink_.accept = false;
  make();
  sink_.accept = true;
  run_ms(1);
  EXPECT_EQ(to_text(sink_.frames), (std::vector<std::string>{"701: 00"}));
}

}  // namespace
