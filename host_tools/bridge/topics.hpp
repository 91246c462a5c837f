#pragma once
// The bridge's topics and their QoS, in ROS 2's conventions so that a ROS 2
// system on rmw_cyclonedds sees the hand without a package of ours:
//   DDS topic "rt/<hand>/joint_states" = ROS 2 topic /<hand>/joint_states
//   (rmw's "rt/" prefix for topics), type names pkg::msg::dds_::Type_.
// QoS as rclcpp's profiles: sensor data (rmw_qos_profile_sensor_data: best
// effort, keep last 5, volatile) for the joint states, the default profile
// (reliable, keep last 10, volatile) for commands and status.
// Deadline: the bridge's command readers request none, because DDS matches a
// reader's requested deadline only with a writer that offers one at least as
// short, and ROS 2's default publishers offer none (infinite): they would not
// match. The bridge enforces BridgeParams::command_deadline on its own clock
// (StreamSafety); stations of ours offer it (command_writer_qos) so that their
// own DDS deadline status reports a late sample.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <dds/dds.h>

namespace phalanx::bridge {

inline constexpr std::string_view kTopicPrefix = "rt/";

struct TopicNames {
  std::string joint_states;       // sensor_msgs/JointState, one sample per finger and TPDO1 (TPDO4 on FD)
  std::string status;             // diagnostic_msgs/DiagnosticArray
  std::string joint_commands;     // std_msgs/Float64MultiArray, one value per joint in hand order
  std::string joint_trajectory;   // trajectory_msgs/JointTrajectory
  std::string teleop_references;  // std_msgs/Float64MultiArray: clamped and rate limited (the glove station)
};

/// The topics of the hand `hand`: a ROS name token ([A-Za-z_][A-Za-z0-9_]*,
/// at most 64 characters); anything else throws BridgeError saying why.
[[nodiscard]] TopicNames topic_names(std::string_view hand);

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using Qos = std::unique_ptr<dds_qos_t, QosDeleter>;

inline constexpr int kSensorDataDepth = 5;  // rmw_qos_profile_sensor_data
inline constexpr int kDefaultDepth = 10;    // rmw_qos_profile_default
/// Our stations' writers: how long a write may wait for the reader's acks
/// when the writer's history is at its high-water mark (CycloneDDS's WHC
/// starts at 30 kB, ~120 commands). rclcpp's 100 ms makes dds_write give up
/// and drop the command (DDS_RETCODE_TIMEOUT) after a 100 ms retransmission
/// stall: under 20 % packet loss 13 of 1000 commands were lost that way.
inline constexpr dds_duration_t kStationMaxBlocking = DDS_SECS(1);

/// Best effort, keep last 5, volatile.
[[nodiscard]] Qos sensor_data_qos();
/// Reliable, keep last 10, volatile.
[[nodiscard]] Qos default_qos();
/// The bridge's command readers: default_qos() but keep all, so that no
/// command of a burst (retransmissions after a loss, a late loop) is
/// replaced before the bridge has checked it; history is not matched
/// between writer and reader, so ROS 2's keep-last-10 publishers match.
[[nodiscard]] inline Qos command_reader_qos() {
  Qos q = default_qos();
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  return q;
}
/// Our own stations' writers: reliable (blocking up to kStationMaxBlocking),
/// keep all, volatile, offering a deadline (s).
[[nodiscard]] Qos command_writer_qos(double deadline_s);

/// A station's start: DDS delivers nothing a writer wrote before the reader
/// matched it (volatile), and a writer's own "matched" comes first (it
/// sees the reader's announcement before the reader sees its own). So a
/// station waits, after its writer matched, until the bridge's status
/// counts at least `writers` writers under `key` ("joint_commands_writers",
/// "teleop_references_writers"), at most `timeout_s`. True when it did.
[[nodiscard]] bool wait_for_bridge_count(dds_entity_t participant, const TopicNames& topics, std::string_view key,
                                         std::uint32_t writers, double timeout_s);

}  // namespace phalanx::bridge
