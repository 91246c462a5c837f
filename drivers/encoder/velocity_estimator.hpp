#pragma once
// Velocity from a position in counts: backward difference, then a
// first-order low-pass.
//   v_raw[k] = (p[k] - p[k-1]) / T
//   v[k]     = v[k-1] + alpha (v_raw[k] - v[k-1])
// alpha from the cutoff by the backward-Euler (bilinear-free) mapping
//   alpha = wT / (1 + wT), w = 2 pi fc
// which needs no transcendental function and is stable for every fc > 0.
// Both T and alpha are parameters; the helper is only a convenience.
#include <cstdint>

namespace phalanx::drivers::encoder {

struct VelocityConfig {
  float sample_period_s = 0.001f;  // 1 kHz loop
  float alpha = 1.0f;              // 1: no filtering
};

[[nodiscard]] constexpr float lowpass_alpha(float cutoff_hz, float sample_period_s) {
  const float wt = 2.0f * 3.14159265358979f * cutoff_hz * sample_period_s;
  return wt <= 0.0f ? 1.0f : wt / (1.0f + wt);
}

class VelocityEstimator {
 public:
  constexpr explicit VelocityEstimator(const VelocityConfig& c = {}) { configure(c); }
  constexpr void configure(const VelocityConfig& c) {
    inv_t_ = c.sample_period_s > 0.0f ? 1.0f / c.sample_period_s : 0.0f;
    alpha_ = c.alpha < 0.0f ? 0.0f : (c.alpha > 1.0f ? 1.0f : c.alpha);
  }
  /// One sample: `delta` counts moved since the previous one. Returns counts/s.
  constexpr float update(std::int32_t delta) {
    const float raw = static_cast<float>(delta) * inv_t_;
    v_ += alpha_ * (raw - v_);
    return v_;
  }
  constexpr void reset(float v = 0.0f) { v_ = v; }
  [[nodiscard]] constexpr float velocity() const { return v_; }

 private:
  float inv_t_ = 0.0f;
  float alpha_ = 1.0f;
  float v_ = 0.0f;
};

}  // namespace phalanx::drivers::encoder
