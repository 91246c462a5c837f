#pragma once
// Everything one finger's controller needs, as one typed parameter set. This
// is the set the firmware stores, the CAN object dictionary exposes and the
// host's parameter files describe.
#include <array>
#include <cstdint>
#include <string_view>

#include "control/admittance/admittance.hpp"
#include "control/friction/friction_compensator.hpp"
#include "control/frs/base_joint_controller.hpp"
#include "control/limits/joint_limits.hpp"
#include "control/observer/disturbance_observer.hpp"
#include "control/params/param.hpp"
#include "control/pd/pd_controller.hpp"

namespace phalanx::control {

enum class ControllerKind : std::uint8_t { pd = 0, frs = 1 };
inline constexpr std::string_view kControllerKindNames[] = {"pd", "frs"};

/// Motor drive: duty = tau / kt, limited to +-pwm_max.
struct ActuatorConfig {
  float kt = 3.0F;       // torque per unit duty, output side (N m)
  float pwm_max = 1.0F;  // duty limit (normalised)
  // Periods from a sample to the duty computed from it taking effect (0 or 1).
  // 1 on the finger board: the loop samples at the start of its period and the
  // new compare values load at the next PWM update event. The observers pair
  // each measured increment with the input that acted over it; a mismatch
  // makes the function DOB differentiate u (a limit cycle at g = 800 rad/s on
  // heavy fingers).
  float delay_periods = 1.0F;

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"kt", "N m", 0.01F, 100.0F, "torque per unit duty on the output side"}, self.kt);
    v(ParamMeta{"pwm_max", "", 0.0F, 1.0F, "duty limit"}, self.pwm_max);
    v(ParamMeta{"delay_periods", "", 0.0F, 1.0F,
                "periods from a sample to its duty taking effect (0 or 1), for the observers"},
      self.delay_periods);
  }
  [[nodiscard]] Validation validate() const {
    if (const auto v = validate_ranges(*this); !v.ok()) return v;
    // The observers pair an increment with u[k-1] or u[k-2]: a fraction
    // would be silently rounded by the controller, so it is refused here.
    if (delay_periods != 0.0F && delay_periods != 1.0F) return Validation::fail("delay_periods", "not 0 or 1");
    return Validation::pass();
  }
};

/// PD baseline in motor space: one gain pair for the base motors, one for motor 1.
struct PdBaselineConfig {
  PdConfig base;
  PdConfig distal;

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v.group("base", self.base);
    v.group("distal", self.distal);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

/// The distal (motor 1) loop: the same virtual-plant scheme with the one
/// function f = q1 - theta_dist_ref.
struct FrsDistalConfig {
  VirtualPlantConfig function;
  float nominal_inertia_1 = 2.0e-3F;  // kg m^2, output side

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v.group("function", self.function);
    v(ParamMeta{"nominal_inertia_1", "kg m^2", 1.0e-5F, 0.1F, "nominal inertia of motor 1 (output side)"},
      self.nominal_inertia_1);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

/// The torque DOBs' one parameter. Their nominal inertia (each motor's) and
/// sample period (the finger's) are given by the finger at configure time,
/// so they are not in the set.
struct TorqueObserverFilterConfig {
  float cutoff = 200.0F;  // g, rad/s

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"cutoff", "rad/s", 0.1F, 1.0e4F, "observer cut-off g of Q = g/(s+g)"}, self.cutoff);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

/// A torque-level DOB per motor (eq 3.1-3.4). Not part of the thesis's final
/// controller; kept for the §5.2 comparison, where its output is fed back in
/// place of the friction model's.
struct TorqueObserverConfig {
  bool feedback = false;  // add the estimate to the motor torque
  TorqueObserverFilterConfig observer;

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"feedback", "", 0.0F, 1.0F, "feed the torque DOB estimate back"}, self.feedback);
    v.group("observer", self.observer);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

struct FingerControllerConfig {
  float sample_period = 1.0e-3F;  // s
  ControllerKind kind = ControllerKind::frs;
  ActuatorConfig actuator;
  JointLimitsConfig limits;
  AdmittanceConfig admittance;
  FrsBaseJointConfig frs_base;
  FrsDistalConfig frs_distal;
  PdBaselineConfig pd;
  std::array<FrictionCompensatorConfig, 3> friction;  // motors 1, 2, 3
  TorqueObserverConfig torque_observer;

  template <class Self, class V>
  static constexpr void visit_params(Self& self, V& v) {
    v(ParamMeta{"sample_period", "s", 1.0e-4F, 1.0e-2F, "control period"}, self.sample_period);
    v(ParamMeta{"kind", "", 0.0F, 1.0F, "base and distal controller", kControllerKindNames, 2}, self.kind);
    v.group("actuator", self.actuator);
    v.group("limits", self.limits);
    v.group("admittance", self.admittance);
    v.group("frs_base", self.frs_base);
    v.group("frs_distal", self.frs_distal);
    v.group("pd", self.pd);
    v.group("friction_motor1", self.friction[0]);
    v.group("friction_motor2", self.friction[1]);
    v.group("friction_motor3", self.friction[2]);
    v.group("torque_observer", self.torque_observer);
  }
  /// Sub-blocks that carry their own sample_period get the finger's at
  /// configure time; theirs is not read inside a finger.
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

}  // namespace phalanx::control
