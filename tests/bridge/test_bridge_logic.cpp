// The bridge's decisions without DDS or a bus: which commands pass, which
// station owns the hand, hold and idle after a stream stops, trajectories,
// joint names against a URDF.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "host_tools/bridge/bridge_error.hpp"
#include "host_tools/bridge/command_gate.hpp"
#include "host_tools/bridge/joint_names.hpp"
#include "host_tools/bridge/stream_safety.hpp"
#include "host_tools/bridge/trajectory_player.hpp"

namespace phalanx::bridge {
namespace {

constexpr std::int64_t kNow = 1'000'000'000'000;

CommandGate two_joint_gate() { return CommandGate({{0.0, 1.0}, {-0.5, 0.5}}, 0.1); }

CommandIn command(std::span<const double> v, std::string_view label = "", std::uint64_t writer = 7) {
  CommandIn in;
  in.values = v;
  in.station_label = label;
  in.writer = writer;
  in.source_ns = kNow - 1'000'000;  // 1 ms old
  in.now_ns = kNow;
  return in;
}

TEST(BridgeGate, AcceptsAValidCommandAndWritesTheReferences) {
  CommandGate g = two_joint_gate();
  const double v[] = {0.5, -0.25};
  std::array<double, 2> out{};
  const GateResult r = g.check(command(v), false, out);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(out[0], 0.5);
  EXPECT_EQ(out[1], -0.25);
  ASSERT_TRUE(g.owner().has_value());
}

TEST(BridgeGate, RefusesWrongLengthNanRangeAndStaleWithoutChangingAnything) {
  CommandGate g = two_joint_gate();
  std::array<double, 2> out{9.0, 9.0};
  const std::vector<std::string> names{"thumb_abd", "thumb_flex"};
  const double three[] = {0.1, 0.1, 0.1};
  GateResult r = g.check(command(three), false, out);
  EXPECT_EQ(r.refusal, Refusal::wrong_length);
  EXPECT_NE(g.describe(r, command(three), names).find("3 values, the hand has 2 joints"), std::string::npos);
  const double nan[] = {0.1, std::numeric_limits<double>::quiet_NaN()};
  r = g.check(command(nan), false, out);
  EXPECT_EQ(r.refusal, Refusal::not_finite);
  EXPECT_EQ(r.joint, 1U);
  const double high[] = {1.5, 0.0};
  r = g.check(command(high), false, out);
  EXPECT_EQ(r.refusal, Refusal::out_of_range);
  EXPECT_NE(g.describe(r, command(high), names).find("thumb_abd = 1.5000 rad is outside its range"), std::string::npos);
  const double ok[] = {0.1, 0.1};
  CommandIn old = command(ok);
  old.source_ns = kNow - 200'000'000;  // 200 ms old, max 100 ms
  r = g.check(old, false, out);
  EXPECT_EQ(r.refusal, Refusal::stale);
  EXPECT_EQ(out[0], 9.0);  // nothing written
  EXPECT_FALSE(g.owner().has_value());
}

TEST(BridgeGate, ClampsInsteadOfRefusingForTeleopButNeverNan) {
  CommandGate g = two_joint_gate();
  std::array<double, 2> out{};
  const double high[] = {1.5, -2.0};
  ASSERT_TRUE(g.check(command(high), true, out).ok());
  EXPECT_EQ(out[0], 1.0);
  EXPECT_EQ(out[1], -0.5);
  const double inf[] = {std::numeric_limits<double>::infinity(), 0.0};
  EXPECT_EQ(g.check(command(inf), true, out).refusal, Refusal::not_finite);
}

TEST(BridgeGate, OneStationAtATimeUnlessItTakesOver) {
  CommandGate g = two_joint_gate();
  std::array<double, 2> out{};
  const double v[] = {0.5, 0.0};
  ASSERT_TRUE(g.check(command(v, "station/arm", 1), false, out).ok());
  // Another named station, and an anonymous writer: refused.
  EXPECT_EQ(g.check(command(v, "station/glove", 2), false, out).refusal, Refusal::other_station);
  EXPECT_EQ(g.check(command(v, "", 3), false, out).refusal, Refusal::other_station);
  // The same station from another writer (a restarted process) is the owner.
  EXPECT_TRUE(g.check(command(v, "station/arm", 4), false, out).ok());
  const GateResult t = g.check(command(v, "takeover/glove", 2), false, out);
  ASSERT_TRUE(t.ok());
  EXPECT_TRUE(t.took_over);
  EXPECT_EQ(g.owner()->view(), "glove");
  EXPECT_EQ(g.check(command(v, "station/arm", 1), false, out).refusal, Refusal::other_station);
  g.release();
  EXPECT_TRUE(g.check(command(v, "station/arm", 1), false, out).ok());
  EXPECT_EQ(g.check(command(v, "station/", 1), false, out).refusal, Refusal::bad_station);
}

TEST(BridgeSafety, StreamThatStopsIsHeldThenIdleWithinTheBound) {
  BridgeParams p;
  p.command_deadline = 0.05F;
  p.hold_time = 0.2F;
  StreamSafety s(p);
  EXPECT_EQ(s.on_command(1.0, 1.0), SafetyAction::start_run);
  EXPECT_EQ(s.on_command(1.01, 1.01), SafetyAction::none);
  EXPECT_EQ(s.tick(1.05), SafetyAction::none);  // 40 ms after the last command
  EXPECT_EQ(s.tick(1.061), SafetyAction::enter_hold);
  EXPECT_EQ(s.state(), StreamState::hold);
  EXPECT_EQ(s.tick(1.2), SafetyAction::none);
  EXPECT_EQ(s.tick(1.262), SafetyAction::enter_idle);  // hold_time after the hold began
  EXPECT_EQ(s.state(), StreamState::idle);
  EXPECT_EQ(s.on_command(2.0, 2.0), SafetyAction::start_run);
}

TEST(BridgeSafety, ACommandDuringHoldResumesAndATrajectoryCountsUntilItsEnd) {
  StreamSafety s{BridgeParams{}};
  (void)s.on_command(0.0, 1.0);  // a trajectory until t = 1 s
  EXPECT_EQ(s.tick(0.9), SafetyAction::none);
  EXPECT_EQ(s.on_deadline_missed(0.5), SafetyAction::none);  // still playing
  EXPECT_EQ(s.tick(1.06), SafetyAction::enter_hold);
  EXPECT_EQ(s.on_command(1.1, 1.1), SafetyAction::none);
  EXPECT_EQ(s.state(), StreamState::active);
  EXPECT_EQ(s.on_deadline_missed(1.12), SafetyAction::enter_hold);
}

TEST(BridgeParamsTest, KeepaliveMustBeatTheDeadline) {
  BridgeParams p;
  EXPECT_TRUE(p.validate().ok());
  p.keepalive_period = 0.01F;
  p.command_deadline = 0.008F;
  EXPECT_FALSE(p.validate().ok());
  p = BridgeParams{};
  p.hold_time = -1.0F;
  EXPECT_EQ(p.validate().field, "hold_time");
}

board::sim_hand::HandDescription two_fingers() {
  board::sim_hand::HandDescription h;
  h.fingers = {{"thumb", 1, ""}, {"index", 2, ""}};
  return h;
}

TEST(BridgeJoints, NamesFollowTheUrdfSchemeInHandOrder) {
  const JointMap m(two_fingers());
  ASSERT_EQ(m.size(), 6U);
  EXPECT_EQ(m.names()[0], "thumb_abd");
  EXPECT_EQ(m.names()[1], "thumb_flex");
  EXPECT_EQ(m.names()[2], "thumb_pip");
  EXPECT_EQ(m.names()[3], "index_abd");
  EXPECT_EQ(m.slot(2).axis, 0U);  // pip is the controller's dist
  EXPECT_EQ(m.slot(3).finger, 1U);
  EXPECT_EQ(JointMap::joint_of(1, 0), 5U);
  EXPECT_EQ(m.index_of("index_pip"), 5U);
  EXPECT_EQ(m.index_of("index_dip"), m.size());
}

TEST(BridgeJoints, AHandFileThatDoesNotMatchTheUrdfIsRefusedNamingTheJoints) {
  const JointMap m(two_fingers());
  std::vector<std::string> urdf{"thumb_abd", "thumb_flex", "thumb_pip", "thumb_dip"};
  try {
    check_against_urdf(m, urdf, "hand.urdf");
    FAIL() << "no refusal";
  } catch (const BridgeError& e) {
    EXPECT_NE(std::string(e.what()).find("no joint index_abd, index_flex, index_pip"), std::string::npos) << e.what();
  }
  urdf.insert(urdf.end(), {"index_abd", "index_flex", "index_pip"});
  EXPECT_NO_THROW(check_against_urdf(m, urdf, "hand.urdf"));
}

TEST(BridgeJoints, ReadsJointNamesFromAUrdfFile) {
  const std::filesystem::path f = std::filesystem::temp_directory_path() / "phalanx_bridge_test.urdf";
  std::ofstream(f) << R"(<robot name="h"><link name="palm"/><link name="a"/>
    <joint name="thumb_abd" type="revolute"><parent link="palm"/><child link="a"/>
    <limit lower="-0.3" upper="0.3" effort="1" velocity="1"/></joint></robot>)";
  const std::vector<std::string> names = urdf_joint_names(f.string());
  std::filesystem::remove(f);
  ASSERT_EQ(names.size(), 1U);
  EXPECT_EQ(names[0], "thumb_abd");
  EXPECT_THROW((void)urdf_joint_names("/nonexistent.urdf"), BridgeError);
}

// --urdf: the limits are the fingers' ranges narrowed to the URDF's, as local
// teleoperation intersects them; ranges that do not overlap are refused.
TEST(BridgeJoints, UrdfLimitsNarrowTheFingersRanges) {
  const std::filesystem::path f = std::filesystem::temp_directory_path() / "phalanx_bridge_test_limits.urdf";
  std::ofstream(f) << R"(<robot name="h"><link name="palm"/><link name="a"/><link name="b"/>
    <joint name="thumb_abd" type="revolute"><parent link="palm"/><child link="a"/>
    <limit lower="-0.2" upper="0.5" effort="1" velocity="1"/></joint>
    <joint name="thumb_flex" type="continuous"><parent link="a"/><child link="b"/></joint></robot>)";
  const std::vector<UrdfJoint> urdf = urdf_joints(f.string());
  std::filesystem::remove(f);
  const JointMap m(two_fingers());
  std::vector<JointLimits> limits(m.size(), JointLimits{-0.35, 0.35});
  narrow_to_urdf(limits, m, urdf, "hand.urdf");
  EXPECT_DOUBLE_EQ(limits[0].lo, -0.2);  // thumb_abd: [-0.35, 0.35] & [-0.2, 0.5]
  EXPECT_DOUBLE_EQ(limits[0].hi, 0.35);
  EXPECT_DOUBLE_EQ(limits[1].lo, -0.35);  // thumb_flex: continuous, no limits
  EXPECT_DOUBLE_EQ(limits[3].hi, 0.35);   // index_abd: not in the URDF
  std::vector<JointLimits> apart(m.size(), JointLimits{0.6, 0.9});
  try {
    narrow_to_urdf(apart, m, urdf, "hand.urdf");
    FAIL() << "no refusal";
  } catch (const BridgeError& e) {
    EXPECT_NE(std::string(e.what()).find("joint thumb_abd"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("do not overlap"), std::string::npos) << e.what();
  }
}

TEST(BridgeTrajectory, ChecksWholeThenInterpolatesFromTheStart) {
  const JointMap m(two_fingers());
  const std::vector<JointLimits> lim(6, JointLimits{-1.0, 1.0});
  const std::vector<double> start(6, 0.0);
  TrajectoryPlayer p;
  const std::string_view names[] = {"index_flex"};
  const double a[] = {0.4};
  const double b[] = {0.8};
  const TrajectoryPointIn pts[] = {{a, 1.0}, {b, 2.0}};
  ASSERT_EQ(p.load(m, lim, names, pts, start, 10.0), "");
  std::vector<double> out(6, 0.0);
  p.sample(10.5, out);
  EXPECT_NEAR(out[4], 0.2, 1e-12);
  p.sample(11.5, out);
  EXPECT_NEAR(out[4], 0.6, 1e-12);
  p.sample(13.0, out);
  EXPECT_NEAR(out[4], 0.8, 1e-12);
  EXPECT_EQ(out[0], 0.0);  // not named: unchanged
  EXPECT_TRUE(p.playing(11.9));
  EXPECT_FALSE(p.playing(12.1));
}

TEST(BridgeTrajectory, RefusesUnknownJointsRangeNanAndTimeOrder) {
  const JointMap m(two_fingers());
  const std::vector<JointLimits> lim(6, JointLimits{-1.0, 1.0});
  const std::vector<double> start(6, 0.0);
  TrajectoryPlayer p;
  const double a[] = {0.4};
  const TrajectoryPointIn one[] = {{a, 1.0}};
  const std::string_view unknown[] = {"index_dip"};
  EXPECT_NE(p.load(m, lim, unknown, one, start, 0.0).find("unknown joint 'index_dip'"), std::string::npos);
  const std::string_view names[] = {"index_flex"};
  const double high[] = {1.4};
  const TrajectoryPointIn out_of_range[] = {{high, 1.0}};
  EXPECT_NE(p.load(m, lim, names, out_of_range, start, 0.0).find("outside its range"), std::string::npos);
  const double nan[] = {std::nan("")};
  const TrajectoryPointIn not_finite[] = {{nan, 1.0}};
  EXPECT_NE(p.load(m, lim, names, not_finite, start, 0.0).find("not a finite number"), std::string::npos);
  const TrajectoryPointIn backwards[] = {{a, 1.0}, {a, 0.5}};
  EXPECT_NE(p.load(m, lim, names, backwards, start, 0.0).find("time_from_start must increase"), std::string::npos);
  const double two[] = {0.1, 0.2};
  const TrajectoryPointIn wrong[] = {{two, 1.0}};
  EXPECT_NE(p.load(m, lim, names, wrong, start, 0.0).find("2 positions for 1 joints"), std::string::npos);
  EXPECT_FALSE(p.playing(0.5));
}

}  // namespace
}  // namespace phalanx::bridge
