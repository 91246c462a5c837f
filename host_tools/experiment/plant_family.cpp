#include "host_tools/experiment/plant_family.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "board/sim/param_ranges.hpp"
#include "board/sim/thumb_controller_defaults.hpp"

namespace phalanx::experiment {
namespace {

using control::Validation;

// splitmix64 (Steele, Lea, Flood 2014): a well-mixed 64-bit stream from any
// seed; one stream per draw, so that draw d does not depend on the others.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    state += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = state;
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  }
  // Uniform in [0, 1): the top 53 bits.
  double unit() {
    constexpr double kTwoTo53 = 9007199254740992.0;
    return static_cast<double>(next() >> 11U) / kTwoTo53;
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
};

// The stream of draw d of seed s: its state mixes both (a different seed or
// draw gives an unrelated stream).
SplitMix64 stream_for(std::uint64_t seed, std::uint64_t draw) {
  SplitMix64 mix{seed};
  const std::uint64_t a = mix.next();
  SplitMix64 mix2{a ^ (draw * 0xD1B54A32D192ED03ULL)};
  return SplitMix64{mix2.next()};
}

sim::MotorFrictionParams& motor_friction(sim::PlantParams& p, int m) {
  return m == 0 ? p.friction.motor1 : (m == 1 ? p.friction.motor2 : p.friction.motor3);
}
double& rotor(sim::PlantParams& p, int m) {
  return m == 0 ? p.inertia.rotor1 : (m == 1 ? p.inertia.rotor2 : p.inertia.rotor3);
}

// The sensor seed must be an integer the plant file can hold (< 2^24).
constexpr std::uint64_t kSensorSeedModulus = 16777216ULL;

std::string fmt(const char* format, double a, double b = 0, double c = 0, double d = 0, double e = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c, d, e);
  return buf;
}

}  // namespace

Validation FamilyRanges::validate() const {
  if (const Validation r = sim::validate_ranges(*this); !r.ok()) return r;
  if (!(inertia_min > 0)) return Validation::fail("inertia_min", "an inertia factor must be positive");
  if (!(inertia_min <= inertia_max)) return Validation::fail("inertia_max", "must not be below inertia_min");
  if (!(b_min > 0)) return Validation::fail("b_min", "a viscous friction factor must be positive");
  if (!(b_min <= b_max)) return Validation::fail("b_max", "must not be below b_min");
  if (!(c_min > 0)) return Validation::fail("c_min", "a Coulomb friction factor must be positive");
  if (!(c_min <= c_max)) return Validation::fail("c_max", "must not be below c_min");
  if (!(stiction_min >= 1.0)) {
    return Validation::fail("stiction_min", "stiction below the Coulomb level is not physical (ratio >= 1)");
  }
  if (!(stiction_min <= stiction_max)) return Validation::fail("stiction_max", "must not be below stiction_min");
  if (!(asym_max < 1.0)) {
    return Validation::fail("asym_max", "an asymmetry of -100 % or less removes dry friction in one direction");
  }
  if (!(v_s_min > 0)) return Validation::fail("v_s_min", "a Stribeck velocity must be positive");
  if (!(v_s_min <= v_s_max)) return Validation::fail("v_s_max", "must not be below v_s_min");
  if (!(ripple_max < 1.0)) {
    return Validation::fail("ripple_max", "a ripple of 100 % of c or more makes dry friction vanish or turn negative");
  }
  if (!(breakaway_fraction > 0)) return Validation::fail("breakaway_fraction", "must be positive");
  return Validation::pass();
}

double controller_torque_limit_nm(const control::FingerControllerConfig& cfg) {
  return std::min(static_cast<double>(cfg.limits.torque_max),
                  static_cast<double>(cfg.actuator.kt) * static_cast<double>(cfg.actuator.pwm_max));
}

PlantDraw draw_plant(const sim::PlantParams& base, const FamilyRanges& r, std::uint64_t seed, std::uint64_t draw) {
  SplitMix64 g = stream_for(seed, draw);
  PlantDraw d;
  d.draw = draw;
  d.plant = base;
  // The order of the draws is part of the definition (same seed, same family).
  for (int m = 0; m < 3; ++m) {
    d.inertia_factor[m] = g.log_uniform(r.inertia_min, r.inertia_max);
    rotor(d.plant, m) *= d.inertia_factor[m];
  }
  for (int m = 0; m < 3; ++m) {
    sim::MotorFrictionParams& f = motor_friction(d.plant, m);
    d.b_factor[m] = g.log_uniform(r.b_min, r.b_max);
    d.c_factor[m] = g.log_uniform(r.c_min, r.c_max);
    d.stiction_ratio[m] = g.uniform(r.stiction_min, r.stiction_max);
    f.b *= d.b_factor[m];
    f.c *= d.c_factor[m];
    f.tau_s = f.c * d.stiction_ratio[m];
    f.asym = g.uniform(-r.asym_max, r.asym_max);
    f.v_s = g.log_uniform(r.v_s_min, r.v_s_max);
    f.ripple_amp = g.uniform(0.0, r.ripple_max);
    d.breakaway_nm[m] = f.tau_s * (1.0 + std::max(f.asym, 0.0));
  }
  d.plant.sensors.torque_noise_std = g.uniform(0.0, r.torque_noise_max);
  d.plant.sensors.seed = static_cast<double>(g.next() % kSensorSeedModulus);
  return d;
}

std::string refusal_reason(const PlantDraw& d, const FamilyRanges& r, double torque_limit_nm) {
  const double limit = r.breakaway_fraction * torque_limit_nm;
  for (int m = 0; m < 3; ++m) {
    if (d.breakaway_nm[m] > limit) {
      const sim::MotorFrictionParams& f =
          m == 0 ? d.plant.friction.motor1 : (m == 1 ? d.plant.friction.motor2 : d.plant.friction.motor3);
      return "motor " + std::to_string(m + 1) +
             fmt(": breakaway %.3f N m (tau_s %.3f N m x (1 + max(asym %.3f, 0))) exceeds %.2f of the controller's "
                 "torque limit %.3f N m",
                 d.breakaway_nm[m], f.tau_s, f.asym, r.breakaway_fraction, torque_limit_nm) +
             fmt(" (%.3f N m): this finger needs a stronger drive, not a better controller", limit);
    }
  }
  if (const Validation v = d.plant.validate(); !v.ok()) {
    return "not a valid plant: " + std::string(v.field) + ": " + std::string(v.reason);
  }
  return {};
}

Family generate_family(const sim::PlantParams& base, const FamilyRanges& ranges, std::uint64_t seed, int n,
                       double torque_limit_nm, std::uint64_t max_draws) {
  if (const Validation v = ranges.validate(); !v.ok()) {
    throw std::invalid_argument("family ranges: " + std::string(v.field) + ": " + std::string(v.reason));
  }
  if (n < 1) throw std::invalid_argument("the family needs at least one plant");
  if (!(torque_limit_nm > 0)) throw std::invalid_argument("the controller's torque limit must be positive");
  // Default budget: ten draws per plant (the default ranges refuse about a
  // quarter of the draws, so running out means the ranges leave too few).
  constexpr std::uint64_t kDefaultDrawsPerPlant = 10;
  if (max_draws == 0) max_draws = kDefaultDrawsPerPlant * static_cast<std::uint64_t>(n);
  Family fam;
  fam.seed = seed;
  fam.torque_limit_nm = torque_limit_nm;
  for (std::uint64_t d = 0; d < max_draws && fam.plants.size() < static_cast<std::size_t>(n); ++d) {
    PlantDraw pd = draw_plant(base, ranges, seed, d);
    if (std::string why = refusal_reason(pd, ranges, torque_limit_nm); !why.empty()) {
      fam.refused.push_back({d, std::move(why)});
      continue;
    }
    FamilyMember m;
    m.index = static_cast<int>(fam.plants.size());
    m.draw = pd;
    fam.plants.push_back(m);
  }
  if (fam.plants.size() < static_cast<std::size_t>(n)) {
    throw std::invalid_argument("only " + std::to_string(fam.plants.size()) + " of " + std::to_string(n) +
                                " plants accepted in " + std::to_string(max_draws) + " draws (first refusal: " +
                                (fam.refused.empty() ? std::string("none") : fam.refused.front().reason) + ")");
  }
  return fam;
}

control::FingerControllerConfig controller_for_truth(const control::FingerControllerConfig& base,
                                                     const sim::PlantParams& plant, double tau_max_over_c) {
  control::FingerControllerConfig cfg = base;
  const sim::MotorFrictionParams* motors[3] = {&plant.friction.motor1, &plant.friction.motor2, &plant.friction.motor3};
  for (std::size_t m = 0; m < 3; ++m) {
    cfg.friction[m].b = static_cast<float>(motors[m]->b);
    cfg.friction[m].c = static_cast<float>(motors[m]->c);
    cfg.friction[m].tau_max = std::max(cfg.friction[m].tau_max, static_cast<float>(tau_max_over_c * motors[m]->c));
  }
  cfg.frs_distal.nominal_inertia_1 = static_cast<float>(plant.inertia.rotor1);
  cfg.frs_base.nominal_inertia_2 = static_cast<float>(plant.inertia.rotor2);
  cfg.frs_base.nominal_inertia_3 = static_cast<float>(plant.inertia.rotor3);
  cfg.actuator.kt = static_cast<float>(plant.actuator.kt);
  cfg.actuator.pwm_max = static_cast<float>(plant.actuator.pwm_max);
  cfg.actuator.delay_periods = sim::controller_delay_periods(plant);
  return cfg;
}

}  // namespace phalanx::experiment
