#pragma once
// One finger's controller: one bounded, allocation-free step per period.
//
//   reference --limits (position, and velocity towards a bound)--> admittance --> base joint (FRS or PD, motors 2, 3)
//                                    \-> distal joint (FRS or PD, motor 1)
//   + friction compensation per motor (+ torque DOB, for the §5.2 study)
//   --> torque limit (FRS base motors: synchronisation first, see
//   FrsBaseJointController::fit_to_limit) --> duty = tau / kt, saturated
//   --> anti-windup feedback
//
// It knows nothing of boards, clocks or buses: the firmware calls step() at
// its fixed rate with what it sampled, and writes the duties it gets back.
#include "control/finger/finger_controller_config.hpp"
#include "control/finger/finger_types.hpp"
#include "control/finger/representability_check.hpp"
#include "control/kinematics/finger_kinematics.hpp"
#include "control/limits/saturation.hpp"
#include "control/scalar/fine_factor.hpp"
#include "control/scalar/math.hpp"

namespace phalanx::control {

template <typename T>
class FingerController {
 public:
  /// Not real-time: converts the float parameter set into coefficients of T.
  /// On failure nothing changes and the reason names the parameter.
  Validation configure(const FingerControllerConfig& cfg_in) {
    if (const auto v = cfg_in.validate(); !v.ok()) return v;
    if (const auto v = check_representable<T>(cfg_in); !v.ok()) return v;  // every derived constant fits T
    FingerControllerConfig cfg = cfg_in;
    cfg.admittance.sample_period = cfg.sample_period;

    FingerController next;  // configure a copy: all or nothing
    next.kind_ = cfg.kind;
    if (const auto v = next.limits_.configure(cfg.limits); !v.ok()) return v;
    if (const auto v = next.admittance_.configure(cfg.admittance); !v.ok()) return v;
    const int delay = 0.5F < cfg.actuator.delay_periods ? 1 : 0;
    if (const auto v = next.frs_base_.configure(cfg.frs_base, cfg.sample_period, delay); !v.ok()) return v;
    if (const auto v = next.frs_distal_.configure(cfg.frs_distal.function, cfg.sample_period, delay); !v.ok()) {
      return v;
    }
    if (const auto v = next.pd_base_.configure(cfg.pd.base); !v.ok()) return v;
    if (const auto v = next.pd_distal_.configure(cfg.pd.distal); !v.ok()) return v;
    for (int j = 0; j < 3; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      FrictionCompensatorConfig fc = cfg.friction[uj];
      fc.enabled = true;  // always evaluated (telemetry, the §5.2 study); applied when cfg says so
      if (const auto v = next.friction_[uj].configure(fc); !v.ok()) return v;
      DisturbanceObserverConfig tdob;
      tdob.cutoff = cfg.torque_observer.observer.cutoff;
      tdob.sample_period = cfg.sample_period;
      tdob.nominal = j == 0 ? cfg.frs_distal.nominal_inertia_1
                            : (j == 1 ? cfg.frs_base.nominal_inertia_2 : cfg.frs_base.nominal_inertia_3);
      if (const auto v = next.torque_dob_[uj].configure(tdob); !v.ok()) return v;
      next.friction_enabled_[uj] = cfg.friction[uj].enabled;
    }
    next.torque_dob_feedback_ = cfg.torque_observer.feedback;
    next.inertia_1_ = FineFactor<T>(cfg.frs_distal.nominal_inertia_1);
    next.inv_inertia_1_ = T(1.0F / cfg.frs_distal.nominal_inertia_1);
    next.torque_max_ = T(math::min(cfg.limits.torque_max, cfg.actuator.kt * cfg.actuator.pwm_max));
    next.inv_kt_ = T(1.0F / cfg.actuator.kt);
    next.kt_ = T(cfg.actuator.kt);
    next.pwm_max_ = T(cfg.actuator.pwm_max);
    *this = next;
    return Validation::pass();
  }

  /// Bumpless start: observers primed from the present state, reference = here.
  void reset(const FingerMeasurement<T>& m) {
    const Vec3<T> theta = motor_to_joint(m.q);
    const Vec3<T> zero = Vec3<T>::Zero();
    admittance_.reset();
    frs_base_.reset(m.q.template tail<2>(), m.qdot.template tail<2>(), theta.template tail<2>(),
                    zero.template tail<2>());
    frs_distal_.reset(m.q(0) - theta(0), m.qdot(0));
    for (int j = 0; j < 3; ++j) torque_dob_[static_cast<std::size_t>(j)].reset(m.qdot(j));
    tau_applied_ = Vec3<T>::Zero();
  }

  /// One control period. Bounded: no loops over data, no allocation.
  [[nodiscard]] FingerCommand<T> step(const FingerReference<T>& ref, const FingerMeasurement<T>& m) {
    FingerCommand<T> out;

    // 1. Reference: inside the joint ranges (velocity feed-forward zeroed
    //    towards a bound it sits on), then shifted by the admittance.
    const FingerReference<T> limited = limits_.clamp(ref);
    const Vec3<T> theta_ref = admittance_.update(limited.theta, m.tau_joint);
    const Vec3<T>& theta_ref_dot = limited.theta_dot;
    const Vec3<T> q_ref = joint_to_motor(theta_ref);
    const Vec3<T> q_ref_dot = joint_to_motor(theta_ref_dot);

    // 2. Torque-level DOB per motor, fed with last period's applied torque.
    for (int j = 0; j < 3; ++j) {
      out.tau_disturbance(j) = torque_dob_[static_cast<std::size_t>(j)].update(tau_applied_(j), m.qdot(j));
    }

    // 3. The loop's own torque ("inertial" part: In * qddot_des for FRS).
    Vec3<T> tau_loop;
    if (kind_ == ControllerKind::frs) {
      const Vec2<T> tb = frs_base_.update(m.q.template tail<2>(), m.qdot.template tail<2>(),
                                          theta_ref.template tail<2>(), theta_ref_dot.template tail<2>());
      tau_loop << inertia_1_(frs_distal_.update(m.q(0) - q_ref(0), m.qdot(0) - q_ref_dot(0))), tb(0), tb(1);
    } else {
      tau_loop << pd_distal_.update(q_ref(0), q_ref_dot(0), m.q(0), m.qdot(0)),
          pd_base_.update(q_ref(1), q_ref_dot(1), m.q(1), m.qdot(1)),
          pd_base_.update(q_ref(2), q_ref_dot(2), m.q(2), m.qdot(2));
    }

    // 4. Friction compensation (always evaluated, for telemetry) and the sum.
    Vec3<T> tau_extra;
    for (int j = 0; j < 3; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      out.tau_friction(j) = friction_[uj].update(m.qdot(j), q_ref_dot(j), q_ref(j) - m.q(j));
      tau_extra(j) =
          (friction_enabled_[uj] ? out.tau_friction(j) : T(0)) + (torque_dob_feedback_ ? out.tau_disturbance(j) : T(0));
    }

    // 5. Torque limit and duty, with anti-windup from what was really applied.
    //    FRS base motors beyond the limit: synchronisation first (fit_to_limit).
    Vec3<T> tau = tau_loop + tau_extra;
    if (kind_ == ControllerKind::frs && frs_base_.saturation_priority() &&
        (torque_max_ < math::abs(tau(1)) || torque_max_ < math::abs(tau(2)))) {
      tau.template tail<2>() = frs_base_.fit_to_limit(tau_extra.template tail<2>(), torque_max_);
    }
    for (int j = 0; j < 3; ++j) {
      const auto sat = saturate(tau(j), torque_max_);
      const auto duty = saturate(sat.value * inv_kt_, pwm_max_);
      out.pwm(j) = duty.value;
      out.tau_cmd(j) = duty.value * kt_;
      out.saturated[j] = sat.saturated || duty.saturated;
    }
    tau_applied_ = out.tau_cmd;
    const Vec3<T> tau_inertial = out.tau_cmd - tau_extra;
    if (kind_ == ControllerKind::frs) {
      frs_base_.apply_saturation(tau_inertial.template tail<2>());
      frs_distal_.apply_saturation(tau_inertial(0) * inv_inertia_1_);
    }
    return out;
  }

  [[nodiscard]] const FrsBaseJointController<T>& base_joint() const { return frs_base_; }

 private:
  ControllerKind kind_ = ControllerKind::frs;
  JointLimits<T> limits_;
  Admittance<T> admittance_;
  FrsBaseJointController<T> frs_base_;
  VirtualPlantController<T> frs_distal_;
  PdController<T> pd_base_, pd_distal_;
  std::array<FrictionCompensator<T>, 3> friction_{};
  std::array<DisturbanceObserver<T>, 3> torque_dob_{};
  std::array<bool, 3> friction_enabled_{};
  bool torque_dob_feedback_ = false;
  FineFactor<T> inertia_1_;  // finer than T: fine_factor.hpp
  T inv_inertia_1_{}, torque_max_{}, inv_kt_{}, kt_{}, pwm_max_{};
  Vec3<T> tau_applied_ = Vec3<T>::Zero();
};

}  // namespace phalanx::control
