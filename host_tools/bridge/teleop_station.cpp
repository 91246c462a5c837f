// The glove station on DDS (see teleop_station.hpp).
#include "host_tools/bridge/teleop_station.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string_view>
#include <thread>

#include "host_tools/bridge/bridge_error.hpp"
#include "host_tools/bridge/topics.hpp"

namespace phalanx::bridge {

namespace {

/// The glove's finger order (glove::HandJoints).
constexpr std::array<std::string_view, glove::kFingers> kGloveFingers{"thumb", "index", "middle", "ring", "little"};
constexpr std::int64_t kMatchPollMs = 5;
constexpr host::Micros kLeastPollSleep{100};  // no busy loop when the source asks for a poll now

}  // namespace

TeleopStation::TeleopStation(const board::sim_hand::HandDescription& hand, const TeleopStationOptions& o)
    : map_(hand),
      names_(topic_names(o.hand_name)),
      topic_(names_.teleop_references),
      match_timeout_s_(o.match_timeout_s) {
  if (o.station.empty()) throw BridgeError("teleop station: an empty station name");
  label_ = "station/" + o.station;
  glove_finger_.resize(hand.fingers.size(), glove::kFingers);
  for (std::size_t f = 0; f < hand.fingers.size(); ++f) {
    for (std::size_t g = 0; g < glove::kFingers; ++g) {
      if (hand.fingers[f].name == kGloveFingers[g]) glove_finger_[f] = g;
    }
    if (glove_finger_[f] == glove::kFingers) {
      throw BridgeError("teleop station: the hand's finger '" + hand.fingers[f].name +
                        "' is none of the glove's (thumb, index, middle, ring, little)");
    }
  }
  data_.assign(map_.size(), 0.0);
  dim_ = ros::MultiArrayDimension{label_.data(), static_cast<std::uint32_t>(data_.size()),
                                  static_cast<std::uint32_t>(data_.size())};
  ros::lend(msg_.layout.dim, std::span<ros::MultiArrayDimension>(&dim_, 1));
  ros::lend(msg_.data, std::span<double>(data_));

  participant_ = dds_create_participant(static_cast<dds_domainid_t>(o.domain), nullptr, nullptr);
  if (participant_ < 0) {
    throw BridgeError("DDS domain " + std::to_string(o.domain) + " cannot be joined: " + dds_strretcode(participant_));
  }
  const dds_entity_t t = dds_create_topic(participant_, ros::kFloat64MultiArrayDesc, topic_.c_str(), nullptr, nullptr);
  if (t < 0) throw BridgeError("DDS topic " + topic_ + ": " + dds_strretcode(t));
  // Reliable, keep all, offering the bridge's stall timeout as its deadline.
  const Qos q = command_writer_qos(static_cast<double>(glove::TeleopShapingConfig{}.stall_timeout));
  writer_ = dds_create_writer(participant_, t, q.get(), nullptr);
  if (writer_ < 0) throw BridgeError("DDS writer " + topic_ + ": " + dds_strretcode(writer_));
}

TeleopStation::~TeleopStation() {
  if (participant_ > 0) dds_delete(participant_);
}

bool TeleopStation::wait_for_bridge() const {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(match_timeout_s_);
  while (std::chrono::steady_clock::now() < end) {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(writer_, &st) >= 0 && st.current_count > 0) {
      // Then the bridge's side (topics.hpp): until its reader has matched
      // this writer, what the station writes is not delivered.
      const double left = std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
      return wait_for_bridge_count(participant_, names_, "teleop_references_writers", 1, std::max(left, 0.0));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(kMatchPollMs));
  }
  return false;
}

void TeleopStation::publish(const glove::HandJoints& q, std::int64_t source_ns) {
  for (std::size_t j = 0; j < map_.size(); ++j) {
    const JointSlot& s = map_.slot(j);
    data_[j] = q[glove_finger_[s.finger]][s.axis];  // glove axes: dist, abd, flex = the controller's
  }
  (void)(source_ns > 0 ? dds_write_ts(writer_, &msg_, source_ns) : dds_write(writer_, &msg_));
}

TeleopStationResult TeleopStation::run(glove::GloveSource& glove, const glove::HandMap& map,
                                       const std::atomic<bool>& stop) {
  TeleopStationResult r;
  const auto t0 = std::chrono::steady_clock::now();
  auto now = [&] { return std::chrono::duration_cast<host::Micros>(std::chrono::steady_clock::now() - t0); };
  for (;;) {
    if (stop.load()) {
      r.stop_reason = "interrupted";
      break;
    }
    const host::Micros t = now();
    if (const std::optional<glove::ArrivedSample> s = glove.poll(t)) {
      publish(glove::apply(map, s->sample));
      ++r.samples;
      continue;
    }
    if (std::string e = glove.ended(); !e.empty()) {
      r.stop_reason = e;
      break;
    }
    const host::Micros next = glove.next_poll(t);
    std::this_thread::sleep_for(next > t ? next - t : kLeastPollSleep);
  }
  r.duration_s = static_cast<double>(now().count()) * 1e-6;
  // Reliable: the last samples acknowledged before the station leaves.
  (void)dds_wait_for_acks(writer_, DDS_SECS(1));
  return r;
}

}  // namespace phalanx::bridge
