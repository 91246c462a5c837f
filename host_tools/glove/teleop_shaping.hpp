#pragma once
// Teleoperation, step 1: one glove sample -> the five fingers' joint
// references (issue 11, SPEC §6). Host only; allocation-free per sample
// (it is benchmarked per sample: tests/bench/bench_teleop.cpp).
//
// The chain, per sample:
//   1. map:    q = apply(HandMap, sample) (glove_mapping.hpp; which sensor
//              drives which joint: glove_calibration.hpp, default_assignment:
//              thumb dist <- IJ, abd <- TA, flex <- MPJ; index..little dist <-
//              0.5 PIJ + 0.5 DIJ (the distal reference from the PIP/DIP
//              sensors; an 18-sensor glove: PIJ alone), flex <- MPJ, abd <-
//              the abduction sensor beside the finger (middle: none));
//   2. clamp:  into the joint ranges; every clamped value is counted per
//              joint with its largest excursion (reported, never sent);
//   3. filter: first-order low-pass at `filter_hz` over the samples' own
//              time stamps (glove noise ~0.5 deg and one count of
//              quantisation; 0 = off);
//   4. limit:  at most `velocity_max` per joint (the step from the last
//              reference over the sample interval), so the finger's command
//              check (|theta_dot| <= its limits.velocity_max) and its
//              prediction between samples stay inside what it can do;
//   5. clamp:  again into the ranges (a guard: 3 and 4 keep a value inside
//              a convex range already).
// The state starts at the fingers' present joint angles (reset()), so the
// first samples bring the hand to the operator's pose at velocity_max.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "control/params/param.hpp"
#include "host_tools/glove/glove_mapping.hpp"
#include "host_tools/glove/glove_sample.hpp"

namespace phalanx::glove {

struct JointBounds {
  double lo = 0.0;  // rad
  double hi = 0.0;  // rad
};
/// [finger][dist, abd, flex]
using HandRanges = std::array<std::array<JointBounds, kJointsPerFinger>, kFingers>;

/// The controller's default joint ranges on every finger (control/limits:
/// dist 0..75 deg, abd +-20 deg, flex 0..75 deg), before a finger or the
/// URDF tells better.
[[nodiscard]] HandRanges default_ranges();

struct TeleopShapingConfig {
  float filter_hz = 20.0F;      // Hz, low-pass cut-off (0: off)
  float velocity_max = 4.0F;    // rad/s per joint (the finger allows 6.3 by default)
  float max_interval = 0.1F;    // s: a longer gap between samples counts as this long
  float stall_timeout = 0.05F;  // s without a sample: the glove stalled, the hand is stopped

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(control::ParamMeta{"filter_hz", "Hz", 0.0F, 200.0F, "low-pass cut-off of the references (0: off)"},
      self.filter_hz);
    v(control::ParamMeta{"velocity_max", "rad/s", 0.05F, 50.0F, "largest reference speed per joint"},
      self.velocity_max);
    v(control::ParamMeta{"max_interval", "s", 0.001F, 1.0F, "longest sample interval the filter and limit use"},
      self.max_interval);
    v(control::ParamMeta{"stall_timeout", "s", 0.005F, 2.0F, "no glove sample for this long stops the hand"},
      self.stall_timeout);
  }
  [[nodiscard]] control::Validation validate() const { return control::validate_ranges(*this); }
};

/// Steps 2-5 for one joint, shared by ReferenceShaper and the DDS bridge's
/// teleop topic (host_tools/bridge: the glove station on another machine
/// publishes the mapped angles, the bridge shapes them the same way).
struct ShapingStep {
  double alpha = 1.0;  // the low-pass's weight of the new sample
  double reach = 0.0;  // rad, the most the reference may move this sample
};
/// The step of a sample `dt_us` after the previous one (`started`: there was one).
[[nodiscard]] ShapingStep shaping_step(const TeleopShapingConfig& config, bool started, std::uint64_t dt_us);
/// Clamps `mapped` into `b` (a non-finite value holds `out`), filters it into
/// `filtered` and moves `out` towards it by at most the step's reach, inside
/// `b`. Returns how far `mapped` lay beyond the range (0: inside; NaN for a
/// non-finite value).
double shape_joint(double mapped, const JointBounds& b, const ShapingStep& step, bool started, double& filtered,
                   double& out);

/// Per joint: how many samples were clamped and the largest excursion.
struct ClampReport {
  std::array<std::array<std::uint32_t, kJointsPerFinger>, kFingers> count{};
  std::array<std::array<double, kJointsPerFinger>, kFingers> worst{};  // rad beyond the range
  std::uint32_t samples_clamped = 0;                                   // samples with at least one joint clamped
  /// "index flex: 12 samples, up to 4.1 deg beyond its range; ..." ("" if none).
  [[nodiscard]] std::string describe() const;
};

class ReferenceShaper {
 public:
  /// Throws std::invalid_argument naming the parameter or the joint whose
  /// range is empty.
  ReferenceShaper(const HandMap& map, const HandRanges& ranges, const TeleopShapingConfig& config);

  /// Start from the fingers' present joint angles (clamped into the ranges).
  void reset(const HandJoints& present);

  /// One glove sample (its host_time_us gives the interval) -> references.
  const HandJoints& shape(const GloveSample& sample);

  [[nodiscard]] const HandJoints& references() const { return out_; }
  /// The mapped angles of the last sample before any shaping (step 1).
  [[nodiscard]] const HandJoints& mapped() const { return mapped_; }
  [[nodiscard]] const ClampReport& clamps() const { return clamps_; }
  [[nodiscard]] const HandRanges& ranges() const { return ranges_; }
  [[nodiscard]] const TeleopShapingConfig& config() const { return config_; }

 private:
  HandMap map_;
  HandRanges ranges_;
  TeleopShapingConfig config_;
  HandJoints mapped_{};
  HandJoints filtered_{};
  HandJoints out_{};
  ClampReport clamps_{};
  std::uint64_t last_us_ = 0;
  bool started_ = false;  // a sample has been shaped since reset()
};

/// A map whose gains span each joint's range over the counts 20..235 of its
/// sensors (flat at 20) — a plausible uncalibrated glove, for tests, the
/// benchmark and a hand without a calibration file.
[[nodiscard]] HandMap nominal_map(const HandRanges& ranges);

/// The raw counts that give joint angles `q` through a map whose every used
/// joint reads its own sensors (nominal_map): the inverse of apply(), rounded
/// to whole counts and kept in 1..255. For synthetic recordings.
[[nodiscard]] GloveSample sample_for(const HandMap& map, const HandJoints& q, std::uint64_t t_us);

}  // namespace phalanx::glove
