#pragma once
// The run mode's reference between two references of a stream (issue 11:
// a glove or `phalanx move` sends RPDO1 at 50-500 Hz, the loop runs at
// 1 kHz; an RPDO1 carries angles only, no velocity).
//
// Which interval: the finger measures it itself, in loop cycles between two
// accepted references, instead of taking a configured period. A glove's
// record rate depends on its model (18 or 22 sensors), its settings (the
// timestamp and status bytes) and the serial link, and the host's sending
// jitters with its scheduler; a fixed period would be wrong whenever one of
// them differs, and would have to be kept equal on both ends. The loop's
// cycle count is exact and costs nothing to read.
//
// What: a predictive first-order hold. With the last two references r[k-1]
// and r[k] arriving N cycles apart, the stream is predicted to be at
// r[k] + (r[k] - r[k-1]) = 2 r[k] - r[k-1] N cycles after r[k]. The output
// moves from where it was in the cycle before r[k] to that prediction in
// N + 1 equal increments, the increment over the period being the velocity
// feed-forward; then it holds (velocity 0) until the next reference. So
// - on a stream moving at constant velocity the output is exactly on it,
//   without the one-interval lag of interpolating between r[k-1] and r[k];
// - the output is continuous (no step at a new reference: the prediction
//   error is spread over the next interval, not jumped);
// - the velocity is at most limits.velocity_max (increments are clamped);
// - a stream that stops (no new reference) stops one interval later, at
//   most one interval's change past its last reference (then the joint
//   range clamp of the controller and the command timeout apply).
// A reference that arrives more than `max_gap_cycles` after the previous
// one (safety.heartbeat_timeout: in run no stream can pause longer without
// a heartbeat, so such a reference is a single command, not a stream
// sample) is taken as a step, as before this stream existed (the
// application's rate limiter after the stream then ramps it at velocity_max:
// finger_app.hpp, "Reference shaping"). A reference
// with a non-zero velocity is taken exactly as given: its sender shapes the
// trajectory itself.
//
// Scalar-generic (float, fixed::Q16), no heap, constant time.
#include <cstdint>

#include "control/finger/finger_types.hpp"
#include "control/scalar/math.hpp"

namespace phalanx::firmware {

template <typename T>
class ReferenceStream {
 public:
  using Vec3 = control::Vec3<T>;

  /// max_gap_cycles >= 1; rate_hz = 1 / loop period; velocity_max in rad/s.
  void configure(std::uint32_t max_gap_cycles, float rate_hz, float velocity_max) {
    max_gap_cycles_ = max_gap_cycles < 1U ? 1U : max_gap_cycles;
    rate_ = T(rate_hz);
    reach_ = T(velocity_max / rate_hz);
  }

  /// Hold `theta` at rest; the next reference starts a new stream.
  void reset(const Vec3& theta) {
    out_ = control::FingerReference<T>{};
    out_.theta = theta;
    increment_ = Vec3::Zero();
    left_ = 0;
    have_last_ = false;
  }

  /// An accepted reference, executed in loop cycle `cycle`.
  void on_reference(const Vec3& theta, const Vec3& theta_dot, std::uint32_t cycle) {
    const std::uint32_t gap = cycle - last_cycle_;
    const bool shaped = !(theta_dot(0) == T(0) && theta_dot(1) == T(0) && theta_dot(2) == T(0));
    if (shaped || !have_last_ || gap == 0U || gap > max_gap_cycles_) {
      out_.theta = theta;
      out_.theta_dot = shaped ? theta_dot : Vec3::Zero();
      increment_ = Vec3::Zero();
      left_ = 0;
    } else {
      // From the output of the previous cycle to the prediction in gap + 1 increments.
      const T steps = T(static_cast<float>(gap + 1U));
      for (int i = 0; i < 3; ++i) {
        const T target = theta(i) + (theta(i) - last_(i));
        increment_(i) = math::clamp((target - out_.theta(i)) / steps, T(-reach_), reach_);
      }
      left_ = gap + 1U;
    }
    out_.theta_ddot = Vec3::Zero();
    last_ = theta;
    last_cycle_ = cycle;
    have_last_ = !shaped;
  }

  /// This cycle's reference (call once per run cycle, after the commands).
  [[nodiscard]] const control::FingerReference<T>& step() {
    if (left_ > 0U) {
      out_.theta += increment_;
      out_.theta_dot = increment_ * rate_;
      --left_;
    } else if (have_last_) {
      out_.theta_dot = Vec3::Zero();
    }
    return out_;
  }

  [[nodiscard]] const control::FingerReference<T>& reference() const { return out_; }

 private:
  control::FingerReference<T> out_{};
  Vec3 increment_ = Vec3::Zero();  // rad per cycle
  Vec3 last_ = Vec3::Zero();       // the last reference received
  T rate_ = T(1000.0F);            // 1/s
  T reach_ = T(0.0063F);           // rad per cycle (velocity_max / rate)
  std::uint32_t max_gap_cycles_ = 20;
  std::uint32_t last_cycle_ = 0;
  std::uint32_t left_ = 0;  // increments still to apply
  bool have_last_ = false;
};

}  // namespace phalanx::firmware
