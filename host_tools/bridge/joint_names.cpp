// Joint names of the hand on DDS (see joint_names.hpp).
#include "host_tools/bridge/joint_names.hpp"

#include <algorithm>

#include <urdf_parser/urdf_parser.h>

#include "host_tools/bridge/bridge_error.hpp"
#include "host_tools/bridge/command_gate.hpp"

namespace phalanx::bridge {

JointMap::JointMap(const board::sim_hand::HandDescription& hand) {
  names_.reserve(hand.fingers.size() * kJointsPerFinger);
  slots_.reserve(hand.fingers.size() * kJointsPerFinger);
  for (std::size_t f = 0; f < hand.fingers.size(); ++f) {
    for (std::size_t j = 0; j < kJointsPerFinger; ++j) {
      names_.push_back(hand.fingers[f].name + std::string(kJointSuffixes[j]));
      slots_.push_back({f, kAxisOfSuffix[j]});
    }
  }
}

std::size_t JointMap::index_of(std::string_view name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  return static_cast<std::size_t>(it - names_.begin());
}

std::size_t JointMap::joint_of(std::size_t finger, std::size_t axis) {
  const auto it = std::find(kAxisOfSuffix.begin(), kAxisOfSuffix.end(), axis);
  return finger * kJointsPerFinger + static_cast<std::size_t>(it - kAxisOfSuffix.begin());
}

std::vector<UrdfJoint> urdf_joints(const std::string& path) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  if (!model) throw BridgeError("--urdf " + path + ": not a readable URDF (urdfdom could not parse it)");
  std::vector<UrdfJoint> out;
  out.reserve(model->joints_.size());
  for (const auto& [name, joint] : model->joints_) {
    UrdfJoint j;
    j.name = name;
    if (joint && joint->limits && (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::PRISMATIC)) {
      j.lo = joint->limits->lower;
      j.hi = joint->limits->upper;
      j.limited = true;
    }
    out.push_back(std::move(j));
  }
  return out;
}

std::vector<std::string> urdf_joint_names(const std::string& path) {
  std::vector<std::string> names;
  for (UrdfJoint& j : urdf_joints(path)) names.push_back(std::move(j.name));
  return names;
}

void narrow_to_urdf(std::vector<JointLimits>& limits, const JointMap& map, const std::vector<UrdfJoint>& urdf,
                    const std::string& source) {
  for (std::size_t k = 0; k < map.size() && k < limits.size(); ++k) {
    const auto it =
        std::find_if(urdf.begin(), urdf.end(), [&](const UrdfJoint& u) { return u.name == map.names()[k]; });
    if (it == urdf.end() || !it->limited) continue;
    const double lo = std::max(limits[k].lo, it->lo);
    const double hi = std::min(limits[k].hi, it->hi);
    if (!(lo <= hi)) {
      throw BridgeError("joint " + map.names()[k] + ": the finger's range [" + std::to_string(limits[k].lo) + ", " +
                        std::to_string(limits[k].hi) + "] rad and " + source + "'s [" + std::to_string(it->lo) + ", " +
                        std::to_string(it->hi) + "] do not overlap; nothing started");
    }
    limits[k] = {lo, hi};
  }
}

void check_against_urdf(const JointMap& map, const std::vector<std::string>& urdf_joints, const std::string& source) {
  std::string missing;
  for (const std::string& n : map.names()) {
    if (std::find(urdf_joints.begin(), urdf_joints.end(), n) == urdf_joints.end()) {
      missing += (missing.empty() ? "" : ", ") + n;
    }
  }
  if (!missing.empty()) {
    throw BridgeError("the hand file's fingers do not match " + source + ": no joint " + missing +
                      " in the URDF (names <finger>_abd, _flex, _pip from hand.toml); nothing started");
  }
}

}  // namespace phalanx::bridge
