#pragma once
// The bridge's side of the CAN bus: the fingers it drives and what they
// last said. Before anything is written (reads only): every finger's
// identity, committed parameter set (its joint ranges, the limits the
// finger itself checks references against) and parameter-set CRC; then NMT
// start (PDOs flow in operational only). While running: decodes TPDO1..4
// into per-finger telemetry, sends references (RPDO1, rounded inwards so
// that the finger's float comparison keeps them in range) and commands
// (RPDO2: run, idle), and reads one slow value by SDO per call of
// poll_slow(), in turn over the fingers' kSlowValues values: the
// parameter-set CRC (0x2100/4), the three motor temperatures (0x2200/13..15)
// and the CAN controller's counters (0x2204/1..5). They are on no PDO: one
// expedited upload is two 8-byte frames, 270 worst-case bits, so one read
// every 50 ms (the bridge's default slow_poll_period) is 0.54 % of a
// 1 Mbit/s bus (README, "The hand on DDS").
//
// No heap on handle() and send_reference() (the hot path).
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "board/sim_hand/hand_description.hpp"
#include "firmware/app/commands.hpp"
#include "firmware/canopen/pdo_layout.hpp"
#include "host_tools/bus/host_bus.hpp"
#include "host_tools/canopen/finger_move.hpp"

namespace phalanx::bridge {

/// The finger's CAN controller counters (0x2204), as it last read them.
struct FingerCanCounters {
  std::uint8_t tec = 0;
  std::uint8_t rec = 0;
  std::uint32_t bus_off_events = 0;
  std::uint32_t rx_overruns = 0;
  std::uint32_t tx_errors = 0;
};

/// The values poll_slow() reads, one per call: CRC, temperatures 1..3, counters 1..5.
inline constexpr std::size_t kSlowValues = 9;

struct FingerLink {
  std::string name;
  std::uint8_t node = 0;
  host::JointRanges ranges{};  // controller order (dist, abd, flex)
  double heartbeat_timeout_s = 0.0;
  std::uint32_t param_crc = 0;
  canopen::pdo::TelemetryValues telemetry{};
  std::uint64_t tpdo_frames = 0;
  std::uint64_t emcy_frames = 0;
  std::uint16_t last_emcy_code = 0;
  std::string poll_error;                 // the last slow read that failed ("" = fine)
  std::array<double, 3> temperature_c{};  // motors 1..3, degC (0x2200/13..15, 0.1 degC)
  bool have_temperature = false;          // all three read at least once
  FingerCanCounters can{};
  bool have_can = false;         // all five read at least once
  std::uint64_t slow_reads = 0;  // SDO reads that answered
};

struct BusCounters {
  std::uint64_t frames_rx = 0;
  std::uint64_t frames_tx = 0;
  std::uint64_t send_errors = 0;
  std::string last_error;
};

class HandLink {
 public:
  HandLink(host::HostBus& bus, const board::sim_hand::HandDescription& hand);

  /// Reads only: identity, committed set, CRC of every finger. Throws
  /// BridgeError naming the node that is not a finger or does not answer.
  void prepare();
  /// NMT start of every finger.
  void start();

  /// The finger index whose joint-state TPDO (TPDO1; TPDO4 on CAN FD) `f`
  /// completed, else nullopt (other TPDOs update the telemetry only).
  [[nodiscard]] std::optional<std::size_t> handle(const drivers::CanFrame& f);
  /// RPDO1, theta in controller order (rad).
  void send_reference(std::size_t finger, const std::array<double, 3>& theta);
  /// RPDO2 command byte (canopen::pdo::kCommand*).
  void send_command(std::size_t finger, std::uint8_t command);
  /// One SDO read: the next of the kSlowValues values of the finger in turn
  /// (a finger's set, then the next finger); the frames read meanwhile go
  /// to `on_frame` (which calls handle(), so no telemetry is lost).
  void poll_slow(const std::function<void(const drivers::CanFrame&)>& on_frame);

  [[nodiscard]] std::vector<FingerLink>& fingers() { return fingers_; }
  [[nodiscard]] const std::vector<FingerLink>& fingers() const { return fingers_; }
  [[nodiscard]] const BusCounters& counters() const { return counters_; }
  [[nodiscard]] host::HostBus& bus() { return bus_; }
  /// Every frame sent or received (tests: the bus log).
  void set_tap(std::function<void(const drivers::CanFrame&, bool sent)> tap) { tap_ = std::move(tap); }

 private:
  void send(const drivers::CanFrame& f);
  host::HostBus& bus_;
  std::vector<FingerLink> fingers_;
  std::array<std::int16_t, 128> finger_of_node_{};  // index + 1, 0: not ours
  BusCounters counters_;
  std::size_t next_poll_ = 0;   // finger
  std::size_t next_value_ = 0;  // 0..kSlowValues-1
  std::function<void(const drivers::CanFrame&, bool)> tap_;
};

/// The joint angles (controller order) of a finger's motor positions.
[[nodiscard]] std::array<double, 3> joints_of_motors(const std::array<float, 3>& q);

}  // namespace phalanx::bridge
