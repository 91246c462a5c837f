#pragma once
// `phalanx glove teleop --dds`: the glove station on another machine
// (issue 12). Instead of shaping references and writing them to a bus, the
// station maps each glove sample (the calibration's HandMap) and publishes
// the mapped joint angles on rt/<hand>/teleop_references (Float64MultiArray,
// one value per joint in the bridge's hand order, layout.dim[0].label =
// "station/NAME"). The bridge shapes them as local teleoperation does
// (clamp, low-pass, rate limit: BridgeParams teleop_*) and applies local
// teleoperation's stall timeout: a station that stops publishing (the glove
// ends, stalls or the station dies) leaves every finger idle within
// teleop_stall_timeout + one bridge loop.
//
// Host only; allocates at construction only (publish() lends its storage).
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <dds/dds.h>

#include "board/sim_hand/hand_description.hpp"
#include "host_tools/bridge/joint_names.hpp"
#include "host_tools/bridge/ros_types.hpp"
#include "host_tools/bridge/topics.hpp"
#include "host_tools/glove/glove_mapping.hpp"
#include "host_tools/glove/teleop_session.hpp"

namespace phalanx::bridge {

struct TeleopStationOptions {
  std::string hand_name = "hand";
  std::uint32_t domain = 0;
  std::string station = "glove";
  double match_timeout_s = 10.0;  // waiting for the bridge's teleop reader
};

struct TeleopStationResult {
  std::uint64_t samples = 0;  // published
  double duration_s = 0.0;
  std::string stop_reason;
};

class TeleopStation {
 public:
  /// Joins the domain, creates the writer. Throws BridgeError (a domain that
  /// cannot be joined, a hand name that is no ROS name, a hand without the
  /// glove's five fingers thumb..little).
  TeleopStation(const board::sim_hand::HandDescription& hand, const TeleopStationOptions& o);
  ~TeleopStation();
  TeleopStation(const TeleopStation&) = delete;
  TeleopStation& operator=(const TeleopStation&) = delete;

  /// Waits until a bridge's teleop reader matches and the bridge's status
  /// counts this station's writer (true), at most match_timeout_s.
  [[nodiscard]] bool wait_for_bridge() const;
  /// Publishes mapped angles ([finger thumb..little][dist, abd, flex], rad) in
  /// hand order, stamped now (or at `source_ns`, DDS time, when > 0: tests).
  void publish(const glove::HandJoints& q, std::int64_t source_ns = 0);
  /// Every sample of `glove` mapped through `map` and published, paced by the
  /// source (steady clock) until the glove ends or `stop` is set.
  [[nodiscard]] TeleopStationResult run(glove::GloveSource& glove, const glove::HandMap& map,
                                        const std::atomic<bool>& stop);

  [[nodiscard]] const JointMap& joints() const { return map_; }
  [[nodiscard]] const std::string& topic() const { return topic_; }

 private:
  JointMap map_;
  std::vector<std::size_t> glove_finger_;  // per hand finger: its index in the glove's order
  TopicNames names_;
  std::string topic_;
  std::string label_;
  std::vector<double> data_;
  ros::MultiArrayDimension dim_{};
  ros::Float64MultiArray msg_{};
  dds_entity_t participant_ = 0;
  dds_entity_t writer_ = 0;
  double match_timeout_s_ = 0.0;
};

}  // namespace phalanx::bridge
