#pragma once
// The synchronising base-joint controller (SPEC §4): two virtual plants in
// function space (abduction function f1, flexion function f2), back to motor
// space through T^-1, times the nominal motor inertia (eq 3.27). Friction
// compensation is added per motor by the caller; there is no torque-level
// DOB in this loop (the thesis dropped it: stiction over-compensation), the
// function-space DOBs absorb what the friction model misses.
//
// Under saturation (issue 9): when the motor torques do not fit the limit,
// the user sees the error across the move -- the synchronisation -- more than
// a slower move along it. fit_to_limit() keeps, in this order of priority,
//   1. the caller's extra torque (friction compensation: what each motor
//      needs just to follow; it differs between motors 2 and 3),
//   2. the synchronisation share: the desired function acceleration across
//      the auxiliary error e = (e_abd, e_flex),
//   3. the position share: the function acceleration along e,
// scaling 3 by the largest s in [0, 1] that fits both motors, then (only if
// 1 and 2 alone do not fit) 2 the same way; what is left beyond the limit is
// clipped by the caller. Along e is "the move": a flexion step makes e almost
// pure e_flex, so f_abd (q2 and q3 together) keeps its share; an abduction
// step makes e_abd the move and f_flex the synchronisation; a move along one
// motor is split along and across (1, 1) alike. Anti-windup stays in function
// space: the caller reports the torques applied (apply_saturation), so the
// position function's DOB learns the scaled acceleration, not the asked one.
// Cost: paid only in a saturated period (a reciprocal and up to three
// divisions); the caller tests the limit first.
#include "control/frs/function_transform.hpp"
#include "control/frs/virtual_plant_controller.hpp"
#include "control/scalar/fine_factor.hpp"
#include "control/scalar/math.hpp"

namespace phalanx::control {

struct FrsBaseJointConfig {
  VirtualPlantConfig abduction;       // f1 = q2 - q3 - 2 theta_abd_ref
  VirtualPlantConfig flexion;         // f2 = q2 + q3 - 2 theta_flex_ref
  float nominal_inertia_2 = 2.0e-3F;  // In of motor 2, output side (kg m^2)
  float nominal_inertia_3 = 2.0e-3F;  // In of motor 3, output side (kg m^2)
  bool saturation_priority = true;    // under saturation, the position share yields first (fit_to_limit)

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v.group("abduction", self.abduction);
    v.group("flexion", self.flexion);
    v(ParamMeta{"nominal_inertia_2", "kg m^2", 1.0e-5F, 0.1F, "nominal inertia of motor 2 (output side)"},
      self.nominal_inertia_2);
    v(ParamMeta{"nominal_inertia_3", "kg m^2", 1.0e-5F, 0.1F, "nominal inertia of motor 3 (output side)"},
      self.nominal_inertia_3);
    v(ParamMeta{"saturation_priority", "", 0.0F, 1.0F,
                "under saturation scale the position function's torque share before the synchronisation's"},
      self.saturation_priority);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

template <typename T>
class FrsBaseJointController {
 public:
  Validation configure(const FrsBaseJointConfig& cfg, float sample_period, int input_delay_periods = 0) {
    if (const auto v = cfg.validate(); !v.ok()) return v;
    if (const auto v = abd_.configure(cfg.abduction, sample_period, input_delay_periods); !v.ok()) return v;
    if (const auto v = flex_.configure(cfg.flexion, sample_period, input_delay_periods); !v.ok()) return v;
    inertia_2_ = FineFactor<T>(cfg.nominal_inertia_2);  // validated: in (0, 0.1], so held
    inertia_3_ = FineFactor<T>(cfg.nominal_inertia_3);
    inv_inertia_ << T(1.0F / cfg.nominal_inertia_2), T(1.0F / cfg.nominal_inertia_3);
    saturation_priority_ = cfg.saturation_priority;
    return Validation::pass();
  }

  /// q, qdot: motors (2, 3); theta_ref, theta_ref_dot: joints (abd, flex).
  void reset(const Vec2<T>& q, const Vec2<T>& qdot, const Vec2<T>& theta_ref, const Vec2<T>& theta_ref_dot) {
    const Vec2<T> f = FunctionTransform<T>::functions(q, theta_ref);
    const Vec2<T> fdot = FunctionTransform<T>::functions(qdot, theta_ref_dot);
    abd_.reset(f(0), fdot(0));
    flex_.reset(f(1), fdot(1));
  }

  /// Motor torques (2, 3) before friction compensation (N m).
  [[nodiscard]] Vec2<T> update(const Vec2<T>& q, const Vec2<T>& qdot, const Vec2<T>& theta_ref,
                               const Vec2<T>& theta_ref_dot) {
    const Vec2<T> f = FunctionTransform<T>::functions(q, theta_ref);
    const Vec2<T> fdot = FunctionTransform<T>::functions(qdot, theta_ref_dot);
    Vec2<T> fddot_des;
    fddot_des << abd_.update(f(0), fdot(0)), flex_.update(f(1), fdot(1));
    fddot_des_ = fddot_des;
    const Vec2<T> qddot_des = FunctionTransform<T>::inverse() * fddot_des;
    return times_inertia(qddot_des);
  }

  [[nodiscard]] bool saturation_priority() const { return saturation_priority_; }

  /// Motor torques (2, 3) = extra + this period's update() share, fitted into
  /// +-limit by the priorities above (extra, synchronisation, position).
  /// Call after update(), when extra + update() does not fit. limit > 0.
  [[nodiscard]] Vec2<T> fit_to_limit(const Vec2<T>& extra, T limit) const {
    // Direction of the move in function space, e scaled to max |e_i| = 1 so
    // that the dot products stay inside Q15.16 (e reaches ~100 on a step).
    const Vec2<T> e(abd_.auxiliary_error(), flex_.auxiliary_error());
    const T e_max = math::max(math::abs(e(0)), math::abs(e(1)));
    Vec2<T> along = fddot_des_;  // e = 0: everything is "the move"
    if (T(0) < e_max) {
      const Vec2<T> dir = e * (T(1) / e_max);
      along = dir * (fddot_des_.dot(dir) / dir.dot(dir));  // dir.dot(dir) in [1, 2]
    }
    const Mat2<T> t_inv = FunctionTransform<T>::inverse();
    const Vec2<T> position = times_inertia(t_inv * along);
    const Vec2<T> sync = times_inertia(t_inv * (fddot_des_ - along));
    const Vec2<T> kept = extra + sync;
    if (fits(kept, limit)) return kept + position * largest_share(kept, position, limit);
    return extra + sync * largest_share(extra, sync, limit);
  }

  /// Anti-windup: the torques the motors really got minus the friction
  /// compensation that was part of them (N m), i.e. In qddot as applied.
  void apply_saturation(const Vec2<T>& tau_inertial_applied) {
    const Vec2<T> qddot = inv_inertia_.cwiseProduct(tau_inertial_applied);
    const Vec2<T> fddot = FunctionTransform<T>::forward() * qddot;
    abd_.apply_saturation(fddot(0));
    flex_.apply_saturation(fddot(1));
  }

  [[nodiscard]] const VirtualPlantController<T>& abduction() const { return abd_; }
  [[nodiscard]] const VirtualPlantController<T>& flexion() const { return flex_; }

 private:
  /// In * qddot per motor, the inertias held finer than T (fine_factor.hpp: in
  /// Q15.16 the two could otherwise be rounded 0.5 % apart and desynchronise).
  [[nodiscard]] Vec2<T> times_inertia(const Vec2<T>& qddot) const {
    Vec2<T> tau;
    tau << inertia_2_(qddot(0)), inertia_3_(qddot(1));
    return tau;
  }
  static bool fits(const Vec2<T>& tau, T limit) { return !(limit < math::abs(tau(0))) && !(limit < math::abs(tau(1))); }
  /// The largest s in [0, 1] with |base_i + s add_i| <= limit for both i
  /// (0 where base alone is beyond the limit).
  static T largest_share(const Vec2<T>& base, const Vec2<T>& add, T limit) {
    T s = T(1);
    for (int i = 0; i < 2; ++i) {
      if (!(limit < math::abs(base(i) + add(i)))) continue;
      if (!(math::abs(base(i)) < limit)) return T(0);  // base alone at or beyond it: nothing to add
      // |base| < limit < |base + add|: add != 0, room has its sign, 0 < room / add < 1.
      const T room = (T(0) < add(i) ? limit : T(-limit)) - base(i);
      s = math::min(s, room / add(i));
    }
    return s;
  }

  VirtualPlantController<T> abd_, flex_;
  FineFactor<T> inertia_2_, inertia_3_;
  Vec2<T> inv_inertia_ = Vec2<T>::Zero();
  Vec2<T> fddot_des_ = Vec2<T>::Zero();  // of the last update(), for fit_to_limit()
  bool saturation_priority_ = true;
};

}  // namespace phalanx::control
