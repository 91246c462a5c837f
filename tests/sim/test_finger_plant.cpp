// The finger plant against analytic expectations.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <Eigen/LU>

#include "board/sim/finger_plant_host.hpp"

namespace {

using Eigen::Vector3d;
using phalanx::sim::FingerPlant;
using phalanx::sim::make_plant;
using phalanx::sim::PlantParams;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
const Vector3d kMid(30.0 * kDeg, 5.0 * kDeg, 35.0 * kDeg);  // (dist, abd, flex), away from every stop

/// Coulomb + viscous only: no Stribeck, asymmetry, ripple, temperature, noise.
PlantParams clean() {
  PlantParams p;
  p.friction.enable.stribeck = false;
  p.friction.enable.asymmetry = false;
  p.friction.enable.ripple = false;
  p.friction.enable.thermal = false;
  p.sensors.torque_noise_std = 0.0;
  return p;
}

PlantParams frictionless() {
  PlantParams p = clean();
  p.friction.enable.coulomb = false;
  p.friction.enable.viscous = false;
  return p;
}

// ---------------------------------------------------------------------------

TEST(FingerPlant, FreeDecelerationMatchesClosedForm) {
  // m vdot = -b v - c  (v > 0):  v(t) = (v0 + c/b) e^{-b t/m} - c/b, stops at
  // t* = (m/b) ln(1 + b v0 / c) at q* = (m/b)(v0 - (c/b) ln(1 + b v0/c)), then stays.
  PlantParams p = clean();
  p.integration.substeps = 100;
  FingerPlant plant = make_plant(p);
  plant.reset(kMid);
  const double m = plant.mass_matrix()(0, 0);
  const double b = p.friction.motor1.b;
  const double c = p.friction.motor1.c;
  const double v0 = 10.0;
  const Vector3d q0 = plant.truth().q;
  plant.set_motor_state(q0, Vector3d(v0, 0.0, 0.0));
  const double t_stop = (m / b) * std::log(1.0 + b * v0 / c);
  const double q_stop = (m / b) * (v0 - (c / b) * std::log(1.0 + b * v0 / c));

  const double dt = 1.0e-4;
  double t = 0.0;
  double t_stop_sim = -1.0;
  double worst = 0.0;
  for (int k = 0; k < 400; ++k) {
    plant.step(Vector3d::Zero(), dt);
    t += dt;
    const double v = plant.truth().qdot(0);
    if (t < t_stop) {
      const double expected = (v0 + c / b) * std::exp(-b * t / m) - c / b;
      worst = std::max(worst, std::abs(v - expected));
    }
    if (v == 0.0 && t_stop_sim < 0.0) t_stop_sim = t;
  }
  EXPECT_LT(worst, 0.01 * v0) << "velocity off the closed form";
  ASSERT_GT(t_stop_sim, 0.0);
  EXPECT_NEAR(t_stop_sim, t_stop, 2.0 * dt);
  EXPECT_NEAR(plant.truth().q(0) - q0(0), q_stop, 1.0e-3 * q_stop);
  // Stopped means stopped: exactly zero velocity, no creep.
  const double q_end = plant.truth().q(0);
  for (int k = 0; k < 1000; ++k) plant.step(Vector3d::Zero(), dt);
  EXPECT_EQ(plant.truth().qdot(0), 0.0);
  EXPECT_EQ(plant.truth().q(0), q_end);
  EXPECT_TRUE(plant.truth().stuck[0]);
  // The other motors never moved.
  EXPECT_EQ(plant.truth().q(1), q0(1));
  EXPECT_EQ(plant.truth().q(2), q0(2));
}

TEST(FingerPlant, FreeDecelerationCoupledMotorNegative) {
  // Motor 3 sliding backwards alone, no coupling (equal link inertias): the
  // same closed form with m = M33, and motor 2 stays put although it shares M.
  PlantParams p = clean();
  p.integration.substeps = 100;
  p.inertia.link_abd = p.inertia.link_flex;
  FingerPlant plant = make_plant(p);
  plant.reset(kMid);
  ASSERT_EQ(plant.mass_matrix()(1, 2), 0.0);
  const double m = plant.mass_matrix()(2, 2);
  const double b = p.friction.motor3.b;
  const double c = p.friction.motor3.c;
  const double v0 = 5.0;
  const Vector3d q0 = plant.truth().q;
  plant.set_motor_state(q0, Vector3d(0.0, 0.0, -v0));
  const double dt = 1.0e-4;
  double worst = 0.0;
  const double t_stop = (m / b) * std::log(1.0 + b * v0 / c);
  for (int k = 1; k * dt < t_stop; ++k) {
    plant.step(Vector3d::Zero(), dt);
    const double expected = -((v0 + c / b) * std::exp(-b * k * dt / m) - c / b);
    worst = std::max(worst, std::abs(plant.truth().qdot(2) - expected));
  }
  EXPECT_LT(worst, 0.01 * v0);
  for (int k = 0; k < 100; ++k) plant.step(Vector3d::Zero(), dt);
  EXPECT_EQ(plant.truth().qdot(2), 0.0);
  EXPECT_EQ(plant.truth().q(1), q0(1));
}

TEST(FingerPlant, BelowStictionNeverMoves) {
  // All effects on (ripple, asymmetry, temperature). Torque at 90 % of the
  // smallest breakaway level anywhere: nothing may move, not by one ulp.
  const PlantParams p;
  const phalanx::sim::MotorFrictionParams* f[3] = {&p.friction.motor1, &p.friction.motor2, &p.friction.motor3};
  for (const double dir : {1.0, -1.0}) {
    FingerPlant plant = make_plant(p);
    plant.reset(kMid);
    const Vector3d q0 = plant.truth().q;
    Vector3d pwm;
    for (int j = 0; j < 3; ++j) {
      const double lowest = f[j]->tau_s - f[j]->ripple_amp * f[j]->c;  // the negative side is higher (asym >= 0)
      pwm(j) = dir * 0.9 * lowest / p.actuator.kt;
    }
    for (int k = 0; k < 2000; ++k) plant.step(pwm, 1.0e-3);
    EXPECT_EQ(plant.truth().q, q0) << "dir " << dir;
    EXPECT_EQ(plant.truth().qdot, Vector3d::Zero());
    EXPECT_TRUE(plant.truth().stuck[0] && plant.truth().stuck[1] && plant.truth().stuck[2]);
    EXPECT_EQ(plant.truth().friction_dissipated, 0.0);
  }
}

TEST(FingerPlant, ExternalTorqueBelowStictionNeverMoves) {
  const PlantParams p;
  FingerPlant plant = make_plant(p);
  plant.reset(kMid);
  const Vector3d q0 = plant.truth().q;
  // A flexion torque reaches motors 2 and 3 as tau/2 each (J^T).
  plant.set_external_torque(Vector3d(0.3, 0.0, 0.6));
  for (int k = 0; k < 1000; ++k) plant.step(Vector3d::Zero(), 1.0e-3);
  EXPECT_EQ(plant.truth().q, q0);
  // The link-side torque sensor reads the drive holding the load.
  EXPECT_NEAR(plant.truth().tau_joint(2), -0.6, 1e-12);
  EXPECT_NEAR(plant.truth().tau_joint(0), -0.3, 1e-12);
}

TEST(FingerPlant, BreakawayExactlyAtStiction) {
  PlantParams p = clean();
  p.friction.enable.stribeck = true;
  p.friction.enable.asymmetry = true;
  const double ts1 = p.friction.motor1.tau_s;
  const double ts3_neg = p.friction.motor3.tau_s * (1.0 + p.friction.motor3.asym);
  const double kt = p.actuator.kt;
  struct Case {
    Vector3d pwm;
    bool moves1, moves3;
  } cases[] = {
      {Vector3d(ts1 * (1.0 - 1e-9) / kt, 0.0, -ts3_neg * (1.0 - 1e-9) / kt), false, false},
      {Vector3d(ts1 * (1.0 + 1e-6) / kt, 0.0, -ts3_neg * (1.0 + 1e-6) / kt), true, true},
      {Vector3d(ts1 * 1.05 / kt, 0.0, -ts3_neg * 1.05 / kt), true, true},
      // The positive level of motor 3 is lower than its negative one.
      {Vector3d(0.0, 0.0, p.friction.motor3.tau_s * (1.0 + 1e-6) / kt), false, true},
  };
  for (const Case& cs : cases) {
    FingerPlant plant = make_plant(p);
    plant.reset(kMid);
    const Vector3d q0 = plant.truth().q;
    for (int k = 0; k < 300; ++k) plant.step(cs.pwm, 1.0e-3);
    const Vector3d dq = plant.truth().q - q0;
    // Just above the level the motor creeps (viscous friction balances the
    // tiny excess: v = excess / b); moving at all is the point.
    if (cs.moves1) {
      EXPECT_GT(dq(0), 0.0);
    } else {
      EXPECT_EQ(dq(0), 0.0);
    }
    if (cs.moves3) {
      EXPECT_GT(std::abs(dq(2)), 0.0);
      EXPECT_EQ(dq(2) > 0.0, cs.pwm(2) > 0.0);
    } else {
      EXPECT_EQ(dq(2), 0.0);
    }
    EXPECT_EQ(dq(1), 0.0) << "motor 2 has no torque and must stay stuck";
    if (cs.pwm(0) > 1.01 * ts1 / kt) {
      EXPECT_GT(dq(0), 1e-2);  // well above: it really goes
    }
  }
}

TEST(FingerPlant, StickSlipWithSpringNoChattering) {
  // Classic stick-slip: motor 1 pulled through a spring k whose far end moves
  // at vd. Static level S = 0.6, Coulomb c = 0.4, no viscous friction.
  // Analytic limit cycle: slip starts at spring torque S, lasts half an
  // oscillation pi sqrt(m/k), ends (v = 0) at torque 2c - S, then sticks for
  // 2 (S - c) / (k vd).
  PlantParams p = clean();
  p.friction.enable.stribeck = true;
  p.friction.enable.viscous = false;
  p.friction.motor1.c = 0.4;
  p.friction.motor1.tau_s = 0.6;
  p.friction.motor1.v_s = 1.0e-3;
  p.stops.dist_max = 3.0;  // the spring drags the joint 2 rad: keep the stop out of the way
  FingerPlant plant = make_plant(p);
  plant.reset(Vector3d(0.1, 0.0, 0.5));
  const double m = plant.mass_matrix()(0, 0);
  const double k = 2.0;
  const double vd = 0.1;
  const double dt = 1.0e-3;
  const double x0 = plant.truth().theta(0);

  std::vector<bool> stuck;
  for (int n = 0; n < 20000; ++n) {
    const double t = n * dt;
    plant.set_external_torque(Vector3d(-k * (plant.truth().theta(0) - (x0 + vd * t)), 0.0, 0.0));
    plant.step(Vector3d::Zero(), dt);
    stuck.push_back(plant.truth().stuck[0]);
  }
  // Episodes (runs of equal flags).
  std::vector<std::pair<bool, int>> runs;
  for (const bool s : stuck) {
    if (runs.empty() || runs.back().first != s) runs.emplace_back(s, 0);
    ++runs.back().second;
  }
  int slips = 0;
  const double stick_expected = 2.0 * (0.6 - 0.4) / (k * vd);
  const double slip_expected = kPi * std::sqrt(m / k);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const double len = runs[i].second * dt;
    const bool last = i + 1 == runs.size();
    EXPECT_GT(len, 0.05) << "episode " << i << " is " << len << " s: chattering";
    if (!runs[i].first) {
      ++slips;
      if (!last) {
        EXPECT_NEAR(len, slip_expected, 0.1 * slip_expected) << "slip " << i;
      }
    } else if (i >= 2 && !last) {
      EXPECT_NEAR(len, stick_expected, 0.03 * stick_expected) << "stick " << i;
    }
  }
  // First stick 3 s (0 -> S), then one cycle per ~2.1 s over 20 s.
  EXPECT_GE(slips, 8);
  EXPECT_LE(slips, 9);
}

TEST(FingerPlant, EnergyIsNeverCreated) {
  PlantParams p;            // every effect on
  p.stops.stiffness = 0.0;  // stops off: their spring energy is not in the balance
  p.stops.damping = 0.0;
  FingerPlant plant = make_plant(p);
  plant.reset(kMid);
  std::uint32_t lcg = 12345U;
  const auto rnd = [&] {
    lcg = lcg * 1664525U + 1013904223U;
    return static_cast<double>(lcg >> 8U) / 16777216.0 * 2.0 - 1.0;
  };
  double fric = 0.0;
  double num = 0.0;
  Vector3d pwm = Vector3d::Zero();
  for (int n = 0; n < 5000; ++n) {
    if (n % 50 == 0) pwm = Vector3d(rnd(), rnd(), rnd()) * 0.4;  // stick and slip both
    if (n % 500 >= 400) pwm.setZero();                           // and free coasting to rest
    const double ke_before = plant.truth().kinetic_energy;
    plant.step(pwm, 1.0e-3);
    const auto& tr = plant.truth();
    ASSERT_GE(tr.friction_dissipated, fric) << "friction produced energy at step " << n;
    ASSERT_GE(tr.numerical_dissipated, num);
    fric = tr.friction_dissipated;
    num = tr.numerical_dissipated;
    if (pwm.isZero()) {
      ASSERT_LE(tr.kinetic_energy, ke_before + 1e-15) << "coasting gained energy";
    }
  }
  const auto& tr = plant.truth();
  EXPECT_GT(tr.friction_dissipated, 0.0);
  // The balance closes: work in = kinetic energy + friction loss + the implicit step's own loss.
  EXPECT_NEAR(tr.work_in, tr.kinetic_energy + tr.friction_dissipated + tr.numerical_dissipated,
              1e-9 * std::max(1.0, tr.work_in));
  EXPECT_EQ(tr.solver_fallbacks, 0U);
}

TEST(FingerPlant, DifferentialKinematicsRoundTrip) {
  for (const Vector3d& th : {Vector3d(0.1, -0.2, 0.7), Vector3d(-1.0, 0.3, 0.0), Vector3d(0.0, 0.0, 0.0)}) {
    const Vector3d q = FingerPlant::motor_from_joint(th);
    EXPECT_TRUE(FingerPlant::joint_from_motor(q).isApprox(th, 1e-15));
    EXPECT_TRUE((FingerPlant::jacobian() * q).isApprox(th, 1e-15) || th.isZero());
  }
  // Pure flexion = q2 and q3 together; pure abduction = opposite.
  EXPECT_EQ(FingerPlant::joint_from_motor(Vector3d(0.0, 0.4, 0.4)), Vector3d(0.0, 0.0, 0.4));
  EXPECT_EQ(FingerPlant::joint_from_motor(Vector3d(0.0, 0.4, -0.4)), Vector3d(0.0, 0.4, 0.0));
  FingerPlant plant = make_plant(PlantParams{});
  plant.reset(kMid);
  EXPECT_TRUE(plant.truth().theta.isApprox(kMid, 1e-15));
  // M = diag(I_rotor) + J^T diag(I_link) J: symmetric, motor 1 decoupled,
  // q2/q3 coupled by (I_flex - I_abd)/4.
  const auto& mm = plant.mass_matrix();
  const auto& in = plant.params().inertia;
  EXPECT_EQ(mm(0, 1), 0.0);
  EXPECT_EQ(mm(0, 2), 0.0);
  EXPECT_DOUBLE_EQ(mm(1, 2), 0.25 * (in.link_flex - in.link_abd));
  EXPECT_DOUBLE_EQ(mm(1, 1), in.rotor2 + 0.25 * (in.link_flex + in.link_abd));
  EXPECT_DOUBLE_EQ(mm(0, 0), in.rotor1 + in.link_dist);
}

TEST(FingerPlant, ExternalTorqueMapsThroughJacobianTranspose) {
  // Frictionless, from rest: one step of constant torque gives exactly
  // v = h M^-1 J^T tau (implicit Euler is exact for constant force).
  FingerPlant plant = make_plant(frictionless());
  plant.reset(kMid);
  const Vector3d tau(0.1, 0.2, 0.3);
  plant.set_external_torque(tau);
  const double dt = 1.0e-4;
  plant.step(Vector3d::Zero(), dt);
  const Vector3d expected = dt * plant.mass_matrix().inverse() * FingerPlant::jacobian().transpose() * tau;
  EXPECT_TRUE(plant.truth().qdot.isApprox(expected, 1e-12)) << plant.truth().qdot.transpose();
  // And the motor torque the same way, without J.
  FingerPlant p2 = make_plant(frictionless());
  p2.reset(kMid);
  const Vector3d pwm(0.1, -0.05, 0.02);
  p2.step(pwm, dt);
  const Vector3d e2 = dt * p2.mass_matrix().inverse() * (3.0 * pwm);
  EXPECT_TRUE(p2.truth().qdot.isApprox(e2, 1e-12));
}

TEST(FingerPlant, PwmIsSaturated) {
  FingerPlant plant = make_plant(PlantParams{});
  plant.reset(kMid);
  plant.step(Vector3d(5.0, -7.0, std::nan("")), 1.0e-3);
  EXPECT_EQ(plant.truth().tau_motor, Vector3d(3.0, -3.0, 0.0));
}

TEST(FingerPlant, StopsHold) {
  const PlantParams p;
  const auto& s = p.stops;
  struct Case {
    Vector3d pwm;
    int joint;
    double limit;
    double sign;
  } cases[] = {
      {Vector3d(1.0, 0.0, 0.0), 0, s.dist_max, 1.0}, {Vector3d(-1.0, 0.0, 0.0), 0, s.dist_min, -1.0},
      {Vector3d(0.0, 1.0, 1.0), 2, s.flex_max, 1.0}, {Vector3d(0.0, -1.0, -1.0), 2, s.flex_min, -1.0},
      {Vector3d(0.0, 1.0, -1.0), 1, s.abd_max, 1.0}, {Vector3d(0.0, -1.0, 1.0), 1, s.abd_min, -1.0},
  };
  for (const Case& c : cases) {
    FingerPlant plant = make_plant(p);
    plant.reset(kMid);
    double worst = 0.0;
    for (int n = 0; n < 1500; ++n) {
      plant.step(c.pwm, 1.0e-3);
      worst = std::max(worst, c.sign * (plant.truth().theta(c.joint) - c.limit));
    }
    // Joint torque from the motors: 3 N m on the distal joint, 6 N m on the base axes.
    const double tau_joint = c.joint == 0 ? 3.0 : 6.0;
    const double pen = c.sign * (plant.truth().theta(c.joint) - c.limit);
    EXPECT_LT(worst, 1.0 * kDeg) << "joint " << c.joint << " overshoot at impact";
    EXPECT_GT(pen, (tau_joint - 1.5) / s.stiffness) << "joint " << c.joint;
    EXPECT_LT(pen, (tau_joint + 1.5) / s.stiffness) << "joint " << c.joint;
    EXPECT_LT(plant.truth().theta_dot.norm(), 1e-6) << "at rest in the stop";
    // The joint torque sensor sees the drive pushing into the stop.
    EXPECT_NEAR(plant.truth().tau_joint(c.joint), -plant.truth().tau_stop(c.joint), 1e-9);
    EXPECT_GT(c.sign * plant.truth().tau_joint(c.joint), 0.0);
  }
}

TEST(FingerPlant, QuantisationStepsAre2PiOverCounts) {
  PlantParams p = frictionless();
  FingerPlant plant = make_plant(p);
  plant.reset(kMid);
  const double res = 2.0 * kPi / p.sensors.counts_per_rev;
  plant.set_motor_state(plant.truth().q, Vector3d(0.01, -0.02, 0.005));
  std::vector<double> seen;
  double vsum = 0.0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    plant.step(Vector3d::Zero(), 1.0e-3);
    const auto s = plant.sense();
    const auto& t = plant.truth();
    for (int j = 0; j < 3; ++j) {
      const double e = t.q(j) - s.q(j);
      ASSERT_GE(e, 0.0);
      ASSERT_LT(e, res);
      EXPECT_NEAR(std::remainder(s.q(j), res), 0.0, 1e-12);
    }
    if (seen.empty() || s.q(0) != seen.back()) seen.push_back(s.q(0));
    if (k >= 1000) vsum += s.qdot(0);
  }
  ASSERT_GT(seen.size(), 100U);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_NEAR(seen[i] - seen[i - 1], res, 1e-12);
  // The filtered difference is unbiased on average.
  EXPECT_NEAR(vsum / 1000.0, 0.01, 2e-4);
}

TEST(FingerPlant, VelocityFilterIsFirstOrderZoh) {
  // y[k] = a y[k-1] + (1 - a) (qm[k] - qm[k-1]) / dt,  a = exp(-w dt), on the
  // quantised positions, whatever the motion.
  PlantParams p;
  FingerPlant plant = make_plant(p);
  plant.reset(kMid);
  const double dt = 1.0e-3;
  const double a = std::exp(-p.sensors.velocity_cutoff * dt);
  auto prev = plant.sense();
  EXPECT_EQ(prev.qdot, Vector3d::Zero());
  double vmax = 0.0;
  for (int k = 0; k < 500; ++k) {
    plant.step(Vector3d(0.5 * std::sin(k * 0.02), 0.4, -0.4), dt);
    const auto s = plant.sense();
    for (int j = 0; j < 3; ++j) {
      const double expected = a * prev.qdot(j) + (1.0 - a) * (s.q(j) - prev.q(j)) / dt;
      ASSERT_NEAR(s.qdot(j), expected, 1e-12);
    }
    vmax = std::max(vmax, std::abs(s.qdot(1)));
    prev = s;
  }
  EXPECT_GT(vmax, 0.1);  // it did move
}

TEST(FingerPlant, NoiseStatisticsAndDeterminism) {
  PlantParams p;
  FingerPlant plant = make_plant(p);
  plant.reset(kMid);
  const int n = 40000;
  double sum = 0.0;
  double sq = 0.0;
  int within = 0;
  std::vector<double> first;
  for (int k = 0; k < n; ++k) {
    plant.step(Vector3d::Zero(), 1.0e-3);
    const double x = plant.sense().tau_joint(1) - plant.truth().tau_joint(1);
    sum += x;
    sq += x * x;
    if (std::abs(x) < p.sensors.torque_noise_std) ++within;
    if (k < 100) first.push_back(plant.sense().tau_joint(2));
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sq / n - mean * mean);
  const double sigma = p.sensors.torque_noise_std;
  EXPECT_LT(std::abs(mean), 4.0 * sigma / std::sqrt(n));
  EXPECT_NEAR(sd, sigma, 0.02 * sigma);
  EXPECT_NEAR(static_cast<double>(within) / n, 0.6827, 0.01);

  // Same seed, same noise (also after reset); another seed, other noise.
  const auto run = [&](double seed) {
    PlantParams q = p;
    q.sensors.seed = seed;
    FingerPlant f = make_plant(q);
    f.reset(kMid);
    std::vector<double> v;
    for (int k = 0; k < 100; ++k) {
      f.step(Vector3d::Zero(), 1.0e-3);
      v.push_back(f.sense().tau_joint(2));
    }
    return v;
  };
  EXPECT_EQ(run(p.sensors.seed), first);
  EXPECT_NE(run(p.sensors.seed + 1.0), first);
  plant.reset(kMid);
  std::vector<double> again;
  for (int k = 0; k < 100; ++k) {
    plant.step(Vector3d::Zero(), 1.0e-3);
    again.push_back(plant.sense().tau_joint(2));
  }
  EXPECT_EQ(again, first);
}

TEST(FingerPlant, ThermalFirstOrderResponse) {
  // Motor 1 held against its stop at full duty: P = k_loss tau^2 constant,
  // T(t) = T_amb + P R (1 - exp(-t / (R C))).
  PlantParams p;
  p.sensors.temperature_resolution = 0.0;
  FingerPlant plant = make_plant(p);
  plant.reset(kMid);
  const double dt = 1.0e-3;
  const int n = 60000;
  for (int k = 0; k < n; ++k) plant.step(Vector3d(1.0, 0.0, 0.0), dt);
  const auto& th = p.thermal;
  const double pw = th.loss_coeff * 9.0;
  const double t = n * dt;
  const double expected = th.ambient + pw * th.resistance * (1.0 - std::exp(-t / (th.resistance * th.capacity)));
  EXPECT_NEAR(plant.truth().temperature(0), expected, 0.01);
  EXPECT_EQ(plant.truth().temperature(1), th.ambient);
  EXPECT_EQ(plant.sense().temperature(0), plant.truth().temperature(0));
}

TEST(FingerPlant, TemperatureSensorQuantised) {
  PlantParams p;
  FingerPlant plant = make_plant(p);
  plant.reset(kMid);
  for (int k = 0; k < 2000; ++k) plant.step(Vector3d(1.0, 0.0, 0.0), 1.0e-3);
  const double r = p.sensors.temperature_resolution;
  const double s = plant.sense().temperature(0);
  EXPECT_EQ(std::remainder(s, r), 0.0);
  EXPECT_LE(std::abs(s - plant.truth().temperature(0)), 0.5 * r);
}

TEST(FingerPlant, HotMotorBreaksAwayEarlier) {
  // alpha < 0: at T_ref + 40 K the stiction is 20 % lower.
  PlantParams p = clean();
  p.friction.enable.thermal = true;
  p.friction.enable.stribeck = true;
  p.thermal.ambient = p.thermal.reference + 40.0;  // starts hot
  p.thermal.loss_coeff = 0.0;
  const double scale = 1.0 + p.friction.motor1.alpha * 40.0;
  for (const double frac : {0.99, 1.01}) {
    FingerPlant plant = make_plant(p);
    plant.reset(kMid);
    const Vector3d q0 = plant.truth().q;
    const double pwm = frac * scale * p.friction.motor1.tau_s / p.actuator.kt;
    for (int k = 0; k < 200; ++k) plant.step(Vector3d(pwm, 0.0, 0.0), 1.0e-3);
    EXPECT_EQ(plant.truth().q(0) != q0(0), frac > 1.0) << frac;
  }
}

TEST(FingerPlant, GravityPullsFlexionDown) {
  PlantParams p = frictionless();
  p.gravity.flex_torque = 0.05;
  FingerPlant plant = make_plant(p);
  plant.reset(kMid);
  plant.step(Vector3d::Zero(), 1.0e-3);
  EXPECT_LT(plant.truth().theta_dot(2), 0.0);
  EXPECT_NEAR(plant.truth().theta_dot(1), 0.0, 1e-15);
}

TEST(FingerPlant, RoughCostOfOneSimulatedSecond) {
  // Not a benchmark (the lead owns those); prints a rough figure.
  FingerPlant plant = make_plant(PlantParams{});
  plant.reset(kMid);
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 5000; ++k) plant.step(Vector3d(0.3 * std::sin(k * 1e-2), 0.2, -0.25), 1.0e-3);
  const auto t1 = std::chrono::steady_clock::now();
  const double us = std::chrono::duration<double, std::micro>(t1 - t0).count() / 5.0;
  std::printf("one simulated second (1 kHz, 10 substeps): %.0f us\n", us);
  SUCCEED();
}

}  // namespace
