// Topic names and QoS of the bridge (see topics.hpp).
#include "host_tools/bridge/topics.hpp"

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "host_tools/bridge/bridge_error.hpp"
#include "host_tools/bridge/ros_types.hpp"

namespace phalanx::bridge {

namespace {
constexpr std::size_t kMaxHandName = 64;  // well inside DDS's topic name limit with the suffixes
}  // namespace

TopicNames topic_names(std::string_view hand) {
  if (hand.empty()) throw BridgeError("hand name: empty (--name HAND: letters, digits, '_')");
  if (hand.size() > kMaxHandName) {
    throw BridgeError("hand name '" + std::string(hand) + "': longer than " + std::to_string(kMaxHandName) +
                      " characters");
  }
  if (std::isdigit(static_cast<unsigned char>(hand.front())) != 0) {
    throw BridgeError("hand name '" + std::string(hand) + "': a ROS name may not start with a digit");
  }
  for (const char c : hand) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '_') {
      throw BridgeError("hand name '" + std::string(hand) + "': '" + std::string(1, c) +
                        "' is not allowed in a ROS name (letters, digits, '_')");
    }
  }
  const std::string base = std::string(kTopicPrefix) + std::string(hand) + "/";
  return {base + "joint_states", base + "status", base + "joint_commands", base + "joint_trajectory",
          base + "teleop_references"};
}

Qos sensor_data_qos() {
  Qos q(dds_create_qos());
  dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, kSensorDataDepth);
  dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
  return q;
}

Qos default_qos() {
  Qos q(dds_create_qos());
  // rmw_cyclonedds leaves max_blocking_time at DDS's default (100 ms).
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, kDefaultDepth);
  dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
  return q;
}

Qos command_writer_qos(double deadline_s) {
  Qos q = default_qos();
  // Keep all: a command is dropped from the writer's history only once every
  // reader has acknowledged it, so losses are retransmitted, never skipped
  // (keep last 10 would drop the oldest unacknowledged ones under loss).
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, kStationMaxBlocking);
  dds_qset_deadline(q.get(), static_cast<dds_duration_t>(std::llround(deadline_s * 1e9)));
  return q;
}

bool wait_for_bridge_count(dds_entity_t participant, const TopicNames& topics, std::string_view key,
                           std::uint32_t writers, double timeout_s) {
  constexpr int kPollMs = 5;
  constexpr std::uint32_t kBatch = 4;
  const dds_entity_t t =
      dds_create_topic(participant, ros::kDiagnosticArrayDesc, topics.status.c_str(), nullptr, nullptr);
  if (t < 0) return false;
  const Qos q = default_qos();
  const dds_entity_t r = dds_create_reader(participant, t, q.get(), nullptr);
  if (r < 0) return false;
  bool counted = false;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!counted && std::chrono::steady_clock::now() < end) {
    void* buf[kBatch] = {};
    dds_sample_info_t info[kBatch];
    const dds_return_t n = dds_take(r, buf, info, kBatch, kBatch);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const auto* a = static_cast<const ros::DiagnosticArray*>(buf[i]);
      for (std::uint32_t s = 0; s < a->status._length; ++s) {
        const ros::DiagnosticStatus& st = a->status._buffer[s];
        for (std::uint32_t k = 0; k < st.values._length; ++k) {
          const ros::KeyValue& kv = st.values._buffer[k];
          if (kv.key != nullptr && kv.value != nullptr && key == kv.key &&
              std::strtoul(kv.value, nullptr, 10) >= writers) {
            counted = true;
          }
        }
      }
    }
    if (n > 0) dds_return_loan(r, buf, n);
    if (!counted) std::this_thread::sleep_for(std::chrono::milliseconds(kPollMs));
  }
  dds_delete(r);
  return counted;
}

}  // namespace phalanx::bridge
