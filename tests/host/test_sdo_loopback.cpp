// SDO client against the finger's real SdoServer (firmware/canopen) through
// an in-memory bus that can drop, duplicate or corrupt any one frame: every
// transfer type both ways, the node's aborts, and recovery (or a clean
// failure with the value untouched) for a fault at every position.
#include <gtest/gtest.h>

#include <array>
#include <deque>
#include <functional>
#include <map>
#include <numeric>
#include <utility>
#include <vector>

#include "firmware/canopen/sdo_server.hpp"
#include "host_tools/canopen/sdo_client.hpp"
#include "tests/host/scripted_bus.hpp"

namespace phalanx::host {
namespace {

using canopen::Access;
using canopen::DataType;
using canopen::ObjectInfo;
using test::ProgressLog;

constexpr std::uint8_t kNode = 2;

/// A few objects like the finger's: a u32 parameter, a string, a writable
/// domain (the parameter image), a read-only domain, a refusing commit.
class MockDictionary final : public canopen::ObjectAccess {
 public:
  struct Entry {
    ObjectInfo info;
    std::vector<std::uint8_t> value;
    SdoAbort refuse = SdoAbort::none;  // write() answers this
  };

  MockDictionary() {
    add(0x2000, 1, {SdoAbort::none, DataType::unsigned32, Access::rw, 4}, {1, 0, 0, 0});
    add(0x1008, 0, {SdoAbort::none, DataType::visible_string, Access::constant, 0},
        {'p', 'h', 'a', 'l', 'a', 'n', 'x', ' ', 'f', 'i', 'n', 'g', 'e', 'r'});
    add(0x2101, 0, {SdoAbort::none, DataType::domain, Access::rw, 4096}, {});
    std::vector<std::uint8_t> log(1000);
    std::iota(log.begin(), log.end(), std::uint8_t{0});
    add(0x2103, 0, {SdoAbort::none, DataType::domain, Access::ro, 0}, log);
    add(0x2100, 1, {SdoAbort::none, DataType::unsigned8, Access::wo, 1}, {0});
    entries_[{0x2100, 1}].refuse = SdoAbort::cannot_store;
  }

  [[nodiscard]] ObjectInfo info(std::uint16_t index, std::uint8_t sub) const override {
    const auto it = entries_.find({index, sub});
    if (it != entries_.end()) return it->second.info;
    ObjectInfo none;
    none.status =
        entries_.lower_bound({index, 0}) != entries_.end() && entries_.lower_bound({index, 0})->first.first == index
            ? SdoAbort::no_sub_index
            : SdoAbort::no_object;
    return none;
  }
  [[nodiscard]] SdoAbort begin_upload(std::uint16_t index, std::uint8_t sub, std::uint32_t& size) override {
    snapshot_ = entries_.at({index, sub}).value;
    size = static_cast<std::uint32_t>(snapshot_.size());
    return SdoAbort::none;
  }
  [[nodiscard]] SdoAbort read(std::uint16_t, std::uint8_t, std::uint32_t offset, std::span<std::uint8_t> out) override {
    std::copy_n(snapshot_.begin() + offset, out.size(), out.begin());
    return SdoAbort::none;
  }
  [[nodiscard]] SdoAbort write(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data) override {
    Entry& e = entries_.at({index, sub});
    if (e.refuse != SdoAbort::none) return e.refuse;
    e.value.assign(data.begin(), data.end());
    ++writes;
    return SdoAbort::none;
  }

  std::vector<std::uint8_t>& value(std::uint16_t index, std::uint8_t sub) { return entries_.at({index, sub}).value; }
  int writes = 0;

 private:
  void add(std::uint16_t index, std::uint8_t sub, ObjectInfo info, std::vector<std::uint8_t> value) {
    entries_[{index, sub}] = Entry{info, std::move(value), SdoAbort::none};
  }
  std::map<std::pair<std::uint16_t, std::uint8_t>, Entry> entries_;
  std::vector<std::uint8_t> snapshot_;
};

enum class Fault { pass, drop, duplicate, corrupt };

/// Host <-> one SdoServer, in memory. Each frame costs 100 us of bus time;
/// waiting advances the clock in 1 ms steps and polls the server (its
/// timeouts run on the same clock).
class LoopbackBus final : public HostBus {
 public:
  /// (frame, towards the node?, index of the frame in its direction)
  using FaultFn = std::function<Fault(const drivers::CanFrame&, bool, std::size_t)>;

  LoopbackBus(MockDictionary& od, canopen::SdoServerConfig config) : server_(config, od), to_host_(*this) {}

  FaultFn fault;

  void send(const drivers::CanFrame& f) override {
    now_ += Micros{100};
    switch (decide(f, true, to_node_count_++)) {
      case Fault::drop:
        return;
      case Fault::duplicate:
        server_.on_frame(f, now_us(), to_host_);
        server_.on_frame(f, now_us(), to_host_);
        return;
      case Fault::corrupt:
        server_.on_frame(corrupted(f), now_us(), to_host_);
        return;
      case Fault::pass:
        server_.on_frame(f, now_us(), to_host_);
        return;
    }
  }

  std::optional<drivers::CanFrame> receive(Micros timeout) override {
    const Micros deadline = now_ + timeout;
    while (true) {
      server_.poll(now_us(), to_host_);
      if (!rx_.empty()) {
        const drivers::CanFrame f = rx_.front();
        rx_.pop_front();
        return f;
      }
      if (now_ >= deadline) return std::nullopt;
      now_ = std::min(deadline, now_ + Micros{1000});
    }
  }

  [[nodiscard]] Micros now() const override { return now_; }
  void wait(Micros d) override { now_ += d; }
  [[nodiscard]] std::string name() const override { return "loopback"; }
  [[nodiscard]] bool fd() const override { return false; }

  canopen::SdoServer<4096>& server() { return server_; }
  void clear_faults() { fault = nullptr; }

 private:
  struct ToHost final : canopen::FrameSink {
    explicit ToHost(LoopbackBus& bus) : bus_(bus) {}
    bool send(const drivers::CanFrame& f) override {
      switch (bus_.decide(f, false, bus_.to_host_count_++)) {
        case Fault::drop:
          break;
        case Fault::duplicate:
          bus_.rx_.push_back(f);
          bus_.rx_.push_back(f);
          break;
        case Fault::corrupt:
          bus_.rx_.push_back(corrupted(f));
          break;
        case Fault::pass:
          bus_.rx_.push_back(f);
          break;
      }
      return true;
    }
    LoopbackBus& bus_;
  };

  static drivers::CanFrame corrupted(drivers::CanFrame f) {
    f.data[4] ^= 0x10U;  // a data bit (byte 0 stays: the frame keeps its meaning)
    return f;
  }
  Fault decide(const drivers::CanFrame& f, bool to_node, std::size_t n) {
    return fault ? fault(f, to_node, n) : Fault::pass;
  }
  [[nodiscard]] std::uint32_t now_us() const { return static_cast<std::uint32_t>(now_.count()); }

  canopen::SdoServer<4096> server_;
  ToHost to_host_;
  std::deque<drivers::CanFrame> rx_;
  Micros now_{0};
  std::size_t to_node_count_ = 0;
  std::size_t to_host_count_ = 0;

 public:
  /// Restarts the frame counters (a fault index counts from the next transfer).
  void restart_counts() {
    to_node_count_ = 0;
    to_host_count_ = 0;
  }
};

std::vector<std::uint8_t> pattern(std::size_t n, std::uint8_t seed) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(seed + i * 7);
  return v;
}

struct Fixture : ::testing::Test {
  MockDictionary od;
  LoopbackBus bus{od, canopen::SdoServerConfig{kNode, 1'000'000, 127}};
  SdoClient sdo{bus, kNode};
};

using SdoLoopback = Fixture;

TEST_F(SdoLoopback, EveryTransferTypeBothWaysAtEverySize) {
  for (const std::size_t size : {0U, 1U, 2U, 3U, 4U, 5U, 6U, 7U, 8U, 13U, 14U, 15U, 100U, 889U, 890U, 4096U}) {
    SCOPED_TRACE(size);
    const std::vector<std::uint8_t> a = pattern(size, 1);
    const std::vector<std::uint8_t> b = pattern(size, 2);
    sdo.download(0x2101, 0, a);
    EXPECT_EQ(od.value(0x2101, 0), a);
    EXPECT_EQ(sdo.upload(0x2101, 0), a);
    EXPECT_EQ(sdo.block_upload(0x2101, 0), a);
    ProgressLog down;
    sdo.block_download(0x2101, 0, b, down.callback());
    EXPECT_TRUE(down.ends_at(size));
    EXPECT_EQ(od.value(0x2101, 0), b);
    ProgressLog up;
    EXPECT_EQ(sdo.block_upload(0x2101, 0, up.callback()), b);
    EXPECT_TRUE(up.ends_at(size));
    EXPECT_FALSE(bus.server().busy());
  }
  EXPECT_EQ(sdo.stats().duplicates_dropped, 0U);
  EXPECT_EQ(sdo.stats().segments_resent, 0U);
}

TEST_F(SdoLoopback, TypedAccessAndSmallBlockSizes) {
  sdo.write_u32(0x2000, 1, 0xCAFEF00DU);
  EXPECT_EQ(sdo.read_u32(0x2000, 1), 0xCAFEF00DU);
  EXPECT_EQ(sdo.read_string(0x1008, 0), "phalanx finger");
  SdoClientOptions opt;
  opt.block_size = 3;
  SdoClient small(bus, kNode, opt);
  const std::vector<std::uint8_t> log = od.value(0x2103, 0);
  EXPECT_EQ(small.block_upload(0x2103, 0), log);
}

TEST_F(SdoLoopback, ProtocolSwitchThreshold) {
  SdoClientOptions opt;
  opt.pst = 20;
  SdoClient switching(bus, kNode, opt);
  EXPECT_EQ(switching.block_upload(0x1008, 0).size(), 14U);  // served as a segmented upload
  EXPECT_EQ(switching.block_upload(0x2103, 0).size(), 1000U);
}

TEST_F(SdoLoopback, NodeAbortsReachTheCaller) {
  const auto code_of = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const SdoError& e) {
      EXPECT_TRUE(e.remote()) << e.what();
      return e.code();
    }
    return SdoAbort::none;
  };
  EXPECT_EQ(code_of([&] { (void)sdo.upload(0x3000, 0); }), SdoAbort::no_object);
  EXPECT_EQ(code_of([&] { (void)sdo.upload(0x2000, 9); }), SdoAbort::no_sub_index);
  EXPECT_EQ(code_of([&] { sdo.write_u8(0x1008, 0, 1); }), SdoAbort::read_only);
  EXPECT_EQ(code_of([&] { (void)sdo.upload(0x2100, 1); }), SdoAbort::write_only);
  EXPECT_EQ(code_of([&] { sdo.write_u16(0x2000, 1, 1); }), SdoAbort::length_too_low);
  EXPECT_EQ(code_of([&] { sdo.write_u8(0x2100, 1, 1); }), SdoAbort::cannot_store);
  const std::vector<std::uint8_t> huge(5000, 1);
  EXPECT_EQ(code_of([&] { sdo.block_download(0x2101, 0, huge); }), SdoAbort::out_of_memory);
  EXPECT_EQ(code_of([&] { sdo.download(0x2101, 0, huge); }), SdoAbort::out_of_memory);
  EXPECT_FALSE(bus.server().busy());
}

/// One fault at frame `n` of one direction, matched by `pick`.
LoopbackBus::FaultFn one_fault(Fault what, bool to_node, std::size_t n) {
  return
      [=](const drivers::CanFrame&, bool dir, std::size_t i) { return dir == to_node && i == n ? what : Fault::pass; };
}

// 100 bytes = 15 segments; the node takes 8 per sub-block: two sub-blocks.
constexpr std::size_t kSize = 100;
constexpr std::size_t kSegments = 15;

struct FaultCase {
  Fault fault;
  bool to_node;
};

class SdoLoopbackFaults : public ::testing::TestWithParam<FaultCase> {};

// Block download: a fault on any frame either way. Segments (to the node,
// frames 1..15) must be recovered; any other frame: the transfer may fail,
// but then cleanly (SdoError, value untouched) and a retry succeeds.
TEST_P(SdoLoopbackFaults, BlockDownloadAtEveryPosition) {
  const FaultCase c = GetParam();
  for (std::size_t n = 0; n < 24; ++n) {
    SCOPED_TRACE(n);
    MockDictionary od;
    LoopbackBus bus(od, canopen::SdoServerConfig{kNode, 1'000'000, 8});
    SdoClient sdo(bus, kNode);
    const std::vector<std::uint8_t> old_value = pattern(kSize, 9);
    od.value(0x2101, 0) = old_value;
    const std::vector<std::uint8_t> data = pattern(kSize, 3);
    bus.fault = one_fault(c.fault, c.to_node, n);
    const bool segment = c.to_node && n >= 1 && n <= kSegments;
    try {
      sdo.block_download(0x2101, 0, data);
      EXPECT_EQ(od.value(0x2101, 0), data);
    } catch (const SdoError& e) {
      EXPECT_FALSE(segment && c.fault != Fault::corrupt) << "segment fault not recovered: " << e.what();
      if (segment && c.fault == Fault::corrupt) {
        EXPECT_EQ(e.code(), SdoAbort::crc_error) << e.what();
        EXPECT_TRUE(e.remote());
      }
      // Old or new, never a mix: when only the node's last confirmation is
      // lost the value is in place and the client cannot know it.
      EXPECT_TRUE(od.value(0x2101, 0) == old_value || od.value(0x2101, 0) == data);
      bus.clear_faults();
      bus.wait(Micros{2'000'000});  // let the node's transfer time out, if it still has one
      sdo.block_download(0x2101, 0, data);
      EXPECT_EQ(od.value(0x2101, 0), data);
    }
  }
}

// Block upload: segments are to the host, frames 1..15.
TEST_P(SdoLoopbackFaults, BlockUploadAtEveryPosition) {
  const FaultCase c = GetParam();
  for (std::size_t n = 0; n < 24; ++n) {
    SCOPED_TRACE(n);
    MockDictionary od;
    LoopbackBus bus(od, canopen::SdoServerConfig{kNode, 1'000'000, 127});
    SdoClientOptions opt;
    opt.block_size = 8;
    SdoClient sdo(bus, kNode, opt);
    const std::vector<std::uint8_t> data = pattern(kSize, 5);
    od.value(0x2101, 0) = data;
    bus.fault = one_fault(c.fault, c.to_node, n);
    const bool segment = !c.to_node && n >= 1 && n <= kSegments;
    try {
      EXPECT_EQ(sdo.block_upload(0x2101, 0), data);
    } catch (const SdoError& e) {
      EXPECT_FALSE(segment && c.fault != Fault::corrupt) << "segment fault not recovered: " << e.what();
      if (segment && c.fault == Fault::corrupt) {
        EXPECT_EQ(e.code(), SdoAbort::crc_error) << e.what();
        EXPECT_FALSE(e.remote());
      }
      // A lost request after the initiate (start, an ack) goes again.
      EXPECT_FALSE(c.fault == Fault::drop && c.to_node && n >= 1) << "lost request not recovered: " << e.what();
      bus.clear_faults();
      bus.wait(Micros{2'000'000});
      EXPECT_EQ(sdo.block_upload(0x2101, 0), data);
    }
  }
}

// Segmented transfers have no recovery in CiA 301: a lost frame is a
// timeout; a duplicate is dropped by both sides; the value is whole or old.
TEST_P(SdoLoopbackFaults, SegmentedBothWaysAtEveryPosition) {
  const FaultCase c = GetParam();
  for (std::size_t n = 0; n < 18; ++n) {
    SCOPED_TRACE(n);
    MockDictionary od;
    LoopbackBus bus(od, canopen::SdoServerConfig{kNode, 1'000'000, 127});
    SdoClient sdo(bus, kNode);
    const std::vector<std::uint8_t> old_value = pattern(kSize, 9);
    od.value(0x2101, 0) = old_value;
    const std::vector<std::uint8_t> data = pattern(kSize, 4);
    bus.fault = one_fault(c.fault, c.to_node, n);
    try {
      sdo.download(0x2101, 0, data);
      if (c.fault == Fault::corrupt && n > 0) {
        // Segmented transfers carry no CRC: a corrupted segment lands (CAN's
        // own CRC is what protects them on a real bus).
        EXPECT_EQ(od.writes, 1);
      } else {
        EXPECT_EQ(od.value(0x2101, 0), data);
      }
    } catch (const SdoError& e) {
      EXPECT_NE(c.fault, Fault::duplicate) << "a duplicate must not fail the transfer: " << e.what();
      EXPECT_TRUE(od.value(0x2101, 0) == old_value || od.value(0x2101, 0) == data);
    }
    bus.clear_faults();
    bus.wait(Micros{2'000'000});
    bus.restart_counts();
    bus.fault = one_fault(c.fault, c.to_node, n);
    try {
      const std::vector<std::uint8_t> got = sdo.upload(0x2101, 0);
      if (c.fault != Fault::corrupt) {
        EXPECT_EQ(got, od.value(0x2101, 0));
      }
    } catch (const SdoError& e) {
      EXPECT_NE(c.fault, Fault::duplicate) << "a duplicate must not fail the transfer: " << e.what();
    }
  }
}

std::string fault_case_name(const ::testing::TestParamInfo<FaultCase>& p) {
  static constexpr std::array<const char*, 4> kWhat{"pass", "drop", "duplicate", "corrupt"};
  return std::string(kWhat[static_cast<std::size_t>(p.param.fault)]) + (p.param.to_node ? "_to_node" : "_to_host");
}

INSTANTIATE_TEST_SUITE_P(Faults, SdoLoopbackFaults,
                         ::testing::Values(FaultCase{Fault::drop, true}, FaultCase{Fault::drop, false},
                                           FaultCase{Fault::duplicate, true}, FaultCase{Fault::duplicate, false},
                                           FaultCase{Fault::corrupt, true}, FaultCase{Fault::corrupt, false}),
                         fault_case_name);

// `phalanx params write` with seed 11 (the parameter image, 430 bytes = 62
// segments in one sub-block): segment 8 is lost, so the client acks 7; that
// ack is lost too. The node still waits for the ack of its first sub-block:
// the client must send the same ack again (an ack 0 would make the node
// resend segments 1..62, which the client appended as 63.. and failed with
// "node sent more than the 430 bytes it indicated").
TEST_F(SdoLoopback, BlockUploadLostAckIsSentAgainNotAcknowledgedAsEmpty) {
  const std::vector<std::uint8_t> data = pattern(430, 11);
  od.value(0x2101, 0) = data;
  bus.fault = [](const drivers::CanFrame&, bool to_node, std::size_t n) {
    // to the host: 0 = initiate response, 1..62 = segments; to the node:
    // 0 = initiate, 1 = start, 2 = the first sub-block's ack.
    return (!to_node && n == 8) || (to_node && n == 2) ? Fault::drop : Fault::pass;
  };
  EXPECT_EQ(sdo.block_upload(0x2101, 0), data);
  EXPECT_EQ(sdo.stats().gap_recoveries, 1U);
  EXPECT_FALSE(bus.server().busy());
}

TEST_F(SdoLoopback, CorruptedBlockDownloadIsACrcAbortAndTheRetryWorks) {
  const std::vector<std::uint8_t> data = pattern(kSize, 6);
  const std::vector<std::uint8_t> old_value = od.value(0x2101, 0);
  bus.fault = one_fault(Fault::corrupt, true, 3);
  try {
    sdo.block_download(0x2101, 0, data);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::crc_error);
    EXPECT_TRUE(e.remote());
    EXPECT_NE(std::string(e.what()).find("node 2: SDO block download 0x2101/0 aborted by the node: CRC error"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(od.value(0x2101, 0), old_value);
  bus.clear_faults();
  sdo.block_download(0x2101, 0, data);
  EXPECT_EQ(od.value(0x2101, 0), data);
}

}  // namespace
}  // namespace phalanx::host
