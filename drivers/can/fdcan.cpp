#include "drivers/can/fdcan.hpp"

namespace phalanx::drivers::fdcan {

void write_tx_element(volatile std::uint32_t* dst, const CanFrame& f) {
  std::uint32_t t0 = f.extended ? (element::XTD | (f.id & element::ID_Msk)) : ((f.id & 0x7FFu) << element::STDID_Pos);
  if (f.rtr) t0 |= element::RTR;
  const std::uint8_t dlc = dlc_from_len(f.len);
  std::uint32_t t1 = static_cast<std::uint32_t>(dlc) << element::DLC_Pos;
  if (f.fd) t1 |= element::FDF;
  if (f.brs) t1 |= element::BRS;
  dst[0] = t0;
  dst[1] = t1;
  const std::size_t wire_len = len_from_dlc(dlc, f.fd);
  for (std::size_t w = 0; w < (wire_len + 3) / 4; ++w) {
    std::uint32_t word = 0;
    for (std::size_t b = 0; b < 4; ++b) {
      const std::size_t i = 4 * w + b;
      const std::uint32_t byte = i < f.len ? f.data[i] : 0u;  // pad up to the DLC length
      word |= byte << (8 * b);
    }
    dst[2 + w] = word;
  }
}

void read_rx_element(const volatile std::uint32_t* src, CanFrame& f) {
  const std::uint32_t r0 = src[0];
  const std::uint32_t r1 = src[1];
  f.extended = (r0 & element::XTD) != 0;
  f.id = f.extended ? (r0 & element::ID_Msk) : ((r0 >> element::STDID_Pos) & 0x7FFu);
  f.rtr = (r0 & element::RTR) != 0;
  f.fd = (r1 & element::FDF) != 0;
  f.brs = (r1 & element::BRS) != 0;
  f.len = len_from_dlc(static_cast<std::uint8_t>((r1 & element::DLC_Msk) >> element::DLC_Pos), f.fd);
  f.timestamp = r1 & element::RXTS_Msk;
  for (std::size_t w = 0; w < (static_cast<std::size_t>(f.len) + 3) / 4; ++w) {
    const std::uint32_t word = src[2 + w];
    for (std::size_t b = 0; b < 4 && 4 * w + b < f.len; ++b) {
      f.data[4 * w + b] = static_cast<std::uint8_t>(word >> (8 * b));
    }
  }
}

bool Fdcan::wait_init(bool set) const {
  for (std::uint32_t i = 0; i < timeout_loops_; ++i) {
    if (((regs_.CCCR & cccr::INIT) != 0) == set) return true;
  }
  return false;
}

FdcanInitResult Fdcan::init(const FdcanConfig& c) {
  started_ = false;
  timeout_loops_ = c.timeout_loops;
  nominal_ = compute_bit_timing(c.kernel_hz, c.nominal_bitrate, c.nominal_sample_point_permille, kNominalLimits);
  if (!nominal_.ok) return FdcanInitResult::bad_nominal_timing;
  if (c.fd) {
    data_ = compute_bit_timing(c.kernel_hz, c.data_bitrate, c.data_sample_point_permille, kDataLimits);
    if (!data_.ok) return FdcanInitResult::bad_data_timing;
  } else {
    data_ = nominal_;  // unused; DBTP keeps a valid value
  }
  if (c.std_filters.size() > ram::kStdFilters || c.ext_filters.size() > ram::kExtFilters) {
    return FdcanInitResult::too_many_filters;
  }

  // 1. Initialisation mode, then configuration change enable.
  regs_.CCCR = regs_.CCCR | cccr::INIT;
  if (!wait_init(true)) return FdcanInitResult::timeout;
  regs_.CCCR = regs_.CCCR | cccr::CCE;

  // 2. Mode bits (ISO CAN FD, NISO = 0).
  std::uint32_t cccr_val =
      regs_.CCCR & ~(cccr::FDOE | cccr::BRSE | cccr::DAR | cccr::NISO | cccr::TEST | cccr::MON | cccr::ASM);
  if (c.fd) cccr_val |= cccr::FDOE;
  if (c.fd && c.brs) cccr_val |= cccr::BRSE;
  if (!c.auto_retransmission) cccr_val |= cccr::DAR;
  regs_.CCCR = cccr_val;
  fd_ = c.fd;
  brs_ = c.fd && c.brs;

  // 3. Bit timing. TDC only matters with BRS (data phase faster than the loop delay allows).
  regs_.NBTP = nbtp_value(nominal_);
  regs_.DBTP = dbtp_value(data_, brs_);
  regs_.TDCR = brs_ ? tdcr_value(data_) : 0u;

  // 4. Message RAM: clear, then filters.
  for (std::size_t i = 0; i < ram::kTotalWords; ++i) ram_[i] = 0;
  for (std::size_t i = 0; i < c.std_filters.size(); ++i) {
    ram_[ram::kStdFilterWords + i] = encode_std_filter(c.std_filters[i]);
  }
  for (std::size_t i = 0; i < c.ext_filters.size(); ++i) {
    ram_[ram::kExtFilterWords + 2 * i] = encode_ext_filter_f0(c.ext_filters[i]);
    ram_[ram::kExtFilterWords + 2 * i + 1] = encode_ext_filter_f1(c.ext_filters[i]);
  }
  const std::uint32_t non_matching = c.reject_non_matching ? 2u : 0u;  // 2: reject, 0: FIFO 0
  regs_.RXGFC = (static_cast<std::uint32_t>(c.std_filters.size()) << rxgfc::LSS_Pos) |
                (static_cast<std::uint32_t>(c.ext_filters.size()) << rxgfc::LSE_Pos) |
                (non_matching << rxgfc::ANFS_Pos) | (non_matching << rxgfc::ANFE_Pos);
  regs_.XIDAM = element::ID_Msk;
  regs_.TXBC = 0;  // Tx FIFO mode
  regs_.TSCC = tscc::TSS_Internal;

  // 5. Interrupts: none routed (the driver is polled); flags cleared.
  regs_.IE = 0;
  regs_.ILE = 0;
  regs_.IR = ir::ALL;

  auto_recovery_ = c.auto_bus_off_recovery;
  hold_polls_ = c.bus_off_hold_polls;
  in_bus_off_ = false;

  // 6. Leave INIT (the hardware clears CCE with it).
  regs_.CCCR = regs_.CCCR & ~(cccr::INIT | cccr::CCE);
  if (!wait_init(false)) return FdcanInitResult::timeout;
  started_ = true;
  return FdcanInitResult::ok;
}

void Fdcan::stop() {
  regs_.CCCR = regs_.CCCR | cccr::INIT;
  (void)wait_init(true);
  started_ = false;
}

CanStatus Fdcan::send(const CanFrame& f) {
  if (!started_) return CanStatus::not_started;
  if (!valid_frame(f) || (f.fd && !fd_) || (f.brs && !brs_)) return CanStatus::invalid_frame;
  if ((regs_.PSR & psr::BO) != 0) return CanStatus::bus_off;
  const std::uint32_t fqs = regs_.TXFQS;
  if ((fqs & txfqs::TFQF) != 0) return CanStatus::tx_full;
  const std::uint32_t put = (fqs & txfqs::TFQPI_Msk) >> txfqs::TFQPI_Pos;
  if (put >= ram::kTxBuffers) return CanStatus::tx_full;
  write_tx_element(ram_ + ram::kTxBufferWords + put * ram::kElementWords, f);
  regs_.TXBAR = 1u << put;
  return CanStatus::ok;
}

bool Fdcan::receive_from(volatile std::uint32_t& status, volatile std::uint32_t& ack, std::size_t fifo_words,
                         CanFrame& frame) {
  const std::uint32_t s = status;
  if ((s & rxfs::FFL_Msk) == 0) return false;
  const std::uint32_t get = (s & rxfs::FGI_Msk) >> rxfs::FGI_Pos;
  if (get >= ram::kRxFifoElements) return false;
  read_rx_element(ram_ + fifo_words + get * ram::kElementWords, frame);
  ack = get;
  return true;
}

bool Fdcan::receive(CanFrame& frame) {
  if (receive_from(regs_.RXF1S, regs_.RXF1A, ram::kRxFifo1Words, frame)) return true;
  return receive_from(regs_.RXF0S, regs_.RXF0A, ram::kRxFifo0Words, frame);
}

CanBusState Fdcan::state() const {
  const std::uint32_t p = regs_.PSR;
  if ((p & psr::BO) != 0) return CanBusState::bus_off;
  if (!started_) return CanBusState::stopped;
  if ((p & psr::EP) != 0) return CanBusState::error_passive;
  if ((p & psr::EW) != 0) return CanBusState::error_warning;
  return CanBusState::error_active;
}

CanErrorCounters Fdcan::error_counters() const {
  const std::uint32_t e = regs_.ECR;
  CanErrorCounters c{};
  c.tec = static_cast<std::uint8_t>(e & ecr::TEC_Msk);
  c.rec = static_cast<std::uint8_t>(((e & ecr::REC_Msk) >> ecr::REC_Pos) + ((e & ecr::RP) != 0 ? 1u : 0u));
  c.bus_off_events = bus_off_events_;
  c.rx_overruns = rx_overruns_;
  c.tx_errors = (e & ecr::CEL_Msk) >> ecr::CEL_Pos;
  return c;
}

void Fdcan::poll() {
  const std::uint32_t flags = regs_.IR & (ir::RF0L | ir::RF1L | ir::BO);
  if ((flags & ir::RF0L) != 0) ++rx_overruns_;
  if ((flags & ir::RF1L) != 0) ++rx_overruns_;
  if (flags != 0) regs_.IR = flags;  // write 1 to clear

  const bool bo = (regs_.PSR & psr::BO) != 0;
  if (bo && !in_bus_off_) {
    in_bus_off_ = true;
    ++bus_off_events_;
    hold_left_ = hold_polls_;
  } else if (!bo && in_bus_off_ && (regs_.CCCR & cccr::INIT) == 0) {
    in_bus_off_ = false;
  }
  if (in_bus_off_ && auto_recovery_ && started_ && (regs_.CCCR & cccr::INIT) != 0) {
    if (hold_left_ > 0) {
      --hold_left_;
    } else {
      recover_bus_off();
    }
  }
}

void Fdcan::recover_bus_off() {
  // Bus-off left INIT set; clearing it starts the recovery sequence.
  regs_.CCCR = regs_.CCCR & ~(cccr::INIT | cccr::CCE);
}

}  // namespace phalanx::drivers::fdcan
