// SDO client against reference transcripts: every frame written out from the
// CiA 301 layouts (7.2.4.3), byte by byte, and the node's canned answers.
#include "host_tools/canopen/sdo_client.hpp"

#include <gtest/gtest.h>

#include <numeric>
#include <string>
#include <vector>

#include "firmware/canopen/crc16.hpp"
#include "tests/host/scripted_bus.hpp"

namespace phalanx::host {
namespace {

using test::heartbeat;
using test::ProgressLog;
using test::req;
using test::rsp;
using test::ScriptedBus;

constexpr std::uint8_t kNode = 3;

std::vector<std::uint8_t> counting(std::size_t n) {
  std::vector<std::uint8_t> v(n);
  std::iota(v.begin(), v.end(), std::uint8_t{1});
  return v;
}

std::uint8_t lo(std::uint16_t v) { return static_cast<std::uint8_t>(v & 0xFFU); }
std::uint8_t hi(std::uint16_t v) { return static_cast<std::uint8_t>(v >> 8); }

TEST(SdoCrc, CheckValue) {
  const std::string s = "123456789";
  const std::vector<std::uint8_t> d(s.begin(), s.end());
  EXPECT_EQ(canopen::crc16_ccitt(d), 0x31C3);
}

// ---- expedited -------------------------------------------------------------------

TEST(SdoClientExpedited, UploadU32) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x43, 0x18, 0x10, 0x01, 0x78, 0x56, 0x34, 0x12}));
  SdoClient sdo(bus, kNode);
  EXPECT_EQ(sdo.read_u32(0x1018, 1), 0x12345678U);
  EXPECT_TRUE(bus.finished());
  EXPECT_EQ(sdo.stats().frames_sent, 1U);
  EXPECT_EQ(sdo.stats().frames_received, 1U);
}

TEST(SdoClientExpedited, UploadU8U16AndUnsized) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x00, 0x21, 0x05, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x4F, 0x00, 0x21, 0x05, 0x01, 0, 0, 0}))  // n = 3
      .expect(req(kNode, {0x40, 0x00, 0x21, 0x07, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x4B, 0x00, 0x21, 0x07, 0x34, 0x12, 0, 0}))  // n = 2
      .expect(req(kNode, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x42, 0x00, 0x10, 0x00, 1, 2, 3, 4}));  // e = 1, s = 0: 4 bytes
  SdoClient sdo(bus, kNode);
  EXPECT_EQ(sdo.read_u8(0x2100, 5), 1);
  EXPECT_EQ(sdo.read_u16(0x2100, 7), 0x1234);
  EXPECT_EQ(sdo.upload(0x1000, 0), (std::vector<std::uint8_t>{1, 2, 3, 4}));
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientExpedited, DownloadSizes) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x2F, 0x00, 0x21, 0x01, 0x01, 0, 0, 0}))  // 1 byte: n = 3
      .reply(rsp(kNode, {0x60, 0x00, 0x21, 0x01, 0, 0, 0, 0}))
      .expect(req(kNode, {0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0}))  // 2 bytes
      .reply(rsp(kNode, {0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}))
      .expect(req(kNode, {0x23, 0x10, 0x10, 0x01, 0x73, 0x61, 0x76, 0x65}))  // "save"
      .reply(rsp(kNode, {0x60, 0x10, 0x10, 0x01, 0, 0, 0, 0}))
      .expect(req(kNode, {0x23, 0x01, 0x20, 0x02, 0x00, 0x00, 0x80, 0x3F}))  // 1.0f
      .reply(rsp(kNode, {0x60, 0x01, 0x20, 0x02, 0, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  sdo.write_u8(0x2100, 1, 1);
  sdo.write_u16(0x1017, 0, 100);
  sdo.write_u32(0x1010, 1, canopen::kSaveSignature);
  sdo.write_f32(0x2001, 2, 1.0F);
  EXPECT_TRUE(bus.finished());
}

// ---- segmented -------------------------------------------------------------------

TEST(SdoClientSegmented, UploadString) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x41, 0x08, 0x10, 0x00, 14, 0, 0, 0}))
      .expect(req(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x00, 'p', 'h', 'a', 'l', 'a', 'n', 'x'}))
      .expect(req(kNode, {0x70, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x11, ' ', 'f', 'i', 'n', 'g', 'e', 'r'}));  // t = 1, n = 0, c = 1
  SdoClient sdo(bus, kNode);
  ProgressLog log;
  const std::vector<std::uint8_t> d = sdo.upload(0x1008, 0, log.callback());
  EXPECT_EQ(std::string(d.begin(), d.end()), "phalanx finger");
  EXPECT_TRUE(log.ends_at(14));
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientSegmented, UploadShortLastSegmentAndUnsized) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x0A, 0x10, 0x00, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x40, 0x0A, 0x10, 0x00, 0, 0, 0, 0}))  // segmented, size not indicated
      .expect(req(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x09, '0', '.', '4', 0, 0, 0, 0}));  // t = 0, n = 4, c = 1
  SdoClient sdo(bus, kNode);
  EXPECT_EQ(sdo.read_string(0x100A, 0), "0.4");
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientSegmented, DownloadTenBytes) {
  const std::vector<std::uint8_t> d = counting(10);
  ScriptedBus bus;
  bus.expect(req(kNode, {0x21, 0x00, 0x22, 0x01, 10, 0, 0, 0}))
      .reply(rsp(kNode, {0x60, 0x00, 0x22, 0x01, 0, 0, 0, 0}))
      .expect(req(kNode, {0x00, 1, 2, 3, 4, 5, 6, 7}))
      .reply(rsp(kNode, {0x20, 0, 0, 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0x19, 8, 9, 10, 0, 0, 0, 0}))  // t = 1, n = 4, c = 1
      .reply(rsp(kNode, {0x30, 0, 0, 0, 0, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  ProgressLog log;
  sdo.download(0x2200, 1, d, log.callback());
  EXPECT_TRUE(log.ends_at(10));
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientSegmented, DownloadEmptyValue) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x21, 0x09, 0x10, 0x00, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x60, 0x09, 0x10, 0x00, 0, 0, 0, 0}))
      .expect(req(kNode, {0x0F, 0, 0, 0, 0, 0, 0, 0}))  // n = 7, c = 1
      .reply(rsp(kNode, {0x20, 0, 0, 0, 0, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  sdo.download(0x1009, 0, {});
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientSegmented, ToggleErrorAbortsWithCode) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x41, 0x08, 0x10, 0x00, 14, 0, 0, 0}))
      .expect(req(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x10, 'p', 'h', 'a', 'l', 'a', 'n', 'x'}))  // t = 1: wrong
      .expect(req(kNode, {0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x03, 0x05}));
  SdoClient sdo(bus, kNode);
  try {
    (void)sdo.upload(0x1008, 0);
    FAIL() << "no SdoError";
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::toggle_bit);
    EXPECT_FALSE(e.remote());
    EXPECT_EQ(e.index(), 0x1008);
  }
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientSegmented, DownloadToggleErrorAborts) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x21, 0x00, 0x22, 0x01, 10, 0, 0, 0}))
      .reply(rsp(kNode, {0x60, 0x00, 0x22, 0x01, 0, 0, 0, 0}))
      .expect(req(kNode, {0x00, 1, 2, 3, 4, 5, 6, 7}))
      .reply(rsp(kNode, {0x30, 0, 0, 0, 0, 0, 0, 0}))  // t = 1: wrong
      .expect(req(kNode, {0x80, 0x00, 0x22, 0x01, 0x00, 0x00, 0x03, 0x05}));
  SdoClient sdo(bus, kNode);
  const std::vector<std::uint8_t> d = counting(10);
  EXPECT_THROW(sdo.download(0x2200, 1, d), SdoError);
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientSegmented, MoreDataThanIndicatedIsRefused) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x41, 0x08, 0x10, 0x00, 5, 0, 0, 0}))
      .expect(req(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))  // 7 bytes, c = 1
      .expect(req(kNode, {0x80, 0x08, 0x10, 0x00, 0x12, 0x00, 0x07, 0x06}));
  SdoClient sdo(bus, kNode);
  try {
    (void)sdo.upload(0x1008, 0);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::length_too_high);
  }
  EXPECT_TRUE(bus.finished());
}

// ---- aborts, timeouts, other traffic -----------------------------------------------

TEST(SdoClientErrors, AbortReceivedNamesNodeObjectAndReason) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x2F, 0x00, 0x21, 0x01, 0x01, 0, 0, 0}))
      .reply(rsp(kNode, {0x80, 0x00, 0x21, 0x01, 0x20, 0x00, 0x00, 0x08}));
  SdoClient sdo(bus, kNode);
  try {
    sdo.write_u8(0x2100, 1, 1);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::cannot_store);
    EXPECT_TRUE(e.remote());
    EXPECT_EQ(e.node(), kNode);
    EXPECT_EQ(e.index(), 0x2100);
    EXPECT_EQ(e.sub(), 1);
    EXPECT_STREQ(e.what(),
                 "node 3: SDO download 0x2100/1 aborted by the node: data cannot be transferred or stored to the "
                 "application (0x08000020)");
  }
  EXPECT_TRUE(bus.finished());  // no abort answers an abort
}

TEST(SdoClientErrors, AbortDuringSegmentedUpload) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x03, 0x21, 0x00, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x41, 0x03, 0x21, 0x00, 100, 0, 0, 0}))
      .expect(req(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x80, 0x03, 0x21, 0x00, 0x00, 0x00, 0x06, 0x06}));
  SdoClient sdo(bus, kNode);
  try {
    (void)sdo.upload(0x2103, 0);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::hardware_error);
    EXPECT_TRUE(e.remote());
  }
}

TEST(SdoClientErrors, TimeoutSendsAbortAndThrows) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}))  // never answered
      .expect(req(kNode, {0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05}));
  SdoClient sdo(bus, kNode);
  try {
    (void)sdo.upload(0x1008, 0);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::timeout);
    EXPECT_FALSE(e.remote());
    EXPECT_NE(std::string(e.what()).find("no response from node 3 within 500 ms"), std::string::npos) << e.what();
  }
  EXPECT_EQ(bus.now(), Micros{500'000});
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientErrors, TimeoutInTheMiddleOfASegmentedDownload) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x21, 0x00, 0x22, 0x01, 10, 0, 0, 0}))
      .reply(rsp(kNode, {0x60, 0x00, 0x22, 0x01, 0, 0, 0, 0}))
      .expect(req(kNode, {0x00, 1, 2, 3, 4, 5, 6, 7}))
      .expect(req(kNode, {0x80, 0x00, 0x22, 0x01, 0x00, 0x00, 0x04, 0x05}));
  SdoClientOptions opt;
  opt.timeout = Micros{20'000};
  SdoClient sdo(bus, kNode, opt);
  const std::vector<std::uint8_t> d = counting(10);
  try {
    sdo.download(0x2200, 1, d);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::timeout);
    EXPECT_NE(std::string(e.what()).find("within 20 ms"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientErrors, WrongLengthForTheTypeIsLocalAndSendsNoAbort) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x4B, 0x18, 0x10, 0x01, 0x34, 0x12, 0, 0}));
  SdoClient sdo(bus, kNode);
  try {
    (void)sdo.read_u32(0x1018, 1);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::length_mismatch);
    EXPECT_FALSE(e.remote());
  }
  EXPECT_TRUE(bus.finished());
  EXPECT_EQ(bus.sent().size(), 1U);
}

TEST(SdoClientErrors, UnexpectedCommandAborts) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x60, 0x18, 0x10, 0x01, 0, 0, 0, 0}))  // a download response
      .expect(req(kNode, {0x80, 0x18, 0x10, 0x01, 0x01, 0x00, 0x04, 0x05}));
  SdoClient sdo(bus, kNode);
  try {
    (void)sdo.read_u32(0x1018, 1);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::bad_command);
  }
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientTraffic, OtherFramesGoToTheListener) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0}))
      .reply(heartbeat(kNode, 0x7F))
      .reply(rsp(kNode + 1, {0x43, 0x18, 0x10, 0x01, 9, 9, 9, 9}))  // another node's server
      .reply(test::frame(0x183, {1, 2, 3}))
      .reply(rsp(kNode, {0x43, 0x18, 0x10, 0x01, 1, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  std::vector<std::uint32_t> ids;
  sdo.set_listener([&](const drivers::CanFrame& f) { ids.push_back(f.id); });
  EXPECT_EQ(sdo.read_u32(0x1018, 1), 1U);
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x703, 0x584, 0x183}));
  EXPECT_EQ(sdo.stats().frames_passed_on, 3U);
}

TEST(SdoClientTraffic, ListenerTrafficDoesNotExtendTheDeadlineForever) {
  // Heartbeats keep coming but no answer: the timeout is measured on the bus
  // clock, not per frame.
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0}));
  for (int i = 0; i < 5; ++i) bus.reply(heartbeat(kNode, 0x05));
  bus.expect(req(kNode, {0x80, 0x18, 0x10, 0x01, 0x00, 0x00, 0x04, 0x05}));
  SdoClient sdo(bus, kNode);
  int heartbeats = 0;
  sdo.set_listener([&](const drivers::CanFrame&) { ++heartbeats; });
  EXPECT_THROW((void)sdo.read_u32(0x1018, 1), SdoError);
  EXPECT_EQ(heartbeats, 5);
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientTraffic, DuplicatedResponsesAreDropped) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x41, 0x08, 0x10, 0x00, 14, 0, 0, 0}))
      .reply(rsp(kNode, {0x41, 0x08, 0x10, 0x00, 14, 0, 0, 0}))  // repeated
      .expect(req(kNode, {0x60, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x00, 'p', 'h', 'a', 'l', 'a', 'n', 'x'}))
      .reply(rsp(kNode, {0x00, 'p', 'h', 'a', 'l', 'a', 'n', 'x'}))  // repeated
      .expect(req(kNode, {0x70, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x11, ' ', 'f', 'i', 'n', 'g', 'e', 'r'}))
      .reply(rsp(kNode, {0x11, ' ', 'f', 'i', 'n', 'g', 'e', 'r'}));  // repeated, after the end
  SdoClient sdo(bus, kNode);
  EXPECT_EQ(sdo.read_string(0x1008, 0), "phalanx finger");
  EXPECT_EQ(sdo.stats().duplicates_dropped, 2U);
  // The repeat after the end is left over; the next transfer forgets it.
  bus.expect(req(kNode, {0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0})).reply(rsp(kNode, {0x43, 0x18, 0x10, 0x01, 1, 0, 0, 0}));
  EXPECT_EQ(sdo.read_u32(0x1018, 1), 1U);
  EXPECT_EQ(sdo.stats().stale_dropped, 1U);
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientTraffic, StaleAnswerForAnotherObjectIsSkipped) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x18, 0x10, 0x02, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x43, 0x18, 0x10, 0x01, 7, 0, 0, 0}))  // answer to 0x1018/1
      .reply(rsp(kNode, {0x43, 0x18, 0x10, 0x02, 1, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  EXPECT_EQ(sdo.read_u32(0x1018, 2), 1U);
  EXPECT_EQ(sdo.stats().stale_dropped, 1U);
}

TEST(SdoClientTraffic, RepeatedEqualExpeditedReadsAreNotDuplicates) {
  ScriptedBus bus;
  for (int i = 0; i < 2; ++i) {
    bus.expect(req(kNode, {0x40, 0x00, 0x21, 0x05, 0, 0, 0, 0}))
        .reply(rsp(kNode, {0x4F, 0x00, 0x21, 0x05, 0x01, 0, 0, 0}));
  }
  SdoClient sdo(bus, kNode);
  EXPECT_EQ(sdo.read_u8(0x2100, 5), 1);
  EXPECT_EQ(sdo.read_u8(0x2100, 5), 1);
  EXPECT_TRUE(bus.finished());
}

// ---- block download -----------------------------------------------------------------

TEST(SdoClientBlock, DownloadOneSubBlock) {
  const std::vector<std::uint8_t> d = counting(20);
  const std::uint16_t crc = canopen::crc16_ccitt(d);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xC6, 0x01, 0x21, 0x00, 20, 0, 0, 0}))   // cc = 1, s = 1
      .reply(rsp(kNode, {0xA4, 0x01, 0x21, 0x00, 127, 0, 0, 0}))  // sc = 1, blksize 127
      .expect(req(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .expect(req(kNode, {0x02, 8, 9, 10, 11, 12, 13, 14}))
      .expect(req(kNode, {0x83, 15, 16, 17, 18, 19, 20, 0}))  // c = 1
      .reply(rsp(kNode, {0xA2, 3, 127, 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xC5, lo(crc), hi(crc), 0, 0, 0, 0, 0}))  // n = 1
      .reply(rsp(kNode, {0xA1, 0, 0, 0, 0, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  ProgressLog log;
  sdo.block_download(0x2101, 0, d, log.callback());
  EXPECT_TRUE(log.ends_at(20));
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, DownloadWithoutCrcWhenTheNodeHasNone) {
  const std::vector<std::uint8_t> d = counting(7);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xC6, 0x01, 0x21, 0x00, 7, 0, 0, 0}))
      .reply(rsp(kNode, {0xA0, 0x01, 0x21, 0x00, 127, 0, 0, 0}))  // sc = 0
      .expect(req(kNode, {0x81, 1, 2, 3, 4, 5, 6, 7}))
      .reply(rsp(kNode, {0xA2, 1, 127, 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xC1, 0, 0, 0, 0, 0, 0, 0}))  // n = 0, no CRC
      .reply(rsp(kNode, {0xA1, 0, 0, 0, 0, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  sdo.block_download(0x2101, 0, d);
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, DownloadResendsFromAckseqPlusOne) {
  // 33 bytes = 5 segments, node's blksize 2; it loses segment 2 of the first
  // sub-block: ackseq 1 -> segment 2 goes again as seqno 1.
  const std::vector<std::uint8_t> d = counting(33);
  const std::uint16_t crc = canopen::crc16_ccitt(d);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xC6, 0x01, 0x21, 0x00, 33, 0, 0, 0}))
      .reply(rsp(kNode, {0xA4, 0x01, 0x21, 0x00, 2, 0, 0, 0}))
      .expect(req(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .expect(req(kNode, {0x02, 8, 9, 10, 11, 12, 13, 14}))
      .reply(rsp(kNode, {0xA2, 1, 2, 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0x01, 8, 9, 10, 11, 12, 13, 14}))
      .expect(req(kNode, {0x02, 15, 16, 17, 18, 19, 20, 21}))
      .reply(rsp(kNode, {0xA2, 2, 3, 0, 0, 0, 0, 0}))  // and now blksize 3
      .expect(req(kNode, {0x01, 22, 23, 24, 25, 26, 27, 28}))
      .expect(req(kNode, {0x82, 29, 30, 31, 32, 33, 0, 0}))
      .reply(rsp(kNode, {0xA2, 2, 3, 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xC9, lo(crc), hi(crc), 0, 0, 0, 0, 0}))  // n = 2
      .reply(rsp(kNode, {0xA1, 0, 0, 0, 0, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  ProgressLog log;
  sdo.block_download(0x2101, 0, d, log.callback());
  EXPECT_TRUE(log.ends_at(33));
  EXPECT_EQ(sdo.stats().segments_resent, 1U);
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, DownloadLostLastSegmentIsSentAgain) {
  const std::vector<std::uint8_t> d = counting(14);
  const std::uint16_t crc = canopen::crc16_ccitt(d);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xC6, 0x01, 0x21, 0x00, 14, 0, 0, 0}))
      .reply(rsp(kNode, {0xA4, 0x01, 0x21, 0x00, 127, 0, 0, 0}))
      .expect(req(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .expect(req(kNode, {0x82, 8, 9, 10, 11, 12, 13, 14}))  // lost: no ack
      .expect(req(kNode, {0x82, 8, 9, 10, 11, 12, 13, 14}))  // after the timeout
      .reply(rsp(kNode, {0xA2, 2, 127, 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xC1, lo(crc), hi(crc), 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0xA1, 0, 0, 0, 0, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  sdo.block_download(0x2101, 0, d);
  EXPECT_EQ(sdo.stats().gap_recoveries, 1U);
  EXPECT_EQ(bus.now(), Micros{500'000});
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, DownloadDuplicatedAckIsDropped) {
  // 2 full sub-blocks of 2 and a last one; the first ack comes twice.
  const std::vector<std::uint8_t> d = counting(35);
  const std::uint16_t crc = canopen::crc16_ccitt(d);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xC6, 0x01, 0x21, 0x00, 35, 0, 0, 0}))
      .reply(rsp(kNode, {0xA4, 0x01, 0x21, 0x00, 2, 0, 0, 0}))
      .expect(req(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .expect(req(kNode, {0x02, 8, 9, 10, 11, 12, 13, 14}))
      .reply(rsp(kNode, {0xA2, 2, 2, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0xA2, 2, 2, 0, 0, 0, 0, 0}))  // repeated
      .expect(req(kNode, {0x01, 15, 16, 17, 18, 19, 20, 21}))
      .expect(req(kNode, {0x02, 22, 23, 24, 25, 26, 27, 28}))
      .reply(rsp(kNode, {0xA2, 2, 2, 0, 0, 0, 0, 0}))  // equal to the first: genuine
      .expect(req(kNode, {0x81, 29, 30, 31, 32, 33, 34, 35}))
      .reply(rsp(kNode, {0xA2, 1, 2, 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xC1, lo(crc), hi(crc), 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0xA1, 0, 0, 0, 0, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  sdo.block_download(0x2101, 0, d);
  EXPECT_EQ(sdo.stats().duplicates_dropped, 1U);
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, DownloadAbortMidBlockStopsSending) {
  const std::vector<std::uint8_t> d = counting(70);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xC6, 0x01, 0x21, 0x00, 70, 0, 0, 0}))
      .reply(rsp(kNode, {0xA4, 0x01, 0x21, 0x00, 127, 0, 0, 0}))
      .expect(req(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .expect(req(kNode, {0x02, 8, 9, 10, 11, 12, 13, 14}))
      .reply(rsp(kNode, {0x80, 0x01, 0x21, 0x00, 0x03, 0x00, 0x04, 0x05}));  // bad_sequence
  SdoClient sdo(bus, kNode);
  try {
    sdo.block_download(0x2101, 0, d);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::bad_sequence);
    EXPECT_TRUE(e.remote());
  }
  EXPECT_EQ(bus.sent().size(), 3U);  // not the remaining 8 segments
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, DownloadCrcAbortIsSurfaced) {
  const std::vector<std::uint8_t> d = counting(7);
  const std::uint16_t crc = canopen::crc16_ccitt(d);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xC6, 0x01, 0x21, 0x00, 7, 0, 0, 0}))
      .reply(rsp(kNode, {0xA4, 0x01, 0x21, 0x00, 127, 0, 0, 0}))
      .expect(req(kNode, {0x81, 1, 2, 3, 4, 5, 6, 7}))
      .reply(rsp(kNode, {0xA2, 1, 127, 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xC1, lo(crc), hi(crc), 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x80, 0x01, 0x21, 0x00, 0x04, 0x00, 0x04, 0x05}));
  SdoClient sdo(bus, kNode);
  try {
    sdo.block_download(0x2101, 0, d);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::crc_error);
    EXPECT_TRUE(e.remote());
    EXPECT_NE(std::string(e.what()).find("CRC error (0x05040004)"), std::string::npos) << e.what();
  }
}

TEST(SdoClientBlock, DownloadBadBlockSizeAborts) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0xC6, 0x01, 0x21, 0x00, 7, 0, 0, 0}))
      .reply(rsp(kNode, {0xA4, 0x01, 0x21, 0x00, 0, 0, 0, 0}))
      .expect(req(kNode, {0x80, 0x01, 0x21, 0x00, 0x02, 0x00, 0x04, 0x05}));
  SdoClient sdo(bus, kNode);
  const std::vector<std::uint8_t> d = counting(7);
  EXPECT_THROW(sdo.block_download(0x2101, 0, d), SdoError);
  EXPECT_TRUE(bus.finished());
}

// ---- block upload -------------------------------------------------------------------

TEST(SdoClientBlock, UploadOneSubBlock) {
  const std::vector<std::uint8_t> d = counting(20);
  const std::uint16_t crc = canopen::crc16_ccitt(d);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xA4, 0x01, 0x21, 0x00, 127, 0, 0, 0}))  // cc = 1, blksize, pst 0
      .reply(rsp(kNode, {0xC6, 0x01, 0x21, 0x00, 20, 0, 0, 0}))
      .expect(req(kNode, {0xA3, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .reply(rsp(kNode, {0x02, 8, 9, 10, 11, 12, 13, 14}))
      .reply(rsp(kNode, {0x83, 15, 16, 17, 18, 19, 20, 0}))
      .expect(req(kNode, {0xA2, 3, 127, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0xC5, lo(crc), hi(crc), 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xA1, 0, 0, 0, 0, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  ProgressLog log;
  EXPECT_EQ(sdo.block_upload(0x2101, 0, log.callback()), d);
  EXPECT_TRUE(log.ends_at(20));
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, UploadLostSegmentIsAcknowledgedUpToTheLastGoodOne) {
  const std::vector<std::uint8_t> d = counting(20);
  const std::uint16_t crc = canopen::crc16_ccitt(d);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xA4, 0x01, 0x21, 0x00, 127, 0, 0, 0}))
      .reply(rsp(kNode, {0xC6, 0x01, 0x21, 0x00, 20, 0, 0, 0}))
      .expect(req(kNode, {0xA3, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      // segment 2 lost
      .reply(rsp(kNode, {0x83, 15, 16, 17, 18, 19, 20, 0}))
      .expect(req(kNode, {0xA2, 1, 127, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 8, 9, 10, 11, 12, 13, 14}))
      .reply(rsp(kNode, {0x82, 15, 16, 17, 18, 19, 20, 0}))
      .expect(req(kNode, {0xA2, 2, 127, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0xC5, lo(crc), hi(crc), 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xA1, 0, 0, 0, 0, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  EXPECT_EQ(sdo.block_upload(0x2101, 0), d);
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, UploadDuplicatedSegmentIsDropped) {
  const std::vector<std::uint8_t> d = counting(14);
  const std::uint16_t crc = canopen::crc16_ccitt(d);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xA4, 0x01, 0x21, 0x00, 127, 0, 0, 0}))
      .reply(rsp(kNode, {0xC6, 0x01, 0x21, 0x00, 14, 0, 0, 0}))
      .expect(req(kNode, {0xA3, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .reply(rsp(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .reply(rsp(kNode, {0x82, 8, 9, 10, 11, 12, 13, 14}))
      .reply(rsp(kNode, {0x82, 8, 9, 10, 11, 12, 13, 14}))
      .expect(req(kNode, {0xA2, 2, 127, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0xC1, lo(crc), hi(crc), 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xA1, 0, 0, 0, 0, 0, 0, 0}));
  SdoClient sdo(bus, kNode);
  EXPECT_EQ(sdo.block_upload(0x2101, 0), d);
  EXPECT_EQ(sdo.stats().duplicates_dropped, 2U);
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, UploadSubBlockWithoutEndIsAcknowledgedAfterTimeout) {
  // Client blksize 2; the second segment of the first sub-block is lost, so
  // its end never comes: one ack after the timeout, then the node goes on.
  const std::vector<std::uint8_t> d = counting(21);
  const std::uint16_t crc = canopen::crc16_ccitt(d);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xA4, 0x01, 0x21, 0x00, 2, 0, 0, 0}))
      .reply(rsp(kNode, {0xC6, 0x01, 0x21, 0x00, 21, 0, 0, 0}))
      .expect(req(kNode, {0xA3, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .expect(req(kNode, {0xA2, 1, 2, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 8, 9, 10, 11, 12, 13, 14}))
      .reply(rsp(kNode, {0x82, 15, 16, 17, 18, 19, 20, 21}))
      .expect(req(kNode, {0xA2, 2, 2, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0xC1, lo(crc), hi(crc), 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xA1, 0, 0, 0, 0, 0, 0, 0}));
  SdoClientOptions opt;
  opt.block_size = 2;
  SdoClient sdo(bus, kNode, opt);
  EXPECT_EQ(sdo.block_upload(0x2101, 0), d);
  EXPECT_EQ(sdo.stats().gap_recoveries, 1U);
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, UploadCorruptedDataIsACrcAbort) {
  const std::vector<std::uint8_t> d = counting(7);
  const std::uint16_t crc = canopen::crc16_ccitt(d);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xA4, 0x01, 0x21, 0x00, 127, 0, 0, 0}))
      .reply(rsp(kNode, {0xC6, 0x01, 0x21, 0x00, 7, 0, 0, 0}))
      .expect(req(kNode, {0xA3, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x81, 1, 2, 3, 0x44, 5, 6, 7}))  // byte 4 flipped
      .expect(req(kNode, {0xA2, 1, 127, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0xC1, lo(crc), hi(crc), 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0x80, 0x01, 0x21, 0x00, 0x04, 0x00, 0x04, 0x05}));
  SdoClient sdo(bus, kNode);
  try {
    (void)sdo.block_upload(0x2101, 0);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::crc_error);
    EXPECT_FALSE(e.remote());
  }
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, UploadProtocolSwitchToExpedited) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0xA4, 0x00, 0x21, 0x05, 127, 4, 0, 0}))  // pst 4
      .reply(rsp(kNode, {0x4F, 0x00, 0x21, 0x05, 0x01, 0, 0, 0}));
  SdoClientOptions opt;
  opt.pst = 4;
  SdoClient sdo(bus, kNode, opt);
  EXPECT_EQ(sdo.block_upload(0x2100, 5), (std::vector<std::uint8_t>{1}));
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, UploadTimeoutAfterOneRepeatedRequestAborts) {
  // Nothing of the first sub-block comes: "start upload" goes once more (the
  // node may not have it), then the client gives up.
  ScriptedBus bus;
  bus.expect(req(kNode, {0xA4, 0x01, 0x21, 0x00, 127, 0, 0, 0}))
      .reply(rsp(kNode, {0xC6, 0x01, 0x21, 0x00, 20, 0, 0, 0}))
      .expect(req(kNode, {0xA3, 0, 0, 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xA3, 0, 0, 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0x80, 0x01, 0x21, 0x00, 0x00, 0x00, 0x04, 0x05}));
  SdoClient sdo(bus, kNode);
  EXPECT_THROW((void)sdo.block_upload(0x2101, 0), SdoError);
  EXPECT_EQ(bus.now(), Micros{1'000'000});
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, UploadLostAckIsSentAgainAsItWas) {
  // Client blksize 2, 21 bytes = 3 segments. The ack of the first sub-block
  // is lost: nothing more comes, and the same ack goes again (not ack 0,
  // which would have the node resend segments 1 and 2).
  const std::vector<std::uint8_t> d = counting(21);
  const std::uint16_t crc = canopen::crc16_ccitt(d);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xA4, 0x01, 0x21, 0x00, 2, 0, 0, 0}))
      .reply(rsp(kNode, {0xC6, 0x01, 0x21, 0x00, 21, 0, 0, 0}))
      .expect(req(kNode, {0xA3, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .reply(rsp(kNode, {0x02, 8, 9, 10, 11, 12, 13, 14}))
      .expect(req(kNode, {0xA2, 2, 2, 0, 0, 0, 0, 0}))  // lost
      .expect(req(kNode, {0xA2, 2, 2, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x81, 15, 16, 17, 18, 19, 20, 21}))
      .expect(req(kNode, {0xA2, 1, 2, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0xC1, lo(crc), hi(crc), 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xA1, 0, 0, 0, 0, 0, 0, 0}));
  SdoClientOptions opt;
  opt.block_size = 2;
  SdoClient sdo(bus, kNode, opt);
  EXPECT_EQ(sdo.block_upload(0x2101, 0), d);
  EXPECT_EQ(sdo.stats().gap_recoveries, 1U);
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, UploadSubBlockHeardButNotInSequenceIsAcknowledgedFromItsStart) {
  // Client blksize 3, 42 bytes = 6 segments. Second sub-block: segments 1
  // and 3 lost, 2 came. The node is in this sub-block, so the timeout answer
  // is ack 0 (resend it), not the first sub-block's ack again (which the
  // node would take as "3 received").
  const std::vector<std::uint8_t> d = counting(42);
  const std::uint16_t crc = canopen::crc16_ccitt(d);
  ScriptedBus bus;
  bus.expect(req(kNode, {0xA4, 0x01, 0x21, 0x00, 3, 0, 0, 0}))
      .reply(rsp(kNode, {0xC6, 0x01, 0x21, 0x00, 42, 0, 0, 0}))
      .expect(req(kNode, {0xA3, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .reply(rsp(kNode, {0x02, 8, 9, 10, 11, 12, 13, 14}))
      .reply(rsp(kNode, {0x03, 15, 16, 17, 18, 19, 20, 21}))
      .expect(req(kNode, {0xA2, 3, 3, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x02, 29, 30, 31, 32, 33, 34, 35}))
      .expect(req(kNode, {0xA2, 0, 3, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 22, 23, 24, 25, 26, 27, 28}))
      .reply(rsp(kNode, {0x02, 29, 30, 31, 32, 33, 34, 35}))
      .reply(rsp(kNode, {0x83, 36, 37, 38, 39, 40, 41, 42}))
      .expect(req(kNode, {0xA2, 3, 3, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0xC1, lo(crc), hi(crc), 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xA1, 0, 0, 0, 0, 0, 0, 0}));
  SdoClientOptions opt;
  opt.block_size = 3;
  SdoClient sdo(bus, kNode, opt);
  EXPECT_EQ(sdo.block_upload(0x2101, 0), d);
  EXPECT_EQ(sdo.stats().gap_recoveries, 1U);
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, UploadSubBlockThatCannotBePlacedIsASequenceAbort) {
  // As above, but the node answers the repeated ack by resending its first
  // sub-block (as a node does that had lost the ack and the repeat as well,
  // then took an ack 0): segments 1 and 2 again, where segment 3 with c = 1
  // must come. Appended, they would be read as data; the client aborts.
  ScriptedBus bus;
  bus.expect(req(kNode, {0xA4, 0x01, 0x21, 0x00, 2, 0, 0, 0}))
      .reply(rsp(kNode, {0xC6, 0x01, 0x21, 0x00, 21, 0, 0, 0}))
      .expect(req(kNode, {0xA3, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .reply(rsp(kNode, {0x02, 8, 9, 10, 11, 12, 13, 14}))
      .expect(req(kNode, {0xA2, 2, 2, 0, 0, 0, 0, 0}))
      .expect(req(kNode, {0xA2, 2, 2, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .expect(req(kNode, {0x80, 0x01, 0x21, 0x00, 0x03, 0x00, 0x04, 0x05}));  // 0x05040003
  SdoClientOptions opt;
  opt.block_size = 2;
  SdoClient sdo(bus, kNode, opt);
  try {
    (void)sdo.block_upload(0x2101, 0);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::bad_sequence) << e.what();
    EXPECT_FALSE(e.remote());
    EXPECT_NE(std::string(e.what()).find("cannot be placed"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientBlock, UploadMoreThanIndicatedIsALengthAbort) {
  // No frame lost: a c = 1 missing on the last indicated segment is the node's error.
  ScriptedBus bus;
  bus.expect(req(kNode, {0xA4, 0x01, 0x21, 0x00, 127, 0, 0, 0}))
      .reply(rsp(kNode, {0xC6, 0x01, 0x21, 0x00, 14, 0, 0, 0}))
      .expect(req(kNode, {0xA3, 0, 0, 0, 0, 0, 0, 0}))
      .reply(rsp(kNode, {0x01, 1, 2, 3, 4, 5, 6, 7}))
      .reply(rsp(kNode, {0x02, 8, 9, 10, 11, 12, 13, 14}))
      .expect(req(kNode, {0x80, 0x01, 0x21, 0x00, 0x12, 0x00, 0x07, 0x06}));  // 0x06070012
  SdoClient sdo(bus, kNode);
  try {
    (void)sdo.block_upload(0x2101, 0);
    FAIL();
  } catch (const SdoError& e) {
    EXPECT_EQ(e.code(), SdoAbort::length_too_high) << e.what();
    EXPECT_NE(std::string(e.what()).find("segment 2, the last of the 14 bytes"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(bus.finished());
}

TEST(SdoClientStats, BusTimeIsBooked) {
  ScriptedBus bus;
  bus.expect(req(kNode, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}))
      .expect(req(kNode, {0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05}));
  SdoClient sdo(bus, kNode);
  EXPECT_THROW((void)sdo.upload(0x1008, 0), SdoError);
  EXPECT_EQ(sdo.stats().bus_time, Micros{500'000});
  EXPECT_EQ(sdo.stats().frames_sent, 2U);
  EXPECT_EQ(sdo.stats().transfers, 1U);
}

}  // namespace
}  // namespace phalanx::host
