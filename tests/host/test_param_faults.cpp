// Fault tests on the simulated bus: a parameter write to one finger with a
// frame dropped, duplicated or corrupted at every position of a segmented
// and of a block transfer; the finger reset in the middle of a transfer;
// the power lost at every step of a store. In every case the finger ends
// with the old set or the new one, never a mix (its committed, active and
// stored sets each pass every check and are one of the two); the tool's
// report says which; and a retry succeeds.
#include <gtest/gtest.h>

#include "firmware/canopen/object_table.hpp"
#include "firmware/params/parameter_image.hpp"
#include "host_tools/canopen/param_write.hpp"
#include "tests/host/sim_hand_support.hpp"

namespace phalanx {
namespace {

using drivers::FaultAction;
using host::Micros;
using host::SetInPlace;
using host::SimHandBus;

constexpr std::uint8_t kNode = 1;

// Faults one SDO frame of node 1 (either direction): the `target`-th one
// counted from arming.
struct FaultPlan {
  bool armed = false;
  std::uint64_t seen = 0;
  std::uint64_t target = 0;
  FaultAction action = FaultAction::deliver;
  bool hit = false;

  static FaultAction hook(void* ctx, const drivers::CanFrame& f, std::uint64_t /*frame_index*/) {
    auto& p = *static_cast<FaultPlan*>(ctx);
    const bool sdo = f.id == canopen::kCobSdoRxBase + kNode || f.id == canopen::kCobSdoTxBase + kNode;
    if (!p.armed || !sdo) return FaultAction::deliver;
    if (p.seen++ != p.target) return FaultAction::deliver;
    p.hit = true;
    return p.action;
  }
};

std::uint32_t crc_of(const firmware::FirmwareParams& p) { return host::payload_crc(p); }

// The finger's truth: committed, active and stored sets are each the old or
// the new set (never a mix), and valid. Returns the committed one.
SetInPlace truth(SimHandBus& bus, std::uint32_t old_crc, std::uint32_t new_crc) {
  auto& f = bus.hand().finger(0);
  EXPECT_TRUE(f.powered());
  auto& app = f.sim().app();
  for (const firmware::FirmwareParams* p : {&app.parameters().last_committed(), &app.active_parameters()}) {
    EXPECT_TRUE(firmware::check_config(*p).ok());
    const std::uint32_t c = crc_of(*p);
    EXPECT_TRUE(c == old_crc || c == new_crc) << std::hex << c;
  }
  const std::uint32_t c = crc_of(app.parameters().last_committed());
  return c == new_crc ? SetInPlace::new_set : SetInPlace::old_set;
}

enum class Transfer { segmented, block };

// One write of `next` by the given transfer type: image -> staging, commit,
// wait for the cycle boundary, CRC check (what ParamLink::write does, with
// the transfer type chosen).
void write_with(host::ParamLink& link, const firmware::FirmwareParams& next, Transfer t) {
  if (t == Transfer::block) {
    link.write(next);
    return;
  }
  const std::vector<std::uint8_t> img = host::image_of(next);
  link.sdo().download(canopen::kParamImageIndex, 0, img);  // > 4 bytes: segmented
  link.commit_staging();
  if (link.state().committed_crc != crc_of(next)) throw std::runtime_error("CRC differs after the write");
}

// Frames of node 1's SDO in a clean write of each kind.
std::uint64_t clean_frames(Transfer t) {
  SimHandBus bus(test::hand_of(1));
  FaultPlan plan;
  plan.armed = true;
  plan.target = ~0ULL;
  bus.hand().bus().set_fault_hook(&FaultPlan::hook, &plan);
  host::ParamLink link(bus, kNode);
  write_with(link, test::changed_set(), t);
  return plan.seen;
}

struct Case {
  Transfer transfer;
  FaultAction action;
};

class FrameFaults : public ::testing::TestWithParam<Case> {};

TEST_P(FrameFaults, EveryPositionEndsWithTheOldOrTheNewSetAndARetrySucceeds) {
  const Case c = GetParam();
  const std::uint64_t n = clean_frames(c.transfer);
  ASSERT_GT(n, c.transfer == Transfer::block ? 60U : 100U);
  const firmware::FirmwareParams old{};
  const firmware::FirmwareParams next = test::changed_set();
  std::uint64_t ended_new = 0;
  std::uint64_t ended_old = 0;
  for (std::uint64_t k = 0; k < n; ++k) {
    SCOPED_TRACE("fault at SDO frame " + std::to_string(k) + " of " + std::to_string(n));
    SimHandBus bus(test::hand_of(1));
    FaultPlan plan;
    plan.target = k;
    plan.action = c.action;
    bus.hand().bus().set_fault_hook(&FaultPlan::hook, &plan);
    host::SdoClientOptions so;
    so.timeout = Micros(50'000);
    host::ParamLink link(bus, kNode, so);
    plan.armed = true;
    bool threw = false;
    try {
      write_with(link, next, c.transfer);
    } catch (const std::exception&) {
      threw = true;
    }
    plan.armed = false;
    ASSERT_TRUE(plan.hit);
    bus.wait(Micros(5000));
    const SetInPlace truly = truth(bus, crc_of(old), crc_of(next));
    // The tool's report (what `params write` prints) matches the finger.
    const host::Located seen = host::locate(bus, kNode, crc_of(old), crc_of(old), crc_of(next));
    EXPECT_EQ(seen.committed, truly);
    if (!threw) {
      EXPECT_EQ(truly, SetInPlace::new_set);
    }
    (truly == SetInPlace::new_set ? ended_new : ended_old)++;
    // A retry, faults off, succeeds.
    const host::WriteReport r = host::write_set(bus, kNode, next, {});
    ASSERT_TRUE(r.ok) << r.summary();
    EXPECT_EQ(truth(bus, crc_of(old), crc_of(next)), SetInPlace::new_set);
  }
  std::printf("%llu positions: %llu ended with the new set, %llu with the old one\n",
              static_cast<unsigned long long>(n), static_cast<unsigned long long>(ended_new),
              static_cast<unsigned long long>(ended_old));
}

INSTANTIATE_TEST_SUITE_P(
    SegmentedAndBlock, FrameFaults,
    ::testing::Values(Case{Transfer::segmented, FaultAction::drop}, Case{Transfer::segmented, FaultAction::duplicate},
                      Case{Transfer::segmented, FaultAction::corrupt}, Case{Transfer::block, FaultAction::drop},
                      Case{Transfer::block, FaultAction::duplicate}, Case{Transfer::block, FaultAction::corrupt}),
    [](const ::testing::TestParamInfo<Case>& p) {
      const char* kind = p.param.transfer == Transfer::block ? "block" : "segmented";
      const char* act = p.param.action == FaultAction::drop        ? "drop"
                        : p.param.action == FaultAction::duplicate ? "duplicate"
                                                                   : "corrupt";
      return std::string(kind) + "_" + act;
    });

// Resets the finger when the host sends the `target`-th frame of the image's
// block download (0x2101), counted from the initiate.
struct ResetPlan {
  board::sim_hand::SimHand* hand = nullptr;
  bool in_download = false;
  std::uint64_t seen = 0;
  std::uint64_t target = 0;
  bool hit = false;

  static FaultAction hook(void* ctx, const drivers::CanFrame& f, std::uint64_t /*frame_index*/) {
    auto& p = *static_cast<ResetPlan*>(ctx);
    if (f.id != canopen::kCobSdoRxBase + kNode) return FaultAction::deliver;
    const bool initiate = (f.data[0] & 0xE1U) == 0xC0U && f.data[1] == (canopen::kParamImageIndex & 0xFFU) &&
                          f.data[2] == (canopen::kParamImageIndex >> 8U);
    if (initiate && !p.hit) p.in_download = true;
    if (!p.in_download) return FaultAction::deliver;
    if (p.seen++ == p.target) {
      p.hit = true;
      p.in_download = false;
      p.hand->schedule_reset(kNode, 0);  // right after this frame is on the wire
    }
    return FaultAction::deliver;
  }
};

TEST(FingerReset, AtEveryPositionOfABlockTransferLeavesTheOldSetAndARetrySucceeds) {
  const std::uint32_t old_crc = crc_of(firmware::FirmwareParams{});
  const std::uint32_t new_crc = crc_of(test::changed_set());
  const std::uint64_t image_frames = 2 + (firmware::image_size_v<firmware::FirmwareParams> + 6U) / 7U + 1;
  for (std::uint64_t k = 0; k < image_frames; ++k) {
    SCOPED_TRACE("reset at frame " + std::to_string(k) + " of the image's block download");
    SimHandBus bus(test::hand_of(1));
    ResetPlan plan;
    plan.hand = &bus.hand();
    plan.target = k;
    bus.hand().bus().set_fault_hook(&ResetPlan::hook, &plan);
    host::WriteOptions wo;
    wo.sdo.timeout = Micros(50'000);
    const host::WriteReport r = host::write_set(bus, kNode, test::changed_set(), wo);
    ASSERT_TRUE(plan.hit);
    // Nothing was stored: after the reset the finger boots its old (stored) set.
    EXPECT_FALSE(r.ok) << r.summary();
    EXPECT_EQ(r.committed, SetInPlace::old_set) << r.summary();
    EXPECT_EQ(truth(bus, old_crc, new_crc), SetInPlace::old_set);
    EXPECT_EQ(bus.hand().finger(0).boots(), 2U);
    const host::WriteReport retry = host::write_set(bus, kNode, test::changed_set(), {});
    EXPECT_TRUE(retry.ok) << retry.summary();
  }
}

// Drops frames of the readback (write_set's second block upload of the
// image, after the diff's): the `segment`-th segment of it, then our first
// ack after that; or, with segment 0, the node's initiate response.
struct ReadbackLoss {
  std::uint64_t segment = 0;
  int uploads = 0;              // block upload initiates of the image seen
  std::uint64_t from_node = 0;  // node 1's SDO responses in the readback
  bool segment_lost = false;
  int dropped = 0;

  static FaultAction hook(void* ctx, const drivers::CanFrame& f, std::uint64_t /*frame_index*/) {
    auto& p = *static_cast<ReadbackLoss*>(ctx);
    if (f.id == canopen::kCobSdoRxBase + kNode && f.data[0] == 0xA4 && f.data[1] == 0x01 && f.data[2] == 0x21) {
      ++p.uploads;
      return FaultAction::deliver;
    }
    if (p.uploads != 2) return FaultAction::deliver;
    if (f.id == canopen::kCobSdoTxBase + kNode && p.from_node++ == p.segment) {
      p.segment_lost = true;
      ++p.dropped;
      return FaultAction::drop;
    }
    if (f.id == canopen::kCobSdoRxBase + kNode && f.data[0] == 0xA2 && p.segment_lost && p.segment != 0) {
      p.segment_lost = false;
      ++p.dropped;
      return FaultAction::drop;
    }
    return FaultAction::deliver;
  }
};

// `phalanx params write --sim-faults drop=0.01,seed=11`: a segment of the
// readback lost, then the ack that says so. The client sends the ack again;
// the write succeeds at the first attempt (it failed with "node sent more
// than the 430 bytes it indicated").
TEST(ReadbackFaults, LostSegmentAndLostAckAreRecoveredInTheTransfer) {
  SimHandBus bus(test::hand_of(1));
  ReadbackLoss plan;
  plan.segment = 8;
  bus.hand().bus().set_fault_hook(&ReadbackLoss::hook, &plan);
  host::WriteOptions wo;
  wo.sdo.timeout = Micros(50'000);
  const host::WriteReport r = host::write_set(bus, kNode, test::changed_set(), wo);
  EXPECT_EQ(plan.dropped, 2);
  EXPECT_TRUE(r.ok) << r.summary();
  EXPECT_EQ(r.attempts, 1);
}

// A lost initiate response has no recovery inside the transfer (a
// timeout): the write's retry reads back again, and the report says so.
TEST(ReadbackFaults, ATimeoutIsRetriedAsAWholeAndReported) {
  SimHandBus bus(test::hand_of(1));
  ReadbackLoss plan;
  plan.segment = 0;
  bus.hand().bus().set_fault_hook(&ReadbackLoss::hook, &plan);
  host::WriteOptions wo;
  wo.sdo.timeout = Micros(50'000);
  wo.retries = 1;
  const host::WriteReport r = host::write_set(bus, kNode, test::changed_set(), wo);
  EXPECT_EQ(plan.dropped, 1);
  ASSERT_TRUE(r.ok) << r.summary();
  EXPECT_EQ(r.attempts, 2);
  ASSERT_EQ(r.retried.size(), 1U);
  EXPECT_NE(r.retried[0].find("SDO block upload 0x2101/0: no response"), std::string::npos) << r.retried[0];
  EXPECT_EQ(r.summary().rfind("ok, committed CRC ", 0), 0U) << r.summary();
  EXPECT_NE(r.summary().find("; 2 attempts, retried after: node 1: SDO block upload"), std::string::npos)
      << r.summary();
}

// Drops node 1's `nth` (from 0) answer to an upload of 0x2100/`sub`.
struct AnswerLoss {
  std::uint8_t sub = 0;
  int nth = 0;
  int seen = 0;

  static FaultAction hook(void* ctx, const drivers::CanFrame& f, std::uint64_t /*frame_index*/) {
    auto& p = *static_cast<AnswerLoss*>(ctx);
    const bool answer = f.id == canopen::kCobSdoTxBase + kNode && (f.data[0] & 0xE0U) == 0x40U &&
                        f.data[1] == (canopen::kParamSetIndex & 0xFFU) && f.data[2] == (canopen::kParamSetIndex >> 8) &&
                        f.data[3] == p.sub;
    return answer && p.seen++ == p.nth ? FaultAction::drop : FaultAction::deliver;
  }
};

// The commit's wait for the cycle boundary loses an answer: the set is
// committed, the attempt fails before its end; the retry finds the new set
// in place. The report says the run wrote it, not "unchanged".
TEST(ReadbackFaults, AWriteWhoseAttemptFailedAfterTheCommitIsReportedAsWritten) {
  SimHandBus bus(test::hand_of(1));
  AnswerLoss plan;
  plan.sub = canopen::param_set_sub::kPending;
  plan.nth = 1;  // 0: state() at the start; 1: the commit's wait
  bus.hand().bus().set_fault_hook(&AnswerLoss::hook, &plan);
  host::WriteOptions wo;
  wo.sdo.timeout = Micros(50'000);
  wo.retries = 1;
  const host::WriteReport r = host::write_set(bus, kNode, test::changed_set(), wo);
  ASSERT_TRUE(r.ok) << r.summary();
  EXPECT_EQ(r.attempts, 2);
  EXPECT_TRUE(r.written) << r.summary();
  EXPECT_EQ(r.summary().rfind("ok, committed CRC ", 0), 0U) << r.summary();
  EXPECT_NE(r.summary().find("retried after: node 1: SDO upload 0x2100/5"), std::string::npos) << r.summary();
}

TEST(PowerLoss, AtEveryStepOfAStoreTheFingerBootsTheOldOrTheNewSet) {
  const std::uint32_t old_crc = crc_of(firmware::FirmwareParams{});
  const std::uint32_t new_crc = crc_of(test::changed_set());
  int saw_old = 0;
  int saw_new = 0;
  for (std::size_t ops = 0; ops < 8; ++ops) {
    for (const bool partial : {false, true}) {
      SCOPED_TRACE("power cut after " + std::to_string(ops) + " flash operations, partial " + std::to_string(partial));
      SimHandBus bus(test::hand_of(1));
      drivers::Tear tear{};
      tear.partial_dword = partial;
      bus.hand().arm_power_cut(kNode, ops, tear);
      host::WriteOptions wo;
      wo.store = true;
      wo.sdo.timeout = Micros(50'000);
      const host::WriteReport r = host::write_set(bus, kNode, test::changed_set(), wo);
      const auto& f = bus.hand().finger(0);
      if (f.boots() == 1U) {
        // The cut came after the store's last operation: no power loss.
        EXPECT_TRUE(r.ok) << r.summary();
        continue;
      }
      EXPECT_FALSE(r.ok) << r.summary();
      // After the restart the committed set is the stored one, old or new.
      const SetInPlace t = truth(bus, old_crc, new_crc);
      EXPECT_EQ(r.committed, t) << r.summary();
      EXPECT_EQ(r.stored, t) << r.summary();
      (t == SetInPlace::new_set ? saw_new : saw_old)++;
      host::WriteOptions again;
      again.store = true;
      const host::WriteReport retry = host::write_set(bus, kNode, test::changed_set(), again);
      EXPECT_TRUE(retry.ok) << retry.summary();
      EXPECT_EQ(retry.stored, SetInPlace::new_set);
    }
  }
  EXPECT_GT(saw_old, 0);
  std::printf("power cuts: %d booted the old set, %d the new one\n", saw_old, saw_new);
}

}  // namespace
}  // namespace phalanx
