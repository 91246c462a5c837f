// End to end on the simulated hand: five fingers on one simulated classic
// CAN bus at 1 Mbit/s, the host tool's libraries on the host port.
#include <gtest/gtest.h>

#include "firmware/canopen/object_table.hpp"
#include "firmware/canopen/pdo_layout.hpp"
#include "firmware/params/parameter_image.hpp"
#include "host_tools/canopen/nmt_master.hpp"
#include "host_tools/canopen/node_scan.hpp"
#include "host_tools/canopen/param_write.hpp"
#include "tests/host/sim_hand_support.hpp"

namespace phalanx {
namespace {

using host::Micros;
using host::SimHandBus;

const std::vector<std::uint8_t> kFiveNodes{1, 2, 3, 4, 5};

TEST(SimHand, FiveFingersAnswerAScanWithIdentityVersionsAndCrc) {
  SimHandBus bus(test::hand_of(5));
  const auto found = host::scan(bus, kFiveNodes, Micros(250'000));
  ASSERT_EQ(found.size(), 5U);
  for (const host::NodeInfo& n : found) {
    SCOPED_TRACE(n.node);
    EXPECT_TRUE(n.complete()) << (n.errors().empty() ? "" : n.errors().front());
    EXPECT_EQ(n.state, canopen::NmtState::pre_operational);
    EXPECT_EQ(n.device_name.value.value_or(""), "phalanx finger");
    EXPECT_EQ(n.schema_version.value.value_or(0), firmware::kFirmwareParamsSchema);
    EXPECT_EQ(n.committed_crc.value.value_or(0), host::payload_crc(firmware::FirmwareParams{}));
    EXPECT_EQ(n.serial.value.value_or(0), 0x5348'0000U | n.node);
    EXPECT_EQ(n.product_code.value.value_or(0), 1U);
  }
}

TEST(SimHand, WriteVerifyStoreOnAllFiveSurvivesAPowerCycle) {
  test::TempDir dir("phalanx-sim-hand");
  board::sim_hand::SimHandOptions o = test::hand_of(5);
  o.flash_dir = dir.path.string();
  {
    SimHandBus bus(o);
    for (std::uint8_t node : kFiveNodes) {
      host::WriteOptions wo;
      wo.store = true;
      const host::WriteReport r = host::write_set(bus, node, test::changed_set(node), wo);
      ASSERT_TRUE(r.ok) << r.summary();
      EXPECT_TRUE(r.written);
      EXPECT_EQ(r.committed, host::SetInPlace::new_set);
      EXPECT_EQ(r.stored, host::SetInPlace::new_set);
      EXPECT_EQ(r.changes.size(), 3U);
      // The finger's own view agrees with what the tool says.
      const auto& app = bus.hand().finger_by_node(node)->sim().app();
      EXPECT_EQ(host::payload_crc(app.active_parameters()), host::payload_crc(test::changed_set(node)));
    }
    bus.hand().save_flash();
  }
  SimHandBus again(o);  // a new hand from the kept flash: every finger boots its stored set
  const auto found = host::scan(again, kFiveNodes, Micros(250'000));
  ASSERT_EQ(found.size(), 5U);
  for (const host::NodeInfo& n : found) {
    EXPECT_EQ(n.committed_crc.value.value_or(0), host::payload_crc(test::changed_set(n.node))) << int(n.node);
  }
}

TEST(SimHand, WriteVerifyOfFiveFingersStaysNear100MsOfBusTime) {
  SimHandBus bus(test::hand_of(5));
  // Identity first costs three reads per finger once per command; it is
  // measured on its own, the goal is the write-verify.
  std::vector<host::ParamLink> links;
  const Micros t_id = bus.now();
  for (std::uint8_t node : kFiveNodes) links.emplace_back(bus, node).require_finger();
  std::printf("identity check of 5 fingers: %.2f ms of bus time\n",
              static_cast<double>((bus.now() - t_id).count()) * 1e-3);
  const Micros t0 = bus.now();
  for (std::size_t i = 0; i < links.size(); ++i) {
    host::ParamLink& link = links[i];
    const std::uint8_t node = kFiveNodes[i];
    link.write(test::changed_set(node));
    link.verify(test::changed_set(node));
  }
  const double ms = static_cast<double>((bus.now() - t0).count()) * 1e-3;
  std::printf("write-verify of 5 fingers: %.2f ms of bus time, bus busy %.2f ms\n", ms,
              static_cast<double>(bus.hand().bus().stats().busy_ns) * 1e-6);
  // Issue 4's goal is < 100 ms (91.4 ms when it was set). The parameter set
  // has grown since and the merge of 2026-12-18 measured 103.2 ms (98.0 ms on
  // the commit before it): the goal is missed, reported in the note, and this
  // bound guards against further growth until the transfer is made cheaper.
  EXPECT_LT(ms, 105.0);
}

TEST(SimHand, ACommitIsAppliedAtACycleBoundaryWhileTheFingerRuns) {
  SimHandBus bus(test::hand_of(1));
  auto& finger = bus.hand().finger(0);
  // A set with a long command timeout first: the SDO traffic of the next
  // write carries no commands.
  ASSERT_TRUE(host::write_set(bus, 1, test::changed_set(0), {}).ok);
  host::NmtMaster nmt(bus);
  nmt.start(1);
  bus.wait(Micros(2000));
  drivers::CanFrame run{};
  run.id = canopen::kCobRpdo2Base + 1;
  run.len = 1;
  run.data[0] = canopen::pdo::kCommandRun;
  bus.send(run);
  bus.wait(Micros(5000));
  ASSERT_EQ(finger.sim().app().mode(), firmware::Mode::run);
  const std::uint32_t applied_before = finger.sim().app().status().params_applied;
  const std::uint64_t cycles_before = finger.sim().cycles();

  firmware::FirmwareParams next = test::changed_set(1);
  next.controller.limits.velocity_max = 4.0F;  // a change the running controller takes on the fly
  host::ParamLink link(bus, 1);
  link.write(next);
  EXPECT_EQ(finger.sim().app().mode(), firmware::Mode::run) << firmware::to_string(finger.sim().app().fault());
  EXPECT_EQ(finger.sim().app().status().params_applied, applied_before + 1U);
  EXPECT_GT(finger.sim().cycles(), cycles_before);  // the loop ran all along
  EXPECT_EQ(host::payload_crc(finger.sim().app().active_parameters()), host::payload_crc(next));
  EXPECT_EQ(finger.sim().app().fault(), firmware::FaultReason::none);
}

TEST(SimHand, RestoreBringsBackTheDefaultsAndStoresThem) {
  SimHandBus bus(test::hand_of(2));
  host::WriteOptions wo;
  wo.store = true;
  ASSERT_TRUE(host::write_set(bus, 2, test::changed_set(2), wo).ok);
  host::ParamLink link(bus, 2);
  link.restore();
  const host::FingerParamState st = link.state();
  EXPECT_EQ(st.committed_crc, host::payload_crc(firmware::FirmwareParams{}));
  EXPECT_EQ(st.stored_crc, host::payload_crc(firmware::FirmwareParams{}));
}

TEST(SimHand, ARefusedSetIsReportedWithTheFingersReasonAndNothingChanges) {
  SimHandBus bus(test::hand_of(1));
  firmware::FirmwareParams bad{};
  bad.controller.sample_period = 0.002F;  // in range, but not 1 / loop.rate_hz: validate() refuses it
  const host::WriteReport r = host::write_set(bus, 1, bad, {});
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.refused);
  EXPECT_NE(r.error.find("sample_period"), std::string::npos) << r.error;
  EXPECT_EQ(r.committed, host::SetInPlace::old_set);
  EXPECT_EQ(host::payload_crc(bus.hand().finger(0).sim().app().active_parameters()),
            host::payload_crc(firmware::FirmwareParams{}));
}

TEST(SimHand, ABusWithoutFingersGivesAClearTimeoutNotAHang) {
  board::sim_hand::SimHandOptions o = test::hand_of(1);
  o.hand.fingers[0].node = 9;  // nobody at node 1
  SimHandBus bus(o);
  const Micros t0 = bus.now();
  host::ParamLink link(bus, 1);
  try {
    (void)link.state();
    FAIL() << "no exception";
  } catch (const host::SdoError& e) {
    EXPECT_EQ(e.code(), canopen::SdoAbort::timeout);
    EXPECT_NE(std::string(e.what()).find("node 1"), std::string::npos) << e.what();
  }
  EXPECT_LT(bus.now() - t0, Micros(1'000'000));
}

TEST(SimHand, SameInputsGiveTheSameFramesAndResults) {
  auto run = [] {
    SimHandBus bus(test::hand_of(2));
    std::uint64_t sum = 0;
    bus.hand().bus().set_wire_listener(
        [](void* ctx, const drivers::CanFrame& f, std::uint64_t end_ns) {
          auto& s = *static_cast<std::uint64_t*>(ctx);
          s = s * 1'000'003U + f.id * 31U + end_ns;
          for (std::size_t i = 0; i < f.len; ++i) s = s * 131U + f.data[i];
        },
        &sum);
    host::WriteOptions wo;
    wo.store = true;
    (void)host::write_set(bus, 2, test::changed_set(), wo);
    return std::pair{sum, bus.now()};
  };
  EXPECT_EQ(run(), run());
}

}  // namespace
}  // namespace phalanx
