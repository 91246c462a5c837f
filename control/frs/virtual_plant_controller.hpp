#pragma once
// One function's virtual plant and its controller (thesis eq 3.15-3.22 as
// modified in §3.2; SPEC §4).
//
// For a function f (e.g. f_flex = q2 + q3 - 2 theta_flex_ref) the weighted
// auxiliary error is
//     e = w1 fdot + w2 f                                         (eq 3.26)
// and the virtual plant is  edot = w1 (fddot_des - fddot_eq) + w2 fdot
//                                = u - d,
// with input u = w1 fddot_des and lumped disturbance d = w1 fddot_eq - w2 fdot
// (everything the nominal model does not know: friction left over after
// compensation, the differential's coupling, reference acceleration).
// A disturbance observer with cut-off g estimates d from u and e alone,
//     d_hat = Q(u + g e) - g e,   Q = g/(s+g)
// (the plant "N s' = u - d" of control/observer with N = 1 and s = e), and
// the control law u = d_hat - k e gives  edot + k e = (1 - Q) d  ~ 0.
// So e decays at rate k and f then decays at rate w2/w1: with w1 = 1 and
// k = w2 = omega the nominal closed loop has a double pole at -omega, the
// same as a critically damped PD with kp = In omega^2, kd = 2 In omega.
//
// Discrete form (period ts, ZOH on Q, one-period input delay, see
// DisturbanceObserver):
//     e[k]      = w1 fdot[k] + w2 f[k]
//     d_hat[k]  = DOB(u_applied[k-1], e[k])
//     u[k]      = d_hat[k] - k e[k]
//     fddot_des = u[k] / w1
// Anti-windup: when the torque stage saturates, the caller reports the
// function acceleration actually applied (apply_saturation), and the DOB is
// fed that instead of the unconstrained u, so its estimate never integrates
// an input the plant did not receive.
#include "control/observer/disturbance_observer.hpp"
#include "control/params/param.hpp"

namespace phalanx::control {

struct VirtualPlantConfig {
  float w_velocity = 1.0F;    // w1: weight of fdot in e (dimensionless)
  float w_position = 60.0F;   // w2: weight of f in e (rad/s); f decays at w2/w1
  float gain = 60.0F;         // k: decay rate of e (1/s)
  float dob_cutoff = 240.0F;  // g: function-space DOB cut-off (rad/s)
  // Dead band of f (rad): |f| below it counts as 0, beyond it f is shifted
  // by it (continuous). Why: a finger held by stiction with |f| below what
  // the sensors resolve would otherwise have the DOB ramp its torque on the
  // quantisation residue alone (e const: u falls by (1 - a) k e per period),
  // at a rate set by where the encoder and the scalar's grid happen to round
  // -- in Q15.16 twice the float rate on the default thumb -- and a later move
  // starts from that wound-up torque. 0: off. Default: 2 counts of the
  // default 2^18 encoder (f sums two quantised motors), plus the Q15.16 grid.
  float position_deadband = 4.8e-5F;

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"w_velocity", "", 0.05F, 20.0F, "w1, weight of the function velocity in the auxiliary error"},
      self.w_velocity);
    v(ParamMeta{"w_position", "rad/s", 0.0F, 2000.0F, "w2, weight of the function in the auxiliary error"},
      self.w_position);
    v(ParamMeta{"gain", "1/s", 0.0F, 2000.0F, "k, decay rate of the auxiliary error"}, self.gain);
    v(ParamMeta{"dob_cutoff", "rad/s", 1.0F, 3000.0F, "g, cut-off of the function-space disturbance observer"},
      self.dob_cutoff);
    v(ParamMeta{"position_deadband", "rad", 0.0F, 0.01F,
                "dead band of the function: smaller |f| is not integrated (sensor and scalar resolution)"},
      self.position_deadband);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

template <typename T>
class VirtualPlantController {
 public:
  /// sample_period in s; input_delay_periods (0 or 1): periods between a
  /// sample and the output computed from it taking effect (the drive's
  /// computation delay), so that the DOB pairs each increment of e with the
  /// input that really acted over it. Not real-time: configuration time only.
  Validation configure(const VirtualPlantConfig& cfg, float sample_period, int input_delay_periods = 0) {
    if (const auto v = cfg.validate(); !v.ok()) return v;
    DisturbanceObserverConfig dob_cfg;
    dob_cfg.cutoff = cfg.dob_cutoff;
    dob_cfg.nominal = 1.0F;
    dob_cfg.sample_period = sample_period;
    if (const auto v = dob_.configure(dob_cfg); !v.ok()) return v;
    w1_ = T(cfg.w_velocity);
    w2_ = T(cfg.w_position);
    k_ = T(cfg.gain);
    inv_w1_ = T(1.0F / cfg.w_velocity);
    deadband_ = T(cfg.position_deadband);
    delayed_input_ = input_delay_periods > 0;
    return Validation::pass();
  }

  /// Bumpless start from the current state: no stored input, no estimate.
  void reset(T f, T fdot) {
    e_ = w1_ * fdot + w2_ * outside_deadband(f);
    dob_.reset(e_);
    u_applied_ = T(0);
    u_applied_before_ = T(0);
  }

  /// One control period: returns the desired function acceleration (rad/s^2).
  [[nodiscard]] T update(T f, T fdot) {
    e_ = w1_ * fdot + w2_ * outside_deadband(f);
    // The input that acted from the previous sample to this one.
    const T u_acted = delayed_input_ ? u_applied_before_ : u_applied_;
    u_applied_before_ = u_applied_;
    d_hat_ = dob_.update(u_acted, e_);
    const T u = d_hat_ - k_ * e_;
    u_applied_ = u;  // until the torque stage reports a saturation
    return u * inv_w1_;
  }

  /// The function acceleration that the plant really received this period
  /// (after torque/PWM saturation), for the DOB's next update (anti-windup).
  void apply_saturation(T fddot_applied) { u_applied_ = w1_ * fddot_applied; }

  [[nodiscard]] T auxiliary_error() const { return e_; }
  [[nodiscard]] T disturbance_estimate() const { return d_hat_; }

 private:
  /// f - clamp(f, -deadband, deadband).
  [[nodiscard]] T outside_deadband(T f) const {
    if (deadband_ < f) return f - deadband_;
    if (f < T(-deadband_)) return f + deadband_;
    return T(0);
  }

  DisturbanceObserver<T> dob_;
  T w1_{}, w2_{}, k_{}, inv_w1_{}, deadband_{};
  T e_{}, d_hat_{}, u_applied_{}, u_applied_before_{};
  bool delayed_input_ = false;
};

}  // namespace phalanx::control
