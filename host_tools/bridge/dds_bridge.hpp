#pragma once
// `phalanx bridge`: one hand's CAN bus on a DDS domain (issue 12).
//
// One thread, one loop (at most loop_period asleep): take the commands that
// arrived (CommandGate), apply StreamSafety, send references (RPDO1) and
// commands (RPDO2), refresh the references every keepalive_period while
// the fingers run, read the bus and publish a JointState per finger for
// every TPDO1 (TPDO4 on CAN FD), the status every status_period (and at
// once after a refusal), one SDO read every slow_poll_period.
//
// Topics: topics.hpp; joint order: joint_names.hpp; stations and refusals:
// command_gate.hpp; hold and idle: stream_safety.hpp.
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "board/sim_hand/hand_description.hpp"
#include "host_tools/bridge/bridge_params.hpp"
#include "host_tools/bridge/hand_link.hpp"
#include "host_tools/bridge/joint_names.hpp"
#include "host_tools/bus/host_bus.hpp"

namespace phalanx::bridge {

struct BridgeOptions {
  std::string hand_name = "hand";
  std::uint32_t domain = 0;
  BridgeParams params{};
  std::string urdf;  // empty: names generated from hand.toml
};

/// What the bridge measured over its run (written by `--stats FILE`).
struct BridgeStats {
  std::uint64_t joint_states = 0;
  std::uint64_t commands_accepted = 0;
  std::uint64_t commands_refused = 0;
  std::uint64_t trajectories = 0;
  std::uint64_t holds = 0;
  std::uint64_t idles = 0;
  std::uint64_t loops = 0;
  std::vector<double> command_to_rpdo_us;  // source timestamp -> RPDO1 handed to the bus (capped)
  std::string last_refusal;
};

class DdsBridge {
 public:
  /// Joins the domain and creates the topics; throws BridgeError (a domain
  /// that cannot be joined, a bad hand name, names that do not match the URDF).
  DdsBridge(host::HostBus& bus, const board::sim_hand::HandDescription& hand, const BridgeOptions& o);
  ~DdsBridge();
  DdsBridge(const DdsBridge&) = delete;
  DdsBridge& operator=(const DdsBridge&) = delete;

  /// Reads the fingers (reads only), then NMT start. Throws BridgeError.
  void prepare();
  /// Runs until `stop` is set or `duration_s` (> 0) of bus time has passed;
  /// then idle to every finger that runs.
  void run(const std::atomic<bool>& stop, double duration_s);
  /// One pass of the loop (tests and the benchmark drive it directly).
  void step();

  /// A frame from the bus: telemetry decoded, and a JointState written for a
  /// finger's TPDO1 (TPDO4). The hot path: no heap in the bridge's code.
  void handle_frame(const drivers::CanFrame& f);
  /// handle_frame() without the DDS write (the benchmark's split of the cost);
  /// the finger whose JointState is ready, if any.
  [[nodiscard]] std::optional<std::size_t> decode_frame(const drivers::CanFrame& f);

  [[nodiscard]] const BridgeStats& stats() const { return stats_; }
  [[nodiscard]] const JointMap& joints() const { return map_; }
  [[nodiscard]] HandLink& link() { return link_; }
  /// The references the fingers were last sent (hand order, rad; tests).
  [[nodiscard]] const std::vector<double>& references() const;
  [[nodiscard]] bool idle() const;
  /// The status topic's text of the bridge's state ("active, station glove-pc").
  [[nodiscard]] std::string state_text() const;

  struct Impl;

 private:
  void publish_status(double t);
  std::unique_ptr<Impl> impl_;
  JointMap map_;
  HandLink link_;
  BridgeStats stats_;
};

}  // namespace phalanx::bridge
