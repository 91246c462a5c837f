#pragma once
// The hand's joint names on DDS and where each joint goes on the bus.
//
// Scheme of the hand's URDF (host_tools/hand/hand_model.hpp):
// "<finger>_abd", "<finger>_flex", "<finger>_pip" actuated, "<finger>_dip"
// mimicking the PIP joint. The bridge publishes and accepts the three
// actuated joints per finger (the DIP follows the PIP through the finger's
// 1:1 coupling, so commanding it would be redundant), fingers in hand.toml
// order, per finger abd, flex, pip: that is "hand order" of the command
// arrays. The controller's own order per finger is (dist, abd, flex), where
// dist is the PIP angle; JointSlot::axis is the index in that order.
//
// Until the URDF is given (--urdf), the names are generated from hand.toml
// in that scheme; with it, every generated name must be a joint of the URDF
// (check_against_urdf).
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "board/sim_hand/hand_description.hpp"

namespace phalanx::bridge {

inline constexpr std::size_t kJointsPerFinger = 3;
/// Suffixes in hand order and the controller axis (dist 0, abd 1, flex 2) of each.
inline constexpr std::array<std::string_view, kJointsPerFinger> kJointSuffixes{"_abd", "_flex", "_pip"};
inline constexpr std::array<std::size_t, kJointsPerFinger> kAxisOfSuffix{1, 2, 0};

struct JointSlot {
  std::size_t finger = 0;  // index in the hand description
  std::size_t axis = 0;    // controller order: 0 dist (PIP), 1 abd, 2 flex
};

class JointMap {
 public:
  explicit JointMap(const board::sim_hand::HandDescription& hand);

  [[nodiscard]] std::size_t size() const { return names_.size(); }
  [[nodiscard]] const std::vector<std::string>& names() const { return names_; }
  [[nodiscard]] const JointSlot& slot(std::size_t joint) const { return slots_[joint]; }
  /// The index of a joint name, or size() if it is not one of the hand's.
  [[nodiscard]] std::size_t index_of(std::string_view name) const;
  /// The hand-order index of (finger, axis).
  [[nodiscard]] static std::size_t joint_of(std::size_t finger, std::size_t axis);

 private:
  std::vector<std::string> names_;
  std::vector<JointSlot> slots_;
};

/// The joint names of a URDF file (urdfdom); throws BridgeError if it cannot be read.
[[nodiscard]] std::vector<std::string> urdf_joint_names(const std::string& path);

/// A URDF joint with its position limits (rad; `limited` false: continuous/fixed, no limits).
struct UrdfJoint {
  std::string name;
  double lo = 0.0;
  double hi = 0.0;
  bool limited = false;
};
/// The joints of a URDF file with their limits; throws BridgeError if it cannot be read.
[[nodiscard]] std::vector<UrdfJoint> urdf_joints(const std::string& path);

struct JointLimits;
/// Narrows `limits` (hand order, the fingers' committed ranges) to the
/// URDF's limits of the same joints, as local teleoperation does (the
/// intersection). Throws BridgeError naming a joint whose two ranges do not
/// overlap (nothing started).
void narrow_to_urdf(std::vector<JointLimits>& limits, const JointMap& map, const std::vector<UrdfJoint>& urdf,
                    const std::string& source);

/// Throws BridgeError listing every joint of `map` that `urdf_joints` lacks
/// (the hand file and the URDF disagree: nothing is started).
void check_against_urdf(const JointMap& map, const std::vector<std::string>& urdf_joints, const std::string& source);

}  // namespace phalanx::bridge
