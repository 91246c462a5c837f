#pragma once
// The simulated finger's parameter set (board/sim/finger_plant.hpp uses it):
// plain structs with their ranges (visit_params) and validate(), and the
// thumb defaults. Target-safe: no exceptions, no heap, no file formats --
// reading and writing plant files is board/sim/finger_plant_host.hpp's
// (host only, TOML/JSON through param_file.hpp).
#include <cstdint>
#include <numbers>

#include "board/sim/param_ranges.hpp"
#include "control/params/param.hpp"

namespace phalanx::sim {

using control::ParamMeta;
using control::Validation;

/// Rotor + gear inertia per motor (output side) and link inertias about the
/// joint axes.
struct InertiaParams {
  double rotor1 = 2.0e-3;  // kg m^2
  double rotor2 = 2.0e-3;
  double rotor3 = 2.0e-3;
  double link_dist = 1.0e-4;  // about the distal axis (both outer links, coupled 1:1)
  double link_abd = 2.0e-4;   // about the abduction axis
  double link_flex = 2.5e-4;  // about the flexion axis
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v(ParamMeta{"rotor1", "kg m^2", 1.0e-6F, 1.0F, "rotor + gear inertia of motor 1, output side"}, self.rotor1);
    v(ParamMeta{"rotor2", "kg m^2", 1.0e-6F, 1.0F, "rotor + gear inertia of motor 2, output side"}, self.rotor2);
    v(ParamMeta{"rotor3", "kg m^2", 1.0e-6F, 1.0F, "rotor + gear inertia of motor 3, output side"}, self.rotor3);
    v(ParamMeta{"link_dist", "kg m^2", 0.0F, 1.0F, "link inertia about the distal joint axis"}, self.link_dist);
    v(ParamMeta{"link_abd", "kg m^2", 0.0F, 1.0F, "link inertia about the abduction axis"}, self.link_abd);
    v(ParamMeta{"link_flex", "kg m^2", 0.0F, 1.0F, "link inertia about the flexion axis"}, self.link_flex);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

/// Which friction effects are on (all motors).
struct FrictionEffects {
  bool viscous = true;
  bool coulomb = true;    // dry friction at all (Coulomb and stiction)
  bool stribeck = true;   // stiction above Coulomb near zero velocity (off: tau_s = c)
  bool asymmetry = true;  // direction-dependent dry friction
  bool ripple = true;     // position-dependent dry friction
  bool thermal = true;    // b and c drift with motor temperature
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v(ParamMeta{"viscous", "", 0.0F, 1.0F, "viscous friction b qdot"}, self.viscous);
    v(ParamMeta{"coulomb", "", 0.0F, 1.0F, "dry friction (Coulomb and stiction)"}, self.coulomb);
    v(ParamMeta{"stribeck", "", 0.0F, 1.0F, "Stribeck stiction tau_s above c near zero speed (off: tau_s = c)"},
      self.stribeck);
    v(ParamMeta{"asymmetry", "", 0.0F, 1.0F, "dry friction larger by (1 + asym) in the negative direction"},
      self.asymmetry);
    v(ParamMeta{"ripple", "", 0.0F, 1.0F, "position-dependent dry friction ripple"}, self.ripple);
    v(ParamMeta{"thermal", "", 0.0F, 1.0F, "b, c and tau_s scale by (1 + alpha (T - T_ref))"}, self.thermal);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

/// Friction of one motor (output side).
/// Slip level in the positive direction at speed |v|:
///   F+(v) = [c + (tau_s - c) exp(-(|v|/v_s)^2) + ripple_amp c sin(2 pi q / ripple_period)] * s_T
/// negative direction: F-(v) = (1 + asym) F+(v); stiction bounds F+(0), F-(0);
/// s_T = max(0, 1 + alpha (T - T_ref)); viscous b s_T.
struct MotorFrictionParams {
  double b = 0.35;      // N m s/rad
  double c = 0.40;      // N m
  double tau_s = 0.50;  // N m
  double v_s = 0.05;    // rad/s
  double asym = 0.0;
  double ripple_amp = 0.05;
  double ripple_period = 2.0 * std::numbers::pi / 20.0;  // rad
  double alpha = -0.005;                                 // 1/K
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v(ParamMeta{"b", "N m s/rad", 0.0F, 10.0F, "viscous friction coefficient"}, self.b);
    v(ParamMeta{"c", "N m", 0.0F, 10.0F, "Coulomb friction level (positive direction)"}, self.c);
    v(ParamMeta{"tau_s", "N m", 0.0F, 20.0F, "stiction (breakaway) level, >= c"}, self.tau_s);
    v(ParamMeta{"v_s", "rad/s", 1.0e-5F, 10.0F, "Stribeck velocity, exp(-(|v|/v_s)^2)"}, self.v_s);
    v(ParamMeta{"asym", "", -0.5F, 1.0F, "negative-direction dry friction = (1 + asym) x positive"}, self.asym);
    v(ParamMeta{"ripple_amp", "", 0.0F, 0.5F, "ripple amplitude as a fraction of c"}, self.ripple_amp);
    v(ParamMeta{"ripple_period", "rad", 1.0e-3F, 100.0F, "spatial period of the ripple (motor output angle)"},
      self.ripple_period);
    v(ParamMeta{"alpha", "1/K", -0.05F, 0.05F, "relative change of b, c, tau_s per kelvin above T_ref"}, self.alpha);
  }
  [[nodiscard]] Validation validate() const {
    if (const Validation r = validate_ranges(*this); !r.ok()) return r;
    if (tau_s < c) return Validation::fail("tau_s", "stiction must not be below the Coulomb level c");
    return Validation::pass();
  }
};

struct FrictionParams {
  FrictionEffects enable{};
  MotorFrictionParams motor1{0.35, 0.40, 0.50, 0.05, 0.0, 0.05, 2.0 * std::numbers::pi / 20.0, -0.005};
  MotorFrictionParams motor2{0.3900, 0.3241, 0.405125, 0.05, 0.05, 0.05, 2.0 * std::numbers::pi / 20.0, -0.005};
  MotorFrictionParams motor3{0.4243, 0.5344, 0.668, 0.05, 0.10, 0.05, 2.0 * std::numbers::pi / 20.0, -0.005};
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v.group("enable", self.enable);
    v.group("motor1", self.motor1);
    v.group("motor2", self.motor2);
    v.group("motor3", self.motor3);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

/// First-order thermal model per motor (same motor type for all three):
///   C_th dT/dt = k_loss tau_motor^2 - (T - T_amb) / R_th
struct ThermalParams {
  double capacity = 4.5;     // J/K
  double resistance = 22.0;  // K/W  (time constant R C ~ 100 s)
  double loss_coeff = 0.3;   // W/(N m)^2, copper loss per output torque squared
  double ambient = 25.0;     // degC, also the initial temperature
  double reference = 25.0;   // degC, where b and c have their nominal values
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v(ParamMeta{"capacity", "J/K", 1.0e-3F, 1.0e4F, "heat capacity of one motor"}, self.capacity);
    v(ParamMeta{"resistance", "K/W", 1.0e-3F, 1.0e3F, "thermal resistance motor to ambient"}, self.resistance);
    v(ParamMeta{"loss_coeff", "W/(N m)^2", 0.0F, 100.0F, "heat per output torque squared (copper loss)"},
      self.loss_coeff);
    v(ParamMeta{"ambient", "degC", -40.0F, 150.0F, "ambient (and initial) temperature"}, self.ambient);
    v(ParamMeta{"reference", "degC", -40.0F, 150.0F, "temperature of the nominal friction values"}, self.reference);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

/// tau_motor = kt * clamp(pwm, -pwm_max, pwm_max) (output side).
struct ActuatorParams {
  double kt = 3.0;       // N m per unit duty
  double pwm_max = 1.0;  // duty limit
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v(ParamMeta{"kt", "N m", 1.0e-3F, 100.0F, "output torque per unit PWM duty (tau_est = kt u)"}, self.kt);
    v(ParamMeta{"pwm_max", "", 0.0F, 1.0F, "PWM duty limit"}, self.pwm_max);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

/// Hard stops in joint space: one-sided spring-damper beyond each limit,
/// never pulling the joint back into the stop.
struct StopParams {
  double dist_min = 0.0;  // rad
  double dist_max = 75.0 * std::numbers::pi / 180.0;
  double abd_min = -20.0 * std::numbers::pi / 180.0;
  double abd_max = 20.0 * std::numbers::pi / 180.0;
  double flex_min = 0.0;
  double flex_max = 75.0 * std::numbers::pi / 180.0;
  double stiffness = 2000.0;  // N m/rad
  double damping = 2.0;       // N m s/rad
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v(ParamMeta{"dist_min", "rad", -3.2F, 3.2F, "distal joint lower stop"}, self.dist_min);
    v(ParamMeta{"dist_max", "rad", -3.2F, 3.2F, "distal joint upper stop"}, self.dist_max);
    v(ParamMeta{"abd_min", "rad", -3.2F, 3.2F, "abduction lower stop"}, self.abd_min);
    v(ParamMeta{"abd_max", "rad", -3.2F, 3.2F, "abduction upper stop"}, self.abd_max);
    v(ParamMeta{"flex_min", "rad", -3.2F, 3.2F, "flexion lower stop"}, self.flex_min);
    v(ParamMeta{"flex_max", "rad", -3.2F, 3.2F, "flexion upper stop"}, self.flex_max);
    v(ParamMeta{"stiffness", "N m/rad", 0.0F, 1.0e5F, "stop stiffness (keep sqrt(k/I) h well below 1)"},
      self.stiffness);
    v(ParamMeta{"damping", "N m s/rad", 0.0F, 1.0e3F, "stop damping while in contact"}, self.damping);
  }
  [[nodiscard]] Validation validate() const {
    if (const Validation r = validate_ranges(*this); !r.ok()) return r;
    if (!(dist_min < dist_max)) return Validation::fail("dist_max", "must be above dist_min");
    if (!(abd_min < abd_max)) return Validation::fail("abd_max", "must be above abd_min");
    if (!(flex_min < flex_max)) return Validation::fail("flex_max", "must be above flex_min");
    return Validation::pass();
  }
};

/// Gravity on the flexion axis: tau_grav_flex = -flex_torque cos(theta_flex - flex_offset).
struct GravityParams {
  double flex_torque = 0.0;  // N m (m g l of the finger about the flexion axis)
  double flex_offset = 0.0;  // rad (flexion angle at which the lever is horizontal)
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v(ParamMeta{"flex_torque", "N m", -10.0F, 10.0F, "gravity torque amplitude on the flexion axis (m g l)"},
      self.flex_torque);
    v(ParamMeta{"flex_offset", "rad", -3.2F, 3.2F, "flexion angle at which the gravity torque is largest"},
      self.flex_offset);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

/// The sensors as the firmware sees them, sampled at the end of every step().
struct SensorParams {
  double counts_per_rev = 262144.0;        // encoder counts per output revolution (2^18)
  double velocity_cutoff = 400.0;          // rad/s, low-pass after the backward difference
  double torque_noise_std = 0.005;         // N m, joint torque sensor noise
  double temperature_noise_std = 0.0;      // K
  double temperature_resolution = 0.0625;  // K (0 = not quantised)
  double seed = 1.0;                       // noise generator seed (an integer)
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v(ParamMeta{"counts_per_rev", "", 4.0F, 1.6777216e7F, "position counts per output revolution (an integer)"},
      self.counts_per_rev);
    v(ParamMeta{"velocity_cutoff", "rad/s", 1.0F, 1.0e5F, "cut-off of the velocity estimate's low-pass"},
      self.velocity_cutoff);
    v(ParamMeta{"torque_noise_std", "N m", 0.0F, 10.0F, "joint torque sensor noise, standard deviation"},
      self.torque_noise_std);
    v(ParamMeta{"temperature_noise_std", "K", 0.0F, 10.0F, "temperature sensor noise, standard deviation"},
      self.temperature_noise_std);
    v(ParamMeta{"temperature_resolution", "K", 0.0F, 10.0F, "temperature sensor resolution (0 = none)"},
      self.temperature_resolution);
    v(ParamMeta{"seed", "", 0.0F, 1.6777216e7F, "noise seed (an integer); same seed, same noise"}, self.seed);
  }
  [[nodiscard]] Validation validate() const {
    if (const Validation r = validate_ranges(*this); !r.ok()) return r;
    if (counts_per_rev != static_cast<double>(static_cast<std::int64_t>(counts_per_rev))) {
      return Validation::fail("counts_per_rev", "must be an integer");
    }
    if (seed != static_cast<double>(static_cast<std::int64_t>(seed))) {
      return Validation::fail("seed", "must be an integer");
    }
    return Validation::pass();
  }
};

struct IntegrationParams {
  double substeps = 10.0;  // per step() call (an integer)
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v(ParamMeta{"substeps", "", 1.0F, 1000.0F, "integration substeps per control period (an integer)"}, self.substeps);
  }
  [[nodiscard]] Validation validate() const {
    if (const Validation r = validate_ranges(*this); !r.ok()) return r;
    if (substeps != static_cast<double>(static_cast<std::int64_t>(substeps))) {
      return Validation::fail("substeps", "must be an integer");
    }
    return Validation::pass();
  }
};

/// Everything the plant needs. The defaults describe the thumb of the thesis
/// (SPEC §1-2; motor 2/3 b and c from table 2.5, motor 1 chosen alike;
/// tau_s = 1.25 c).
struct PlantParams {
  InertiaParams inertia{};
  FrictionParams friction{};
  ThermalParams thermal{};
  ActuatorParams actuator{};
  StopParams stops{};
  GravityParams gravity{};
  SensorParams sensors{};
  IntegrationParams integration{};
  template <class Self, class V>
  static void visit_params(Self& self, V& v) {
    v.group("inertia", self.inertia);
    v.group("friction", self.friction);
    v.group("thermal", self.thermal);
    v.group("actuator", self.actuator);
    v.group("stops", self.stops);
    v.group("gravity", self.gravity);
    v.group("sensors", self.sensors);
    v.group("integration", self.integration);
  }
  [[nodiscard]] Validation validate() const { return validate_ranges(*this); }
};

/// The thumb defaults (= PlantParams{}).
[[nodiscard]] inline PlantParams default_plant_params() { return PlantParams{}; }

}  // namespace phalanx::sim
