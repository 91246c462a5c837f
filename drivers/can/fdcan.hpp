#pragma once
// FDCAN driver for the STM32G4 (classic CAN and CAN FD), polled.
//
//   Fdcan can(*reinterpret_cast<FdcanRegisters*>(kFdcan1Base),
//             reinterpret_cast<volatile std::uint32_t*>(kSramCanBase));
//   can.init(config);   // bit timing, filters, message RAM; leaves INIT
//   can.send(frame); can.receive(frame); can.poll();  // poll(): bus-off recovery, counters
//
// The register block and the message RAM are given by reference/pointer so
// that host tests can run the driver against a block in RAM. The board
// enables the clock (RCC APB1ENR1.FDCANEN, CCIPR.FDCANSEL) and the pins.
//
// Transmit: the 3 Tx buffers are used as a FIFO (TXBC.TFQM = 0): frames leave
// in the order they were sent. Receive: FIFO 1 (high priority, e.g. NMT/SYNC
// routed there by filters) is drained before FIFO 0. Both FIFOs are blocking:
// a frame arriving at a full FIFO is lost and counted (IR.RF0L/RF1L).
//
// Bus-off: the controller sets CCCR.INIT by itself. poll() counts the event
// and, after `bus_off_hold_polls` calls, clears INIT; the core then waits for
// 129 x 11 recessive bits before it takes part in traffic again (ISO 11898-1).
// With auto_bus_off_recovery = false the application calls recover_bus_off().
#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/can/can_interface.hpp"
#include "drivers/can/fdcan_bit_timing.hpp"
#include "drivers/can/fdcan_message_ram.hpp"
#include "drivers/can/fdcan_registers.hpp"

namespace phalanx::drivers::fdcan {

struct FdcanConfig {
  std::uint32_t kernel_hz = kKernel170MHz;
  std::uint32_t nominal_bitrate = 1'000'000;
  std::uint32_t nominal_sample_point_permille = 800;
  bool fd = false;   // CAN FD frames allowed (CCCR.FDOE)
  bool brs = false;  // bit-rate switching allowed (CCCR.BRSE)
  std::uint32_t data_bitrate = 5'000'000;
  std::uint32_t data_sample_point_permille = 800;
  bool auto_retransmission = true;  // false: CCCR.DAR (one shot)
  bool auto_bus_off_recovery = true;
  std::uint32_t bus_off_hold_polls = 10;  // poll() calls in bus-off before recovery starts
  bool reject_non_matching = false;       // frames matching no filter: reject (true) or FIFO 0
  std::span<const Filter> std_filters{};  // up to 28
  std::span<const Filter> ext_filters{};  // up to 8
  std::uint32_t timeout_loops = 100'000;  // busy-wait bound for INIT handshakes
};

enum class FdcanInitResult : std::uint8_t { ok = 0, bad_nominal_timing, bad_data_timing, too_many_filters, timeout };

class Fdcan final : public CanInterface {
 public:
  Fdcan(FdcanRegisters& regs, volatile std::uint32_t* message_ram) : regs_(regs), ram_(message_ram) {}
  Fdcan(const Fdcan&) = delete;
  Fdcan& operator=(const Fdcan&) = delete;
  ~Fdcan() = default;

  /// Full configuration; on success the controller is started (INIT cleared).
  [[nodiscard]] FdcanInitResult init(const FdcanConfig& config);
  /// Enters INIT (stops taking part in bus traffic).
  void stop();

  [[nodiscard]] CanStatus send(const CanFrame& frame) override;
  [[nodiscard]] bool receive(CanFrame& frame) override;
  [[nodiscard]] CanBusState state() const override;
  [[nodiscard]] CanErrorCounters error_counters() const override;

  /// Call from the background loop: collects lost-message flags and runs
  /// bus-off recovery.
  void poll();
  /// Starts bus-off recovery now (clears INIT).
  void recover_bus_off();

  [[nodiscard]] const BitTiming& nominal_timing() const { return nominal_; }
  [[nodiscard]] const BitTiming& data_timing() const { return data_; }

 private:
  [[nodiscard]] bool wait_init(bool set) const;
  [[nodiscard]] bool receive_from(volatile std::uint32_t& status, volatile std::uint32_t& ack,
                                  std::size_t fifo_word_offset, CanFrame& frame);

  FdcanRegisters& regs_;
  volatile std::uint32_t* ram_;
  BitTiming nominal_{};
  BitTiming data_{};
  bool started_ = false;
  bool fd_ = false;
  bool brs_ = false;
  bool auto_recovery_ = true;
  bool in_bus_off_ = false;
  std::uint32_t hold_polls_ = 0;
  std::uint32_t hold_left_ = 0;
  std::uint32_t timeout_loops_ = 100'000;
  std::uint32_t bus_off_events_ = 0;
  std::uint32_t rx_overruns_ = 0;
};

}  // namespace phalanx::drivers::fdcan
