#pragma once
// The synchronising base-joint controller (SPEC §4): two virtual plants in
// function space (abduction function f1, flexion function f2), back to motor
// space through T^-1, times the nominal motor inertia (eq 3.27). Friction
// compensation is added per motor by the caller; there is no torque-level
// DOB in this loop (the thesis dropped it: stiction over-compensation), the
// function-space DOBs absorb what the friction model misses.
#include "control/frs/function_transform.hpp"
#include "control/frs/virtual_plant_controller.hpp"

namespace phalanx::control {

struct FrsBaseJointConfig {
  VirtualPlantConfig abduction;       // f1 = q2 - q3 - 2 theta_abd_ref
  VirtualPlantConfig flexion;         // f2 = q2 + q3 - 2 theta_flex_ref
  float nominal_inertia_2 = 2.0e-3F;  // In of motor 2, output side (kg m^2)
  float nominal_inertia_3 = 2.0e-3F;  // In of motor 3, output side (kg m^2)

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v.group("abduction", self.abduction);
    v.group("flexion", self.flexion);
    v(ParamMeta{"nominal_inertia_2", "kg m^2", 1.0e-5F, 0.1F, "nominal inertia of motor 2 (output side)"},
      self.nominal_inertia_2);
    v(ParamMeta{"nominal_inertia_3", "kg m^2", 1.0e-5F, 0.1F, "nominal inertia of motor 3 (output side)"},
      self.nominal_inertia_3);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

template <typename T>
class FrsBaseJointController {
 public:
  Validation configure(const FrsBaseJointConfig& cfg, float sample_period) {
    if (const auto v = cfg.validate(); !v.ok()) return v;
    if (const auto v = abd_.configure(cfg.abduction, sample_period); !v.ok()) return v;
    if (const auto v = flex_.configure(cfg.flexion, sample_period); !v.ok()) return v;
    inertia_ << T(cfg.nominal_inertia_2), T(cfg.nominal_inertia_3);
    inv_inertia_ << T(1.0F / cfg.nominal_inertia_2), T(1.0F / cfg.nominal_inertia_3);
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
    const Vec2<T> qddot_des = FunctionTransform<T>::inverse() * fddot_des;
    return inertia_.cwiseProduct(qddot_des);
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
  VirtualPlantController<T> abd_, flex_;
  Vec2<T> inertia_ = Vec2<T>::Zero();
  Vec2<T> inv_inertia_ = Vec2<T>::Zero();
};

}  // namespace phalanx::control
