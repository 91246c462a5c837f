// Teleoperation: glove sample -> clamped, filtered, rate-limited references.
#include "host_tools/glove/teleop_shaping.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "control/limits/joint_limits.hpp"

namespace phalanx::glove {

namespace {

constexpr std::array<const char*, kFingers> kFingerNames{"thumb", "index", "middle", "ring", "little"};
constexpr std::array<const char*, kJointsPerFinger> kJointNames{"dist", "abd", "flex"};

// nominal_map(): the counts at the two ends of a joint's range.
constexpr double kCountLo = 20.0;
constexpr double kCountHi = 235.0;
constexpr double kCountMin = 1.0;    // a measured sensor never reads 0
constexpr double kCountMax = 255.0;  // one byte

/// Which sensors drive which joint (the assignment glove_calibration.hpp documents).
FingerMap assignment(std::size_t finger) {
  auto one = [](Sensor s) {
    JointSensorMap m;
    m.sensor = {static_cast<std::int8_t>(slot(s)), kNoSensor};
    m.weight = {1.0, 0.0};
    return m;
  };
  auto pip_dip = [](Sensor pip, Sensor dip) {
    JointSensorMap m;
    m.sensor = {static_cast<std::int8_t>(slot(pip)), static_cast<std::int8_t>(slot(dip))};
    m.weight = {0.5, 0.5};
    return m;
  };
  switch (finger) {
    case 0:
      return {one(Sensor::thumb_ip), one(Sensor::thumb_abduction), one(Sensor::thumb_mcp)};
    case 1:
      return {pip_dip(Sensor::index_pip, Sensor::index_dip), one(Sensor::middle_index_abduction),
              one(Sensor::index_mcp)};
    case 2:
      return {pip_dip(Sensor::middle_pip, Sensor::middle_dip), JointSensorMap{}, one(Sensor::middle_mcp)};
    case 3:
      return {pip_dip(Sensor::ring_pip, Sensor::ring_dip), one(Sensor::ring_middle_abduction), one(Sensor::ring_mcp)};
    default:
      return {pip_dip(Sensor::little_pip, Sensor::little_dip), one(Sensor::little_ring_abduction),
              one(Sensor::little_mcp)};
  }
}

}  // namespace

HandRanges default_ranges() {
  const control::JointLimitsConfig l{};
  HandRanges r{};
  for (auto& f : r) {
    f[0] = {static_cast<double>(l.dist_min), static_cast<double>(l.dist_max)};
    f[1] = {static_cast<double>(l.abd_min), static_cast<double>(l.abd_max)};
    f[2] = {static_cast<double>(l.flex_min), static_cast<double>(l.flex_max)};
  }
  return r;
}

std::string ClampReport::describe() const {
  std::string s;
  for (std::size_t f = 0; f < kFingers; ++f) {
    for (std::size_t j = 0; j < kJointsPerFinger; ++j) {
      if (count[f][j] == 0) continue;
      if (!s.empty()) s += "; ";
      const double deg = worst[f][j] * 180.0 / std::numbers::pi;
      std::array<char, 32> num{};
      (void)std::snprintf(num.data(), num.size(), "%.1f", deg);
      s += std::string(kFingerNames[f]) + " " + kJointNames[j] + ": " + std::to_string(count[f][j]) +
           " samples, up to " + num.data() + " deg beyond its range";
    }
  }
  return s;
}

ReferenceShaper::ReferenceShaper(const HandMap& map, const HandRanges& ranges, const TeleopShapingConfig& config)
    : map_(map), ranges_(ranges), config_(config) {
  if (const control::Validation v = config.validate(); !v.ok()) {
    throw std::invalid_argument("teleop." + std::string(v.field) + ": " + std::string(v.reason));
  }
  for (std::size_t f = 0; f < kFingers; ++f) {
    for (std::size_t j = 0; j < kJointsPerFinger; ++j) {
      const JointBounds b = ranges[f][j];
      if (!(b.lo <= b.hi) || !std::isfinite(b.lo) || !std::isfinite(b.hi)) {
        throw std::invalid_argument(std::string(kFingerNames[f]) + "_" + kJointNames[j] +
                                    ": joint range is empty or not finite");
      }
    }
  }
  HandJoints mid{};
  for (std::size_t f = 0; f < kFingers; ++f) {
    for (std::size_t j = 0; j < kJointsPerFinger; ++j) mid[f][j] = 0.5 * (ranges[f][j].lo + ranges[f][j].hi);
  }
  reset(mid);
}

void ReferenceShaper::reset(const HandJoints& present) {
  for (std::size_t f = 0; f < kFingers; ++f) {
    for (std::size_t j = 0; j < kJointsPerFinger; ++j) {
      out_[f][j] = std::clamp(present[f][j], ranges_[f][j].lo, ranges_[f][j].hi);
    }
  }
  filtered_ = out_;
  started_ = false;
}

ShapingStep shaping_step(const TeleopShapingConfig& config, bool started, std::uint64_t dt_us) {
  // The interval since the last sample (the first one: none, no history).
  double dt = static_cast<double>(config.max_interval);
  if (started) dt = std::min(dt, static_cast<double>(dt_us) * 1e-6);
  ShapingStep s;
  s.alpha = config.filter_hz > 0.0F
                ? 1.0 - std::exp(-2.0 * std::numbers::pi * static_cast<double>(config.filter_hz) * dt)
                : 1.0;
  s.reach = static_cast<double>(config.velocity_max) * dt;
  return s;
}

double shape_joint(double mapped, const JointBounds& b, const ShapingStep& step, bool started, double& filtered,
                   double& out) {
  double q = mapped;
  double beyond = q > b.hi ? q - b.hi : (q < b.lo ? b.lo - q : 0.0);
  if (!std::isfinite(q)) {
    q = out;
    beyond = std::numeric_limits<double>::quiet_NaN();
  } else if (beyond > 0.0) {
    q = std::clamp(q, b.lo, b.hi);
  }
  // The first sample after reset(): the filter starts on it, the limit still applies.
  filtered = started ? filtered + step.alpha * (q - filtered) : q;
  const double d = std::clamp(filtered - out, -step.reach, step.reach);
  out = std::clamp(out + d, b.lo, b.hi);
  return beyond;
}

const HandJoints& ReferenceShaper::shape(const GloveSample& sample) {
  mapped_ = glove::apply(map_, sample);
  const bool forward = started_ && sample.host_time_us >= last_us_;
  const ShapingStep step = shaping_step(config_, forward, forward ? sample.host_time_us - last_us_ : 0U);
  bool clamped = false;
  for (std::size_t f = 0; f < kFingers; ++f) {
    for (std::size_t j = 0; j < kJointsPerFinger; ++j) {
      const double beyond = shape_joint(mapped_[f][j], ranges_[f][j], step, started_, filtered_[f][j], out_[f][j]);
      if (!(beyond == 0.0)) {  // beyond the range, or not finite
        ++clamps_.count[f][j];
        clamps_.worst[f][j] = std::max(clamps_.worst[f][j], std::isfinite(beyond) ? beyond : 0.0);
        clamped = true;
      }
    }
  }
  if (clamped) ++clamps_.samples_clamped;
  last_us_ = sample.host_time_us;
  started_ = true;
  return out_;
}

HandMap nominal_map(const HandRanges& ranges) {
  HandMap m{};
  for (std::size_t f = 0; f < kFingers; ++f) {
    m[f] = assignment(f);
    for (std::size_t j = 0; j < kJointsPerFinger; ++j) {
      JointSensorMap& jm = m[f][j];
      if (jm.sensor[0] == kNoSensor) continue;  // a joint no sensor drives: 0 (gain and offset 0)
      const JointBounds b = ranges[f][j];
      jm.gain = (b.hi - b.lo) / (kCountHi - kCountLo);
      jm.offset = b.lo - kCountLo * jm.gain;
    }
  }
  return m;
}

GloveSample sample_for(const HandMap& map, const HandJoints& q, std::uint64_t t_us) {
  GloveSample s;
  s.host_time_us = t_us;
  s.sensor_count = static_cast<std::uint8_t>(kMaxSensors);
  // Every slot measured (22-sensor glove); unused ones rest mid-scale.
  s.raw.fill(static_cast<std::uint8_t>(128));
  for (std::size_t f = 0; f < kFingers; ++f) {
    for (std::size_t j = 0; j < kJointsPerFinger; ++j) {
      const JointSensorMap& m = map[f][j];
      if (m.sensor[0] == kNoSensor || m.gain == 0.0) continue;
      // Every sensor of the joint reads the same count c: the weighted sum is c.
      const double c = std::clamp(std::round((q[f][j] - m.offset) / m.gain), kCountMin, kCountMax);
      for (const std::int8_t k : m.sensor) {
        if (k != kNoSensor) s.raw[static_cast<std::uint8_t>(k)] = static_cast<std::uint8_t>(c);
      }
    }
  }
  return s;
}

}  // namespace phalanx::glove
