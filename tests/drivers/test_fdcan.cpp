// FDCAN driver against a register block and message RAM in host memory.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>

#include "drivers/can/fdcan.hpp"

using namespace phalanx::drivers;
using namespace phalanx::drivers::fdcan;

namespace {

struct FdcanDriver : ::testing::Test {
  FdcanRegisters regs{};
  std::array<std::uint32_t, ram::kTotalWords> msg_ram{};
  Fdcan can{regs, msg_ram.data()};
  volatile std::uint32_t* ram() { return msg_ram.data(); }
};

std::uint32_t field(std::uint32_t v, unsigned pos, std::uint32_t width_mask) { return (v >> pos) & width_mask; }

}  // namespace

TEST(FdcanBitTiming, Nominal1MbitAt170MHz) {
  const BitTiming t = compute_bit_timing(170'000'000, 1'000'000, 800, kNominalLimits);
  ASSERT_TRUE(t.ok);
  EXPECT_EQ(t.brp, 1u);
  EXPECT_EQ(t.tq_per_bit(), 170u);
  EXPECT_EQ(t.tseg1, 135u);
  EXPECT_EQ(t.tseg2, 34u);
  EXPECT_EQ(t.sjw, 34u);
  EXPECT_EQ(t.sample_point_permille(), 800u);
}

TEST(FdcanBitTiming, Data5MbitAt170MHz) {
  const BitTiming t = compute_bit_timing(170'000'000, 5'000'000, 800, kDataLimits);
  ASSERT_TRUE(t.ok);
  EXPECT_EQ(t.brp, 1u);
  EXPECT_EQ(t.tq_per_bit(), 34u);
  EXPECT_EQ(t.tseg1, 26u);
  EXPECT_EQ(t.tseg2, 7u);
  EXPECT_EQ(t.sjw, 7u);
}

TEST(FdcanBitTiming, AlternativeKernelClocks) {
  const BitTiming n85 = compute_bit_timing(85'000'000, 1'000'000, 800, kNominalLimits);
  EXPECT_TRUE(n85.ok);
  EXPECT_EQ(n85.tq_per_bit(), 85u);
  EXPECT_EQ(n85.tseg1, 67u);
  const BitTiming d85 = compute_bit_timing(85'000'000, 5'000'000, 800, kDataLimits);
  EXPECT_TRUE(d85.ok);
  EXPECT_EQ(d85.tq_per_bit(), 17u);
  EXPECT_EQ(d85.tseg2, 3u);
  const BitTiming d80 = compute_bit_timing(80'000'000, 5'000'000, 800, kDataLimits);
  EXPECT_EQ(d80.tq_per_bit(), 16u);
  EXPECT_EQ(d80.tseg1, 12u);
  EXPECT_EQ(d80.tseg2, 3u);
  // 170 MHz / 3 Mbit/s is not an integer number of quanta for any prescaler.
  EXPECT_FALSE(compute_bit_timing(170'000'000, 3'000'000, 800, kDataLimits).ok);
}

TEST_F(FdcanDriver, ClassicInitWritesNominalTimingAndLeavesInit) {
  FdcanConfig c{};
  ASSERT_EQ(can.init(c), FdcanInitResult::ok);
  // NBTP: NSJW 33, NBRP 0, NTSEG1 134, NTSEG2 33 (all value - 1)
  EXPECT_EQ(field(regs.NBTP, nbtp::NSJW_Pos, 0x7F), 33u);
  EXPECT_EQ(field(regs.NBTP, nbtp::NBRP_Pos, 0x1FF), 0u);
  EXPECT_EQ(field(regs.NBTP, nbtp::NTSEG1_Pos, 0xFF), 134u);
  EXPECT_EQ(field(regs.NBTP, nbtp::NTSEG2_Pos, 0x7F), 33u);
  EXPECT_EQ(regs.NBTP, (33u << 25) | (0u << 16) | (134u << 8) | 33u);
  EXPECT_EQ(regs.CCCR & (cccr::INIT | cccr::CCE | cccr::FDOE | cccr::BRSE | cccr::DAR), 0u);
  EXPECT_EQ(regs.TXBC & txbc::TFQM, 0u);
  EXPECT_EQ(regs.TDCR, 0u);
  EXPECT_EQ(can.state(), CanBusState::error_active);
}

TEST_F(FdcanDriver, FdInitWritesDataTimingAndDelayCompensation) {
  FdcanConfig c{};
  c.fd = true;
  c.brs = true;
  ASSERT_EQ(can.init(c), FdcanInitResult::ok);
  EXPECT_NE(regs.CCCR & cccr::FDOE, 0u);
  EXPECT_NE(regs.CCCR & cccr::BRSE, 0u);
  EXPECT_EQ(regs.CCCR & cccr::NISO, 0u);
  // DBTP: TDC, DBRP 0, DTSEG1 25, DTSEG2 6, DSJW 6
  EXPECT_EQ(regs.DBTP, dbtp::TDC | (0u << 16) | (25u << 8) | (6u << 4) | 6u);
  EXPECT_EQ(field(regs.TDCR, tdcr::TDCO_Pos, 0x7F), 27u);
}

TEST_F(FdcanDriver, FiltersGoToTheFixedMessageRamLayout) {
  const std::array<Filter, 2> std_f{{{FilterType::classic, FilterTarget::fifo1, 0x000, 0x7FF},
                                     {FilterType::range, FilterTarget::fifo0, 0x180, 0x1FF}}};
  const std::array<Filter, 1> ext_f{{{FilterType::dual, FilterTarget::reject, 0x1234567, 0x89ABCD}}};
  FdcanConfig c{};
  c.std_filters = std_f;
  c.ext_filters = ext_f;
  c.reject_non_matching = true;
  ASSERT_EQ(can.init(c), FdcanInitResult::ok);
  EXPECT_EQ(msg_ram[0], (2u << 30) | (2u << 27) | (0x000u << 16) | 0x7FFu);
  EXPECT_EQ(msg_ram[1], (0u << 30) | (1u << 27) | (0x180u << 16) | 0x1FFu);
  EXPECT_EQ(msg_ram[0x70 / 4], (3u << 29) | 0x1234567u);
  EXPECT_EQ(msg_ram[0x70 / 4 + 1], (1u << 30) | 0x89ABCDu);
  EXPECT_EQ(field(regs.RXGFC, rxgfc::LSS_Pos, 0x1F), 2u);
  EXPECT_EQ(field(regs.RXGFC, rxgfc::LSE_Pos, 0xF), 1u);
  EXPECT_EQ(field(regs.RXGFC, rxgfc::ANFS_Pos, 0x3), 2u);
  EXPECT_EQ(field(regs.RXGFC, rxgfc::ANFE_Pos, 0x3), 2u);
}

TEST_F(FdcanDriver, TooManyFiltersRefused) {
  std::array<Filter, 29> many{};
  FdcanConfig c{};
  c.std_filters = many;
  EXPECT_EQ(can.init(c), FdcanInitResult::too_many_filters);
}

TEST_F(FdcanDriver, SendWritesTxElementAtPutIndexAndRequestsIt) {
  FdcanConfig c{};
  c.fd = true;
  c.brs = true;
  ASSERT_EQ(can.init(c), FdcanInitResult::ok);
  regs.TXFQS = 2u << txfqs::TFQPI_Pos;  // put index 2, not full
  CanFrame f{};
  f.id = 0x123;
  f.fd = true;
  f.brs = true;
  f.len = 12;
  for (std::uint8_t i = 0; i < 12; ++i) f.data[i] = static_cast<std::uint8_t>(i + 1);
  ASSERT_EQ(can.send(f), CanStatus::ok);
  EXPECT_EQ(regs.TXBAR, 1u << 2);
  const std::size_t e = 0x278 / 4 + 2 * 18;
  EXPECT_EQ(msg_ram[e], 0x123u << 18);
  EXPECT_EQ(msg_ram[e + 1], (9u << 16) | element::BRS | element::FDF);
  EXPECT_EQ(msg_ram[e + 2], 0x04030201u);
  EXPECT_EQ(msg_ram[e + 4], 0x0C0B0A09u);
}

TEST_F(FdcanDriver, SendPadsFdLengthAndEncodesExtendedId) {
  FdcanConfig c{};
  c.fd = true;
  ASSERT_EQ(can.init(c), FdcanInitResult::ok);
  CanFrame f{};
  f.id = 0x1ABCDEF0;
  f.extended = true;
  f.fd = true;
  f.len = 20;
  f.data.fill(0xEE);
  ASSERT_EQ(can.send(f), CanStatus::ok);
  const std::size_t e = 0x278 / 4;
  EXPECT_EQ(msg_ram[e], element::XTD | 0x1ABCDEF0u);
  EXPECT_EQ((msg_ram[e + 1] >> 16) & 0xF, 11u);
  EXPECT_EQ(msg_ram[e + 2 + 4], 0xEEEEEEEEu);
}

TEST_F(FdcanDriver, SendRefusesWhenFullBusOffOrInvalid) {
  CanFrame f{};
  f.len = 1;
  EXPECT_EQ(can.send(f), CanStatus::not_started);
  ASSERT_EQ(can.init(FdcanConfig{}), FdcanInitResult::ok);
  CanFrame fd = f;
  fd.fd = true;
  EXPECT_EQ(can.send(fd), CanStatus::invalid_frame);  // FD not enabled
  CanFrame bad = f;
  bad.id = 0x800;
  EXPECT_EQ(can.send(bad), CanStatus::invalid_frame);
  regs.TXFQS = txfqs::TFQF;
  EXPECT_EQ(can.send(f), CanStatus::tx_full);
  regs.TXFQS = 0;
  regs.PSR = psr::BO;
  EXPECT_EQ(can.send(f), CanStatus::bus_off);
  EXPECT_EQ(regs.TXBAR, 0u);
}

TEST_F(FdcanDriver, ReceiveReadsFifo1BeforeFifo0AndAcknowledges) {
  ASSERT_EQ(can.init(FdcanConfig{}), FdcanInitResult::ok);
  // FIFO0 element 1: standard id 0x181, 3 bytes; FIFO1 element 0: extended id 0x100, 1 byte
  const std::size_t f0 = 0x0B0 / 4 + 1 * 18;
  msg_ram[f0] = 0x181u << 18;
  msg_ram[f0 + 1] = (3u << 16) | 0x4242u;
  msg_ram[f0 + 2] = 0x00CCBBAAu;
  const std::size_t f1 = 0x188 / 4;
  msg_ram[f1] = element::XTD | 0x100u;
  msg_ram[f1 + 1] = 1u << 16;
  msg_ram[f1 + 2] = 0x55u;
  regs.RXF0S = 1u | (1u << rxfs::FGI_Pos);
  regs.RXF1S = 1u;

  CanFrame r{};
  ASSERT_TRUE(can.receive(r));
  EXPECT_TRUE(r.extended);
  EXPECT_EQ(r.id, 0x100u);
  EXPECT_EQ(r.len, 1u);
  EXPECT_EQ(r.data[0], 0x55u);
  EXPECT_EQ(regs.RXF1A, 0u);
  regs.RXF1S = 0;  // the hardware would decrement the fill level

  ASSERT_TRUE(can.receive(r));
  EXPECT_FALSE(r.extended);
  EXPECT_EQ(r.id, 0x181u);
  EXPECT_EQ(r.len, 3u);
  EXPECT_EQ(r.data[2], 0xCCu);
  EXPECT_EQ(r.timestamp, 0x4242u);
  EXPECT_EQ(regs.RXF0A, 1u);
  regs.RXF0S = 0;
  EXPECT_FALSE(can.receive(r));
}

TEST_F(FdcanDriver, BusOffRecoveryAfterHoldOff) {
  FdcanConfig c{};
  c.bus_off_hold_polls = 2;
  ASSERT_EQ(can.init(c), FdcanInitResult::ok);
  // The controller goes bus-off: it sets INIT and PSR.BO.
  regs.PSR = psr::BO;
  regs.CCCR = regs.CCCR | cccr::INIT;
  regs.ECR = 0xFF;
  EXPECT_EQ(can.state(), CanBusState::bus_off);
  can.poll();
  can.poll();
  EXPECT_NE(regs.CCCR & cccr::INIT, 0u);  // still holding off
  can.poll();
  EXPECT_EQ(regs.CCCR & cccr::INIT, 0u);  // recovery started
  EXPECT_EQ(can.error_counters().bus_off_events, 1u);
  regs.PSR = 0;  // 129 x 11 recessive bits later
  regs.ECR = 0;
  can.poll();
  EXPECT_EQ(can.state(), CanBusState::error_active);
  EXPECT_EQ(can.error_counters().bus_off_events, 1u);
}

TEST_F(FdcanDriver, ErrorCountersAndLostMessages) {
  ASSERT_EQ(can.init(FdcanConfig{}), FdcanInitResult::ok);
  regs.ECR = 97u | (5u << ecr::REC_Pos) | (3u << ecr::CEL_Pos);
  regs.PSR = psr::EW;
  regs.IR = ir::RF0L;
  can.poll();
  const CanErrorCounters e = can.error_counters();
  EXPECT_EQ(e.tec, 97u);
  EXPECT_EQ(e.rec, 5u);
  EXPECT_EQ(e.tx_errors, 3u);
  EXPECT_EQ(e.rx_overruns, 1u);
  EXPECT_EQ(can.state(), CanBusState::error_warning);
}

TEST(CanFrame, DlcAndLength) {
  EXPECT_EQ(dlc_from_len(8), 8u);
  EXPECT_EQ(dlc_from_len(9), 9u);
  EXPECT_EQ(dlc_from_len(64), 15u);
  EXPECT_EQ(len_from_dlc(15, true), 64u);
  EXPECT_EQ(len_from_dlc(15, false), 8u);
  EXPECT_TRUE(valid_len(48, true));
  EXPECT_FALSE(valid_len(49, true));
  EXPECT_FALSE(valid_len(9, false));
  CanFrame f{};
  f.brs = true;
  EXPECT_FALSE(valid_frame(f));
  f.fd = true;
  EXPECT_TRUE(valid_frame(f));
  f.rtr = true;
  EXPECT_FALSE(valid_frame(f));
}

TEST(FdcanRam, RoundTripThroughElements) {
  std::array<std::uint32_t, 18> e{};
  CanFrame f{};
  f.id = 0x7FF;
  f.fd = true;
  f.len = 64;
  for (std::size_t i = 0; i < 64; ++i) f.data[i] = static_cast<std::uint8_t>(i * 3);
  write_tx_element(e.data(), f);
  CanFrame g{};
  read_rx_element(e.data(), g);
  EXPECT_EQ(g.id, f.id);
  EXPECT_EQ(g.len, 64u);
  EXPECT_TRUE(g.fd);
  EXPECT_EQ(std::memcmp(g.data.data(), f.data.data(), 64), 0);
}
