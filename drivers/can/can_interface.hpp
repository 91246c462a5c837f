#pragma once
// The CAN port as the application sees it. Implemented by the FDCAN driver
// (finger board), SocketCAN and the simulated bus (host).
//
// Non-blocking and heap-free: send() queues a frame or says why not;
// receive() hands out one frame if one is waiting. A slow device in the sense
// of STYLE.md, so a plain virtual interface. The destructor is protected and
// non-virtual: no deleting destructor, no operator delete in an image.
#include <cstdint>

#include "drivers/can/can_frame.hpp"

namespace phalanx::drivers {

enum class CanStatus : std::uint8_t {
  ok = 0,
  tx_full,        // no free transmit slot; try again later
  invalid_frame,  // id/len/flags not valid (see valid_frame()), or FD not enabled
  bus_off,        // controller is bus-off; frame not queued
  not_started,    // controller not initialised / stopped
};

/// Fault confinement state of the controller (ISO 11898-1), plus "stopped".
enum class CanBusState : std::uint8_t {
  error_active = 0,
  error_warning,  // an error counter >= 96
  error_passive,  // an error counter >= 128
  bus_off,        // TEC > 255
  stopped,
};

struct CanErrorCounters {
  std::uint8_t tec = 0;  // transmit error counter
  std::uint8_t rec = 0;  // receive error counter (0..127; 128 = passive)
  std::uint32_t bus_off_events = 0;
  std::uint32_t rx_overruns = 0;  // frames lost because a receive queue was full
  std::uint32_t tx_errors = 0;    // implementation defined (e.g. error-logging counter)
};

class CanInterface {
 public:
  [[nodiscard]] virtual CanStatus send(const CanFrame& frame) = 0;
  /// Pops the oldest waiting frame into `frame`; false if there is none.
  [[nodiscard]] virtual bool receive(CanFrame& frame) = 0;
  [[nodiscard]] virtual CanBusState state() const = 0;
  [[nodiscard]] virtual CanErrorCounters error_counters() const = 0;

 protected:
  CanInterface() = default;
  ~CanInterface() = default;
  CanInterface(const CanInterface&) = default;
  CanInterface& operator=(const CanInterface&) = default;
};

}  // namespace phalanx::drivers
