// The family of fingers' generator (host_tools/experiment/plant_family.hpp)
// and the family's judging (family.hpp) on fabricated run metrics: no
// closed loop runs here.
#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "board/sim/param_file.hpp"
#include "host_tools/experiment/closed_loop.hpp"
#include "host_tools/experiment/family.hpp"
#include "host_tools/experiment/metrics.hpp"
#include "host_tools/experiment/plant_family.hpp"

namespace ex = phalanx::experiment;
namespace sim = phalanx::sim;

namespace {

constexpr double kTorqueLimit = 2.5;  // N m, the controller's today

const sim::MotorFrictionParams& motor(const sim::PlantParams& p, int m) {
  return m == 0 ? p.friction.motor1 : (m == 1 ? p.friction.motor2 : p.friction.motor3);
}
double rotor(const sim::PlantParams& p, int m) {
  return m == 0 ? p.inertia.rotor1 : (m == 1 ? p.inertia.rotor2 : p.inertia.rotor3);
}

}  // namespace

TEST(PlantFamily, SameSeedSamePlantsOtherSeedOthers) {
  const sim::PlantParams base = sim::default_plant_params();
  const ex::FamilyRanges r;
  const ex::Family a = ex::generate_family(base, r, 7, 5, kTorqueLimit);
  const ex::Family b = ex::generate_family(base, r, 7, 5, kTorqueLimit);
  const ex::Family c = ex::generate_family(base, r, 8, 5, kTorqueLimit);
  ASSERT_EQ(a.plants.size(), 5U);
  for (std::size_t i = 0; i < a.plants.size(); ++i) {
    EXPECT_EQ(sim::write_param_string(a.plants[i].draw.plant), sim::write_param_string(b.plants[i].draw.plant));
    EXPECT_NE(sim::write_param_string(a.plants[i].draw.plant), sim::write_param_string(c.plants[i].draw.plant));
  }
  // A draw does not depend on the draws before it.
  const ex::PlantDraw d3 = ex::draw_plant(base, r, 7, 3);
  EXPECT_EQ(d3.plant.friction.motor2.c, ex::draw_plant(base, r, 7, 3).plant.friction.motor2.c);
}

TEST(PlantFamily, DrawsStayInsideTheDocumentedRanges) {
  const sim::PlantParams base = sim::default_plant_params();
  const ex::FamilyRanges r;
  double lowest_inertia = 10;
  double highest_inertia = 0;
  for (std::uint64_t d = 0; d < 400; ++d) {
    const ex::PlantDraw pd = ex::draw_plant(base, r, 11, d);
    for (int m = 0; m < 3; ++m) {
      const sim::MotorFrictionParams& f = motor(pd.plant, m);
      const sim::MotorFrictionParams& f0 = motor(base, m);
      const double fi = rotor(pd.plant, m) / rotor(base, m);
      lowest_inertia = std::fmin(lowest_inertia, fi);
      highest_inertia = std::fmax(highest_inertia, fi);
      EXPECT_GE(fi, r.inertia_min - 1e-12);
      EXPECT_LE(fi, r.inertia_max + 1e-12);
      EXPECT_GE(f.b / f0.b, r.b_min - 1e-12);
      EXPECT_LE(f.b / f0.b, r.b_max + 1e-12);
      EXPECT_GE(f.c / f0.c, r.c_min - 1e-12);
      EXPECT_LE(f.c / f0.c, r.c_max + 1e-12);
      EXPECT_GE(f.tau_s / f.c, r.stiction_min - 1e-12);
      EXPECT_LE(f.tau_s / f.c, r.stiction_max + 1e-12);
      EXPECT_LE(std::abs(f.asym), r.asym_max);
      EXPECT_GE(f.v_s, r.v_s_min - 1e-12);
      EXPECT_LE(f.v_s, r.v_s_max + 1e-12);
      EXPECT_GE(f.ripple_amp, 0.0);
      EXPECT_LE(f.ripple_amp, r.ripple_max);
      EXPECT_DOUBLE_EQ(pd.breakaway_nm[m], f.tau_s * (1.0 + std::fmax(f.asym, 0.0)));
    }
    EXPECT_LE(pd.plant.sensors.torque_noise_std, r.torque_noise_max);
    EXPECT_TRUE(pd.plant.sensors.validate().ok());
  }
  // The draws span the range (not stuck at one end).
  EXPECT_LT(lowest_inertia, 0.65);
  EXPECT_GT(highest_inertia, 1.7);
}

TEST(PlantFamily, BreakawayAboveHalfTheTorqueLimitIsRefusedNamingTheMotor) {
  const sim::PlantParams base = sim::default_plant_params();
  const ex::FamilyRanges r;
  ex::PlantDraw d = ex::draw_plant(base, r, 1, 0);
  d.plant.friction.motor3.tau_s = 1.2;
  d.plant.friction.motor3.c = 1.0;
  d.plant.friction.motor3.asym = 0.1;
  d.breakaway_nm[2] = 1.2 * 1.1;  // 1.32 > 1.25
  d.breakaway_nm[0] = d.breakaway_nm[1] = 0.5;
  const std::string why = ex::refusal_reason(d, r, kTorqueLimit);
  EXPECT_NE(why.find("motor 3"), std::string::npos) << why;
  EXPECT_NE(why.find("breakaway 1.320"), std::string::npos) << why;
  EXPECT_NE(why.find("stronger drive"), std::string::npos) << why;
  d.breakaway_nm[2] = 1.24;
  EXPECT_EQ(ex::refusal_reason(d, r, kTorqueLimit), "");

  // Every refusal of a real family is for a breakaway above the limit.
  const ex::Family fam = ex::generate_family(base, r, 3, 30, kTorqueLimit);
  EXPECT_FALSE(fam.refused.empty());
  for (const ex::RefusedDraw& rd : fam.refused) {
    const ex::PlantDraw again = ex::draw_plant(base, r, 3, rd.draw);
    double worst = 0;
    for (const double b : again.breakaway_nm) worst = std::fmax(worst, b);
    EXPECT_GT(worst, 0.5 * kTorqueLimit) << rd.reason;
  }
  for (const ex::FamilyMember& m : fam.plants) {
    for (const double b : m.draw.breakaway_nm) EXPECT_LE(b, 0.5 * kTorqueLimit);
  }
}

TEST(PlantFamily, NonPhysicalRangesAreRefusedWithTheReason) {
  const sim::PlantParams base = sim::default_plant_params();
  const auto refused_field = [&](ex::FamilyRanges r) -> std::string {
    try {
      (void)ex::generate_family(base, r, 1, 2, kTorqueLimit);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  ex::FamilyRanges r;
  r.stiction_min = 0.9;
  EXPECT_NE(refused_field(r).find("stiction_min: stiction below the Coulomb level"), std::string::npos);
  r = {};
  r.inertia_min = 1.5;
  r.inertia_max = 1.0;
  EXPECT_NE(refused_field(r).find("inertia_max"), std::string::npos);
  r = {};
  r.inertia_min = 0.0;
  EXPECT_NE(refused_field(r).find("inertia_min: an inertia factor must be positive"), std::string::npos);
  r = {};
  r.ripple_max = 1.0;
  EXPECT_NE(refused_field(r).find("ripple_max"), std::string::npos);
  r = {};
  r.asym_max = 1.0;
  EXPECT_NE(refused_field(r).find("asym_max"), std::string::npos);
  r = {};
  r.c_min = 3.0;  // every finger too strong for its drive
  r.c_max = 3.5;
  EXPECT_NE(refused_field(r).find("plants accepted"), std::string::npos);
  // The same checks on a ranges file, with the key named.
  ex::FamilyRanges loaded;
  const sim::ParamLoadResult lr = sim::load_param_string(
      "inertia_min = { value = 0.6, unit = \"\" }\ninertia_max = { value = 1.8, unit = \"\" }\n"
      "b_min = { value = 0.5, unit = \"\" }\nb_max = { value = 2.0, unit = \"\" }\n"
      "c_min = { value = 0.5, unit = \"\" }\nc_max = { value = 2.0, unit = \"\" }\n"
      "stiction_min = { value = 0.8, unit = \"\" }\nstiction_max = { value = 1.5, unit = \"\" }\n"
      "asym_max = { value = 0.2, unit = \"\" }\nv_s_min = { value = 0.01, unit = \"rad/s\" }\n"
      "v_s_max = { value = 0.1, unit = \"rad/s\" }\nripple_max = { value = 0.3, unit = \"\" }\n"
      "torque_noise_max = { value = 0.02, unit = \"N m\" }\nbreakaway_fraction = { value = 0.5, unit = \"\" }\n",
      "ranges.toml", loaded);
  ASSERT_FALSE(lr.ok());
  EXPECT_NE(lr.to_string().find("ranges.toml:7"), std::string::npos) << lr.to_string();
  EXPECT_NE(lr.to_string().find("stiction_min"), std::string::npos) << lr.to_string();
  EXPECT_DOUBLE_EQ(loaded.stiction_min, ex::FamilyRanges{}.stiction_min);  // untouched
}

TEST(PlantFamily, TruthTuningTakesThePlantsValues) {
  const sim::PlantParams base = sim::default_plant_params();
  const ex::PlantDraw d = ex::draw_plant(base, ex::FamilyRanges{}, 5, 2);
  phalanx::control::FingerControllerConfig c0;
  const phalanx::control::FingerControllerConfig c = ex::controller_for_truth(c0, d.plant, 2.0);
  EXPECT_FLOAT_EQ(c.friction[1].b, static_cast<float>(d.plant.friction.motor2.b));
  EXPECT_FLOAT_EQ(c.friction[2].c, static_cast<float>(d.plant.friction.motor3.c));
  EXPECT_FLOAT_EQ(c.frs_base.nominal_inertia_3, static_cast<float>(d.plant.inertia.rotor3));
  EXPECT_FLOAT_EQ(c.frs_distal.nominal_inertia_1, static_cast<float>(d.plant.inertia.rotor1));
  for (std::size_t m = 0; m < 3; ++m) EXPECT_GE(c.friction[m].tau_max, c0.friction[m].tau_max);
  EXPECT_TRUE(c.validate().ok());
}

TEST(FamilyJudging, DistributionMedianP95Worst) {
  std::vector<double> v;
  for (int i = 21; i >= 1; --i) v.push_back(i);
  v.push_back(std::nan(""));
  const ex::Distribution d = ex::distribution_of(v);
  EXPECT_EQ(d.n, 21U);
  EXPECT_DOUBLE_EQ(d.median, 11.0);
  EXPECT_DOUBLE_EQ(d.p95, 20.0);
  EXPECT_DOUBLE_EQ(d.worst, 21.0);
  EXPECT_TRUE(std::isnan(ex::distribution_of({}).median));
}

namespace {

// A plant whose runs all meet the bounds, FRS+FC at half PD+FC's RMS.
ex::PlantOutcome good_plant() {
  ex::PlantOutcome p;
  for (const ex::RunSpec& s : ex::family_runs(120.0, ex::default_family_pd_fc_shape())) {
    ex::RunMetrics m;
    m.rise_time_s = 0.05;
    m.overshoot_pct = 1.0;
    m.steady_state_error_deg = 0.01;
    m.rms_error_deg = s.controller == ex::Controller::pd_fc ? 0.4 : 0.2;
    m.cross_axis_peak_deg = 0.05;
    m.cross_axis_rms_deg = 0.01;
    p.runs.push_back({s, m});
  }
  return p;
}

ex::RunMetrics& metrics_of(ex::PlantOutcome& p, ex::Controller c, ex::Direction d, ex::Reference r, ex::Scalar s) {
  for (ex::RunResult& k : p.runs) {
    if (k.spec.controller == c && k.spec.direction == d && k.spec.reference == r && k.spec.scalar == s) {
      return k.metrics;
    }
  }
  throw std::logic_error("no such run");
}

}  // namespace

TEST(FamilyJudging, EachGatedBoundFailsThePlantAndSaysWhy) {
  ex::PlantOutcome p = good_plant();
  ex::judge_plant(p, 120.0);
  EXPECT_TRUE(p.pass);
  EXPECT_TRUE(p.failures.empty());
  EXPECT_DOUBLE_EQ(p.median_rms_ratio, 0.5);
  EXPECT_DOUBLE_EQ(p.worst_cross_peak_pct, 1.0);  // 0.05 of 5 deg

  // R3 is reported, not gated: PD+FC winning does not fail the plant.
  p = good_plant();
  metrics_of(p, ex::Controller::pd_fc, ex::Direction::e, ex::Reference::blended, ex::Scalar::float32).rms_error_deg =
      0.1;
  ex::judge_plant(p, 120.0);
  EXPECT_TRUE(p.pass);
  EXPECT_DOUBLE_EQ(p.worst_rms_ratio, 2.0);

  // R1: one steady-state error above 0.05 deg.
  p = good_plant();
  metrics_of(p, ex::Controller::frs_fc, ex::Direction::b, ex::Reference::blended, ex::Scalar::float32)
      .steady_state_error_deg = 0.06;
  metrics_of(p, ex::Controller::frs_fc, ex::Direction::b, ex::Reference::blended, ex::Scalar::fixed)
      .steady_state_error_deg = 0.06;
  ex::judge_plant(p, 120.0);
  EXPECT_FALSE(p.pass);
  ASSERT_FALSE(p.failures.empty());
  EXPECT_EQ(p.failures.front().substr(0, 3), "R1:");
  EXPECT_NE(p.failures.front().find("b blended"), std::string::npos) << p.failures.front();

  // R2: a cross-axis peak above 5 % of an abduction step.
  p = good_plant();
  metrics_of(p, ex::Controller::frs_fc, ex::Direction::c, ex::Reference::step, ex::Scalar::float32)
      .cross_axis_peak_deg = 0.3;
  metrics_of(p, ex::Controller::frs_fc, ex::Direction::c, ex::Reference::step, ex::Scalar::fixed).cross_axis_peak_deg =
      0.3;
  ex::judge_plant(p, 120.0);
  EXPECT_FALSE(p.pass);
  EXPECT_DOUBLE_EQ(p.worst_cross_peak_pct, 6.0);
  EXPECT_EQ(p.failures.front().substr(0, 3), "R2:");

  // R4: Q16 0.03 deg away from float on an RMS of 0.2 deg (bound 0.02).
  p = good_plant();
  metrics_of(p, ex::Controller::frs_fc, ex::Direction::g, ex::Reference::step, ex::Scalar::fixed).rms_error_deg = 0.23;
  ex::judge_plant(p, 120.0);
  EXPECT_FALSE(p.pass);
  EXPECT_NEAR(p.worst_q16_tolerance, 1.5, 1e-9);
  EXPECT_EQ(p.failures.front().substr(0, 3), "R4:");

  // A run that did not run fails the plant.
  p = good_plant();
  p.runs.pop_back();
  p.errors.push_back("frs_fc-h-blended: threw");
  ex::judge_plant(p, 120.0);
  EXPECT_FALSE(p.pass);
}

TEST(PlantFamily, TheObserversPairTheDelayedInputOnAHeavyFinger) {
  // Plant 0 of seed 1 (motor 2 at 1.75x the nominal inertia) with the
  // realistic drive (one period of computation delay): with the function
  // DOBs pairing each increment with the input that acted over it
  // (actuator.delay_periods = 1) the a step settles; pairing it with the last
  // output instead, the loop limit-cycles near 8 Hz with the torque at its
  // limit (measured 0.21 deg steady-state error).
  const sim::PlantParams base = sim::realistic_plant_params();
  const ex::Family fam = ex::generate_family(base, ex::FamilyRanges{}, 1, 1, kTorqueLimit);
  ASSERT_EQ(fam.plants.size(), 1U);
  const auto controller = ex::controller_for_truth(ex::thumb_controller_defaults(), fam.plants[0].draw.plant);
  ex::RunSpec spec;
  spec.controller = ex::Controller::frs_fc;
  spec.direction = ex::Direction::a;
  double sse[2] = {0, 0};
  for (int delay = 0; delay < 2; ++delay) {
    auto c = controller;
    c.actuator.delay_periods = static_cast<float>(delay);
    sse[delay] =
        ex::compute_metrics(spec, ex::run_closed_loop(spec, fam.plants[0].draw.plant, c)).steady_state_error_deg;
  }
  EXPECT_LT(sse[1], 0.01) << "delay paired";
  EXPECT_GT(sse[0], 0.1) << "delay not paired: the limit cycle";
}
