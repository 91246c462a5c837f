#pragma once
// Per-motor Coulomb + viscous friction compensation (SPEC §2).
//
//   tau_fc = c * ramp(v) + b * v,   clamped to +-tau_max
//
// ramp() replaces the sign() of the model (eq 2.3) by a regularised version:
//
//   ramp(v) = 0                                      for |v| <= v_dead
//           = sign(v) (|v| - v_dead) / (v_full - v_dead)   for v_dead < |v| < v_full
//           = sign(v)                                for |v| >= v_full
//
// Why not a bare sign(): at standstill the velocity estimate (encoder
// difference) flips between small positive and negative values with
// quantisation noise, so sign() would apply +c and -c on alternate cycles:
// a torque chatter of peak-to-peak 2c (about 1 N m for the thesis thumb) that
// excites the finger and the gears while it should be at rest.
// Why not a linear ramp through zero (c v / v_full near 0): torque in the
// direction of the measured velocity with slope c / v_full is a negative
// damping of that size (0.5 N m / 0.2 rad/s = 2.5 N m s/rad, several times
// the physical b): around standstill, where static friction no longer holds
// the finger, it amplifies every small motion and noise.
// The dead band |v| <= v_dead (chosen above the velocity quantisation noise)
// therefore produces no Coulomb torque at all at rest; the ramp then reaches
// full compensation at v_full.
//
// Velocity source: the measured velocity (compensates what really moves, but
// carries its noise), the reference velocity (Lee & Tomizuka feedforward:
// noise-free, but wrong while the motor lags or is held), or hybrid: per call
// the one of ramp(v_ref), ramp(v_meas) with the larger magnitude, and the
// velocity it came from for the viscous term; a tie goes to the reference
// (so a finger commanded to rest, with measurement noise in the dead band,
// gets exactly zero Coulomb torque).
//
// The viscous term b v with the measured velocity cancels the plant's viscous
// damping; with b identified correctly that is neutral, not destabilising.
// The limit tau_max caps over-compensation at stiction (Le Tien et al.).
//
// Standstill near the target (error window): even with the dead band, a
// measured-velocity Coulomb term excites a limit cycle where the loop has
// integral action (the FRS observers) and the plant has stiction above its
// Coulomb level. Stuck short of the target, the integral builds torque up to
// breakaway; the motor jumps, the measured velocity leaves the dead band and
// the compensation adds a full c on top of the stored torque; the motor
// overshoots, sticks on the other side, and the cycle repeats (on the
// simulated thumb, FRS+FC: 0.14-0.31 deg steady-state error against 0.003
// without FC). So the measured-velocity branch is scaled by
// min(1, |position error| / error_window): in full force during a move, it
// fades out as the motor arrives and is zero on target, where the loop's own
// integral action finishes the job alone. The reference-velocity branch is
// feedforward and needs no gate: it falls to zero when the reference stops.
// error_window = 0 disables the gate.
#include <array>
#include <cstdint>
#include <string_view>

#include "control/limits/representable.hpp"
#include "control/params/param.hpp"
#include "control/scalar/math.hpp"

namespace phalanx::control {

enum class VelocitySource : std::uint8_t { measured, reference, hybrid };
inline constexpr std::array<std::string_view, 3> velocity_source_names{"measured", "reference", "hybrid"};

struct FrictionCompensatorConfig {
  bool enabled = true;
  // Identify per motor (SPEC §2.2, thesis Table 2.5: b 0.39..0.42, c 0.32..0.53
  // for the thumb base motors). Zero until identified: compensation then adds
  // nothing, which is the safe starting point.
  float b = 0.0F;        // N m s/rad
  float c = 0.0F;        // N m
  float v_dead = 0.02F;  // rad/s
  float v_full = 0.2F;   // rad/s
  float tau_max = 1.0F;  // N m
  VelocitySource source = VelocitySource::hybrid;
  float error_window = 0.05F;  // rad (2.9 deg)

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"enabled", "", 0.0F, 1.0F, "friction compensation on"}, self.enabled);
    v(ParamMeta{"b", "N m s/rad", 0.0F, 10.0F, "viscous coefficient"}, self.b);
    v(ParamMeta{"c", "N m", 0.0F, 10.0F, "Coulomb torque"}, self.c);
    v(ParamMeta{"v_dead", "rad/s", 0.0F, 1.0F, "no Coulomb compensation at or below this speed"}, self.v_dead);
    v(ParamMeta{"v_full", "rad/s", 0.001F, 10.0F, "full Coulomb compensation at or above this speed"}, self.v_full);
    v(ParamMeta{"tau_max", "N m", 0.0F, 10.0F, "limit on the compensation torque"}, self.tau_max);
    v(ParamMeta{"source", "", 0.0F, 2.0F, "velocity used: measured, reference or hybrid", velocity_source_names.data(),
                static_cast<std::uint8_t>(velocity_source_names.size())},
      self.source);
    v(ParamMeta{"error_window", "rad", 0.0F, 1.0F,
                "measured-velocity Coulomb term fades out inside this position error (0: off)"},
      self.error_window);
  }

  [[nodiscard]] Validation validate() const {
    const Validation r = validate_ranges(*this);
    if (!r.ok()) return r;
    if (!(v_full - v_dead >= 0.001F)) return Validation::fail("v_full", "must exceed v_dead by at least 0.001 rad/s");
    return Validation::pass();
  }
};

template <typename T>
class FrictionCompensator {
 public:
  FrictionCompensator() { (void)configure(FrictionCompensatorConfig{}); }

  /// On failure nothing changes.
  Validation configure(const FrictionCompensatorConfig& cfg) {
    const Validation r = cfg.validate();
    if (!r.ok()) return r;
    const float inv_width = 1.0F / (cfg.v_full - cfg.v_dead);
    if (!detail::representable<T>(inv_width)) {
      return Validation::fail("v_full", "ramp too steep for the fixed-point format");
    }
    enabled_ = cfg.enabled;
    b_ = T(cfg.b);
    c_ = T(cfg.c);
    v_dead_ = T(cfg.v_dead);
    v_full_ = T(cfg.v_full);
    inv_width_ = T(inv_width);
    tau_max_ = T(cfg.tau_max);
    source_ = cfg.source;
    gate_on_ = cfg.error_window > 0.0F;
    inv_window_ = T(gate_on_ ? 1.0F / cfg.error_window : 0.0F);
    return Validation::pass();
  }

  /// The regularised sign, in [-1, 1] (see the file comment).
  [[nodiscard]] T ramp(T v) const {
    const T m = math::abs(v);
    if (!(v_dead_ < m)) return T(0);
    const T r = v_full_ <= m ? T(1) : math::min(T((m - v_dead_) * inv_width_), T(1));
    return v < T(0) ? T(-r) : r;
  }

  /// Compensation torque (N m) from the measured and reference velocities
  /// (rad/s) and the motor's position error q_ref - q (rad, for the gate).
  [[nodiscard]] T update(T v_measured, T v_reference, T position_error) const {
    if (!enabled_) return T(0);
    const T gate = gate_on_ ? math::min(T(math::abs(position_error) * inv_window_), T(1)) : T(1);
    T v = v_measured;
    T r = T(0);
    switch (source_) {
      case VelocitySource::measured:
        r = gate * ramp(v_measured);
        break;
      case VelocitySource::reference:
        v = v_reference;
        r = ramp(v_reference);
        break;
      case VelocitySource::hybrid:
      default: {
        const T rm = gate * ramp(v_measured);
        const T rr = ramp(v_reference);
        if (math::abs(rr) < math::abs(rm)) {
          r = rm;
        } else {
          v = v_reference;
          r = rr;
        }
        break;
      }
    }
    return math::clamp(T(c_ * r + b_ * v), T(-tau_max_), tau_max_);
  }

  [[nodiscard]] bool enabled() const { return enabled_; }
  [[nodiscard]] VelocitySource source() const { return source_; }

 private:
  bool enabled_ = false;
  T b_ = T(0);
  T c_ = T(0);
  T v_dead_ = T(0);
  T v_full_ = T(1);
  T inv_width_ = T(1);
  T tau_max_ = T(0);
  VelocitySource source_ = VelocitySource::hybrid;
  bool gate_on_ = false;
  T inv_window_ = T(0);
};

}  // namespace phalanx::control
