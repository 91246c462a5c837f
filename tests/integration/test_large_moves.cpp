// Large moves in Q16 (issue 9): flexion steps 2 -> 22, 47 and 72 deg and
// back, and an abduction sweep -18 -> +18 deg and back, through the reference
// rate limiter (control/trajectory/reference_rate_limiter.hpp) into FRS+FC at
// the experiment's default tuning, against the simulated thumb.
//
// What is asserted, per run and per FRS function (abduction, flexion):
//  - the observer increment K (e[k] - e[k-1]) (disturbance_observer.hpp, the
//    term that a step kicks) stays inside half of Q15.16's +-32768, and so do
//    the auxiliary error's k e and the estimate d_hat: nothing clips;
//  - the finger arrives: within 0.1 deg of each target before the next move.
// And that the test can fail: the same 20 deg step without the limiter would
// need an increment beyond the Q16 range (measured on the float build, which
// does not clip).
//
// The same moves through the firmware (LargeMovesThroughTheFirmware): the
// whole finger application on the host simulation, each move a single
// set_reference step command, so the firmware's own reference path (the
// stream and the rate limiter, finger_app.hpp "Reference shaping") shapes
// them. Asserted per run: no fault, the application's reference never moves
// faster than limits.velocity_max, the same observer bounds, and the finger
// arrives. Plus the full 0 -> 75 deg flexion range (the brief's 75 deg step).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "board/host_sim/host_sim.hpp"
#include "board/sim/finger_plant_host.hpp"
#include "board/sim/thumb_controller_defaults.hpp"
#include "control/finger/bandwidth_tuning.hpp"
#include "control/finger/finger_controller.hpp"
#include "control/fixed/fixed.hpp"
#include "control/trajectory/reference_rate_limiter.hpp"

namespace {

using namespace phalanx;
using control::Vec3;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kQ16Max = 32768.0;
constexpr double kHeadroom = 0.5;  // asserted: every quantity below half the range
constexpr double kArrive_deg = 0.1;
constexpr double kDt = 1e-3;
constexpr double kMoveAt_s = 0.1;
constexpr double kBackAt_s = 1.6;
constexpr double kEnd_s = 3.1;

struct Move {
  const char* name;
  double abd_from, flex_from, abd_to, flex_to;  // deg
};

struct Peaks {
  double increment = 0;     // max |K (e[k] - e[k-1])| over both functions
  double ke = 0;            // max |k e|
  double d_hat = 0;         // max |d_hat|
  double err_out_deg = 0;   // joint error just before the move back
  double err_back_deg = 0;  // joint error at the end
};

template <typename T>
Vec3<T> v3(double a, double b, double c) {
  return Vec3<T>(T(a), T(b), T(c));
}

template <typename T>
Peaks run(const Move& mv, bool limited) {
  control::FingerControllerConfig cfg =
      control::tune_for_bandwidth(sim::thumb_controller_defaults(), control::BandwidthTuning{});
  cfg.kind = control::ControllerKind::frs;
  for (auto& f : cfg.friction) f.enabled = true;
  control::FingerController<T> ctl;
  const control::Validation v = ctl.configure(cfg);
  EXPECT_TRUE(v.ok()) << v.field << ": " << v.reason;
  control::ReferenceRateLimiter<T> limiter;
  control::ReferenceRateLimiterConfig lc;
  lc.velocity_max = cfg.limits.velocity_max;
  lc.sample_period = cfg.sample_period;
  EXPECT_TRUE(limiter.configure(lc).ok());

  // The observer gain K = (1 - exp(-g ts)) / ts of a virtual plant (N = 1) and its k.
  const double g = static_cast<double>(cfg.frs_base.flexion.dob_cutoff);
  const double k_obs = (1.0 - std::exp(-g * kDt)) / kDt;
  const double k_gain = static_cast<double>(cfg.frs_base.flexion.gain);

  sim::FingerPlant plant = sim::make_plant(sim::default_plant_params());
  const Eigen::Vector3d start(20 * kDeg, mv.abd_from * kDeg, mv.flex_from * kDeg);
  plant.reset(start);
  auto measure = [&plant] {
    const sim::Sensors s = plant.sense();
    control::FingerMeasurement<T> m;
    m.q = v3<T>(s.q(0), s.q(1), s.q(2));
    m.qdot = v3<T>(s.qdot(0), s.qdot(1), s.qdot(2));
    m.tau_joint = v3<T>(s.tau_joint(0), s.tau_joint(1), s.tau_joint(2));
    return m;
  };
  ctl.reset(measure());
  limiter.reset(v3<T>(start(0), start(1), start(2)));

  Peaks p;
  double e_prev[2] = {static_cast<double>(ctl.base_joint().abduction().auxiliary_error()),
                      static_cast<double>(ctl.base_joint().flexion().auxiliary_error())};
  const auto n = static_cast<int>(std::lround(kEnd_s / kDt));
  for (int k = 0; k < n; ++k) {
    const double t = k * kDt;
    const bool out = t >= kMoveAt_s && t < kBackAt_s;
    control::FingerReference<T> ref;
    ref.theta = out ? v3<T>(start(0), mv.abd_to * kDeg, mv.flex_to * kDeg) : v3<T>(start(0), start(1), start(2));
    const control::FingerReference<T> r = limited ? limiter.update(ref) : ref;
    const control::FingerCommand<T> cmd = ctl.step(r, measure());
    const control::VirtualPlantController<T>* fs[2] = {&ctl.base_joint().abduction(), &ctl.base_joint().flexion()};
    for (int i = 0; i < 2; ++i) {
      const double e = static_cast<double>(fs[i]->auxiliary_error());
      p.increment = std::max(p.increment, std::abs(k_obs * (e - e_prev[i])));
      p.ke = std::max(p.ke, std::abs(k_gain * e));
      p.d_hat = std::max(p.d_hat, std::abs(static_cast<double>(fs[i]->disturbance_estimate())));
      e_prev[i] = e;
    }
    plant.step(Eigen::Vector3d(static_cast<double>(cmd.pwm(0)), static_cast<double>(cmd.pwm(1)),
                               static_cast<double>(cmd.pwm(2))),
               kDt);
    const Eigen::Vector3d th = plant.truth().theta;
    const double err = std::hypot(th(1) - static_cast<double>(ref.theta(1)), th(2) - static_cast<double>(ref.theta(2)));
    if (k + 1 == static_cast<int>(std::lround(kBackAt_s / kDt))) p.err_out_deg = err / kDeg;
    if (k + 1 == n) p.err_back_deg = err / kDeg;
  }
  return p;
}

const Move kMoves[] = {
    {"flex_2_22", 0, 2, 0, 22},     {"flex_2_47", 0, 2, 0, 47}, {"flex_2_72", 0, 2, 0, 72},
    {"abd_sweep", -18, 30, 18, 30}, {"flex_0_75", 0, 0, 0, 75},
};

template <typename T>
class LargeMoves : public ::testing::Test {};
using Scalars = ::testing::Types<float, fixed::Q16>;
class Names {
 public:
  template <typename T>
  static std::string GetName(int) {
    return std::is_same_v<T, float> ? "float" : "q16";
  }
};
TYPED_TEST_SUITE(LargeMoves, Scalars, Names);

TYPED_TEST(LargeMoves, NoClippingAndTheFingerArrives) {
  using T = TypeParam;
  for (const Move& mv : kMoves) {
    const Peaks p = run<T>(mv, true);
    SCOPED_TRACE(mv.name);
    std::printf("large move %-10s %s: increment %.0f, k e %.0f, d_hat %.0f (of %.0f); error out %.4f back %.4f deg\n",
                mv.name, std::is_same_v<T, float> ? "float" : "q16  ", p.increment, p.ke, p.d_hat, kQ16Max,
                p.err_out_deg, p.err_back_deg);
    EXPECT_LT(p.increment, kHeadroom * kQ16Max);
    EXPECT_LT(p.ke, kHeadroom * kQ16Max);
    EXPECT_LT(p.d_hat, kHeadroom * kQ16Max);
    EXPECT_LT(p.err_out_deg, kArrive_deg);
    EXPECT_LT(p.err_back_deg, kArrive_deg);
  }
}

// One move through the finger application (see the top of the file).
template <typename T>
Peaks run_firmware(const Move& mv, double& ref_speed_max) {
  board::host_sim::HostSimOptions o;
  o.start_theta = Eigen::Vector3d(20 * kDeg, mv.abd_from * kDeg, mv.flex_from * kDeg);
  board::host_sim::BasicHostSim<T> sim(o);
  (void)sim.boot();
  firmware::FirmwareParams p{};
  p.controller = control::tune_for_bandwidth(sim::thumb_controller_defaults(), control::BandwidthTuning{});
  p.controller.kind = control::ControllerKind::frs;
  for (auto& f : p.controller.friction) f.enabled = true;
  EXPECT_TRUE(sim.store(p).ok());
  (void)sim.power_cycle();
  sim.set_keepalive(5);
  EXPECT_TRUE(sim.submit(firmware::Command::set_mode(firmware::Mode::run)).ok());
  sim.run(static_cast<std::uint64_t>(std::lround(kMoveAt_s / kDt)));

  const auto& ctl = sim.app().controller();
  const double g = static_cast<double>(p.controller.frs_base.flexion.dob_cutoff);
  const double k_obs = (1.0 - std::exp(-g * kDt)) / kDt;
  const double k_gain = static_cast<double>(p.controller.frs_base.flexion.gain);
  const double rate = static_cast<double>(p.loop.rate_hz);
  Peaks pk;
  ref_speed_max = 0;
  double e_prev[2] = {static_cast<double>(ctl.base_joint().abduction().auxiliary_error()),
                      static_cast<double>(ctl.base_joint().flexion().auxiliary_error())};
  Eigen::Vector3d ref_prev(static_cast<double>(sim.app().reference().theta(0)),
                           static_cast<double>(sim.app().reference().theta(1)),
                           static_cast<double>(sim.app().reference().theta(2)));
  const float dist = static_cast<float>(o.start_theta(0));
  const Eigen::Vector2d there(mv.abd_to * kDeg, mv.flex_to * kDeg);
  const Eigen::Vector2d back(mv.abd_from * kDeg, mv.flex_from * kDeg);
  const auto out_cycles = static_cast<int>(std::lround((kBackAt_s - kMoveAt_s) / kDt));
  const auto back_cycles = static_cast<int>(std::lround((kEnd_s - kBackAt_s) / kDt));
  for (const bool out : {true, false}) {
    const Eigen::Vector2d target = out ? there : back;
    EXPECT_TRUE(
        sim.submit(firmware::Command::reference(dist, static_cast<float>(target(0)), static_cast<float>(target(1))))
            .ok());
    for (int k = 0; k < (out ? out_cycles : back_cycles); ++k) {
      sim.cycle();
      EXPECT_EQ(sim.app().mode(), firmware::Mode::run) << "fault " << to_string(sim.app().fault());
      if (sim.app().mode() != firmware::Mode::run) return pk;
      const control::VirtualPlantController<T>* fs[2] = {&ctl.base_joint().abduction(), &ctl.base_joint().flexion()};
      for (int i = 0; i < 2; ++i) {
        const double e = static_cast<double>(fs[i]->auxiliary_error());
        pk.increment = std::max(pk.increment, std::abs(k_obs * (e - e_prev[i])));
        pk.ke = std::max(pk.ke, std::abs(k_gain * e));
        pk.d_hat = std::max(pk.d_hat, std::abs(static_cast<double>(fs[i]->disturbance_estimate())));
        e_prev[i] = e;
      }
      const Eigen::Vector3d r(static_cast<double>(sim.app().reference().theta(0)),
                              static_cast<double>(sim.app().reference().theta(1)),
                              static_cast<double>(sim.app().reference().theta(2)));
      ref_speed_max = std::max(ref_speed_max, (r - ref_prev).cwiseAbs().maxCoeff() * rate);
      ref_prev = r;
    }
    const Eigen::Vector3d th = sim.plant().truth().theta;
    const double err = std::hypot(th(1) - target(0), th(2) - target(1)) / kDeg;
    (out ? pk.err_out_deg : pk.err_back_deg) = err;
  }
  return pk;
}

TYPED_TEST(LargeMoves, NoClippingThroughTheFirmwaresReferencePath) {
  using T = TypeParam;
  const double vmax = static_cast<double>(control::JointLimitsConfig{}.velocity_max);
  for (const Move& mv : kMoves) {
    double ref_speed = 0;
    const Peaks p = run_firmware<T>(mv, ref_speed);
    SCOPED_TRACE(mv.name);
    std::printf(
        "firmware move %-10s %s: reference speed %.3f rad/s (limit %.3f), increment %.0f, k e %.0f, d_hat %.0f "
        "(of %.0f); error out %.4f back %.4f deg\n",
        mv.name, std::is_same_v<T, float> ? "float" : "q16  ", ref_speed, vmax, p.increment, p.ke, p.d_hat, kQ16Max,
        p.err_out_deg, p.err_back_deg);
    EXPECT_LE(ref_speed, vmax * (1.0 + 1e-4));
    EXPECT_LT(p.increment, kHeadroom * kQ16Max);
    EXPECT_LT(p.ke, kHeadroom * kQ16Max);
    EXPECT_LT(p.d_hat, kHeadroom * kQ16Max);
    EXPECT_LT(p.err_out_deg, kArrive_deg);
    EXPECT_LT(p.err_back_deg, kArrive_deg);
  }
}

TEST(LargeMoves, WithoutTheLimiterA20DegStepWouldClip) {
  const Peaks p = run<float>(kMoves[0], false);
  std::printf("unlimited 20 deg step, float: increment %.0f (Q16 range %.0f)\n", p.increment, kQ16Max);
  EXPECT_GT(p.increment, kQ16Max);
}

}  // namespace
