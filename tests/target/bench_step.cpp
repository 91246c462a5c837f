// bench_step: instructions per call of a control step on the emulated
// boards, measured with the icount timer (board/qemu_common/icount.hpp; QEMU
// runs with -icount shift=0, so the count is exact and independent of the
// host). Built once per scalar:
//   float on the M4 (FPU), Q16 on the M3, float on the M3 (soft-float).
//
// Two steps are measured:
//  - `finger`: phalanx::control::FingerController<T>::step(), the full step
//    of one finger: 3 motors, FRS + friction compensation (the thumb's
//    identified values, tuned to 60 rad/s: board/sim/closed_loop_scenario.hpp),
//    admittance on, limits; driven in a closed loop with the simulated thumb
//    (board/sim, compiled into the image) along a 10 s trajectory that
//    exercises every branch (see trajectory() and bench_finger() for the
//    method: recorded chunks replayed, 10 000 steps);
//  - `placeholder`: a 3-motor PD + feed-forward multiply-accumulate,
//      u_i = sat(kp_i (r_i - q_i) + kd_i (rd_i - qd_i) + ff_i, +-u_max),
//    as a fixed yardstick of the scalar's arithmetic cost.
//
// Method (placeholder): N calls through a volatile function pointer, once with the step
// and once with an empty function of the same signature; the difference /
// N is the step's own cost, the empty run the loop and call overhead. Each
// total is exact to +-1 timer tick (40 instructions), so a per-call figure
// is exact to +-80/N instructions.
#include <cstdint>

#include "board/qemu_common/icount.hpp"
#include "board/qemu_common/target_io.hpp"
#include "control/fixed/fixed.hpp"
#include "control/scalar/math.hpp"
#if __has_include("control/finger/finger_controller.hpp")
#include <cmath>
#include <optional>

#include "board/sim/closed_loop_scenario.hpp"
#include "control/finger/finger_controller.hpp"
#include "control/fixed/eigen_support.hpp"
#define PHALANX_BENCH_FINGER 1
#endif

namespace {
#if defined(PHALANX_BENCH_Q16)
using T = phalanx::fixed::Q16;
constexpr const char* kScalarName = "q16";
#else
using T = float;
constexpr const char* kScalarName = "float";
#endif
#if defined(__ARM_FP)
constexpr const char* kCoreName = "cortex-m4f (hard-float)";
#else
constexpr const char* kCoreName = "cortex-m3 (no FPU)";
#endif

constexpr int kCalls = 10000;

struct Gains {
  T kp[3] = {T(7.2F), T(5.0F), T(5.0F)};
  T kd[3] = {T(0.08F), T(0.05F), T(0.05F)};
  T u_max = T(1.0F);
};
struct Io {
  T r[3] = {T(0.3F), T(-0.1F), T(0.2F)};
  T rd[3] = {T(0.5F), T(0.0F), T(-0.25F)};
  T ff[3] = {T(0.01F), T(-0.02F), T(0.015F)};
  T q[3] = {};
  T qd[3] = {};
  T u[3] = {};
};

using StepFn = void (*)(const Gains&, Io&);

[[gnu::noinline]] void placeholder_step(const Gains& g, Io& io) {
  namespace math = phalanx::math;
  for (int i = 0; i < 3; ++i) {
    const T u = g.kp[i] * (io.r[i] - io.q[i]) + g.kd[i] * (io.rd[i] - io.qd[i]) + io.ff[i];
    io.u[i] = math::clamp(u, -g.u_max, g.u_max);
  }
}

[[gnu::noinline]] void empty_step(const Gains&, Io& io) { asm volatile("" : : "r"(&io) : "memory"); }

// The loop around the step is the same for both runs: a tiny plant update so
// that every call sees new inputs (nothing constant to hoist or cache).
std::uint32_t run(StepFn step, Gains& g, Io& io) {
  StepFn volatile fn = step;
  const T dt = T(0.001F);
  const std::uint32_t t0 = phalanx::board::icount::now();
  for (int k = 0; k < kCalls; ++k) {
    fn(g, io);
    io.qd[k % 3] = io.u[k % 3];
    io.q[k % 3] = io.q[k % 3] + io.u[k % 3] * dt;
  }
  return phalanx::board::icount::now() - t0;
}

void print_per_call(phalanx::target::Line& line, std::uint64_t instructions) {
  line.real(static_cast<double>(instructions) / kCalls, 2);
}

void report(const char* what, std::uint32_t t_step, std::uint32_t t_empty) {
  using phalanx::board::icount::to_instructions;
  const std::uint64_t gross = to_instructions(t_step);
  const std::uint64_t overhead = to_instructions(t_empty);
  const std::uint64_t net = gross > overhead ? gross - overhead : 0U;
  phalanx::target::Line line;
  line.text("bench_step ").text(what).text(" ").text(kScalarName).text(" on ").text(kCoreName).text(": ");
  line.dec(kCalls).text(" calls, ");
  print_per_call(line, net);
  line.text(" instructions/step (+-").real(2.0 * phalanx::board::icount::kInstructionsPerTick / kCalls, 3);
  line.text("; with loop and call ");
  print_per_call(line, gross);
  line.text(", loop and call alone ");
  print_per_call(line, overhead);
  line.text(")").flush();
}

#if defined(PHALANX_BENCH_FINGER)
namespace pc = phalanx::control;
namespace sim = phalanx::sim;
struct FingerCtx {
  pc::FingerController<T> ctl;
  pc::FingerReference<T> ref;
  pc::FingerMeasurement<T> m;
  pc::FingerCommand<T> cmd;
};
using FingerFn = void (*)(FingerCtx&);

[[gnu::noinline]] void finger_step(FingerCtx& c) { c.cmd = c.ctl.step(c.ref, c.m); }
[[gnu::noinline]] void finger_empty(FingerCtx& c) { asm volatile("" : : "r"(&c) : "memory"); }

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// The reference of the benchmark trajectory, 10 s at 1 kHz, one segment per
// second, chosen so that every branch of the step runs: steps (torque and
// duty saturation, anti-windup), references beyond the joint range (the
// reference clamp), sinusoids with a reference velocity (the friction
// compensator's reference branch, its ramp and full regions), a slow ramp
// (speeds in the dead band and the ramp), standstill (the error-window gate
// on target), and external torque pulses on the plant (the admittance, up
// to its deflection limit). (dist, abd, flex), rad and rad/s.
void trajectory(int k, Eigen::Vector3d& th, Eigen::Vector3d& th_dot, Eigen::Vector3d& tau_ext) {
  const double t = static_cast<double>(k) * 1.0e-3;
  const int seg = k / 1000;
  const double ts = t - static_cast<double>(seg);
  const Eigen::Vector3d home(20.0 * kDeg, 0.0, 30.0 * kDeg);
  th = home;
  th_dot.setZero();
  tau_ext.setZero();
  switch (seg) {
    case 0:
      break;  // standstill
    case 1:
      th(2) += 10.0 * kDeg;
      break;  // flexion step
    case 2:
      th(1) += 8.0 * kDeg;
      th(0) += 15.0 * kDeg;
      break;   // abduction + distal step
    case 3: {  // sinusoids, all joints
      const double w = 2.0 * kPi;
      th(0) += 20.0 * kDeg * std::sin(0.7 * w * ts);
      th_dot(0) = 20.0 * kDeg * 0.7 * w * std::cos(0.7 * w * ts);
      th(1) += 8.0 * kDeg * std::sin(1.5 * w * ts);
      th_dot(1) = 8.0 * kDeg * 1.5 * w * std::cos(1.5 * w * ts);
      th(2) += 15.0 * kDeg * std::sin(w * ts);
      th_dot(2) = 15.0 * kDeg * w * std::cos(w * ts);
      break;
    }
    case 4:
      th << 90.0 * kDeg, -30.0 * kDeg, 90.0 * kDeg;
      break;  // beyond the range: clamped
    case 5:
      th << -10.0 * kDeg, 25.0 * kDeg, -5.0 * kDeg;
      break;   // the other ends
    case 6: {  // pushed by hand
      const double push = ts < 0.5 ? 0.8 * std::sin(2.0 * kPi * 2.0 * ts) : (ts < 0.8 ? 2.5 : -2.5);
      tau_ext << 0.3 * push, 0.5 * push, push;
      break;
    }
    case 7: {  // slow ramp, 0.05 .. 0.3 rad/s
      const double v = 0.05 + 0.25 * ts;
      th(2) += 0.5 * v * ts;
      th_dot(2) = v;
      th(1) -= 0.25 * v * ts;
      th_dot(1) = -0.5 * v;
      break;
    }
    default:
      th(2) += 2.0 * kDeg;
      break;  // small step, then standstill
  }
}

// The step is measured on the inputs of a closed loop with the simulated
// thumb (board/sim, compiled into the image): realistic, ever-changing
// inputs, exact counts. In chunks of kChunk periods:
//  1. snapshot the controller;
//  2. run the closed loop (plant, controller) for the chunk, recording each
//     period's reference and measurement;
//  3. restore the snapshot and replay the recorded inputs through the step,
//     timed: the controller sees exactly what it saw in 2 (and ends in the
//     same state, so the next chunk continues the closed loop);
//  4. replay the same inputs through an empty function of the same
//     signature, timed: the loop, copy and call overhead.
// (3 - 4) / calls is the step's own cost; each timed total is exact to +-1
// timer tick (40 instructions), so the figure is exact to +-80 / kChunk.
constexpr int kChunk = 500;
struct Sample {
  pc::Vec3<T> theta, theta_dot, q, qdot, tau_joint;
};

std::uint32_t replay(FingerFn step, FingerCtx& c, const Sample* samples) {
  FingerFn volatile fn = step;
  const std::uint32_t t0 = phalanx::board::icount::now();
  for (int k = 0; k < kChunk; ++k) {
    const Sample& s = samples[k];
    c.ref.theta = s.theta;
    c.ref.theta_dot = s.theta_dot;
    c.m.q = s.q;
    c.m.qdot = s.qdot;
    c.m.tau_joint = s.tau_joint;
    fn(c);
  }
  return phalanx::board::icount::now() - t0;
}

bool bench_finger() {
  static FingerCtx c;  // static: the controller state is large for a stack
  static pc::FingerController<T> snapshot;
  static Sample samples[kChunk];
  static std::optional<sim::FingerPlant> plant;
  sim::StepScenario scenario;
  pc::FingerControllerConfig cfg = sim::scenario_controller_config(scenario);  // thumb, FRS+FC, 60 rad/s
  cfg.admittance.enabled = true;
  const pc::Validation v = c.ctl.configure(cfg);
  plant = sim::FingerPlant::create(sim::default_plant_params());
  if (!v.ok() || !plant) {
    phalanx::target::write("bench_step: FAIL: controller or plant parameters refused\n");
    return false;
  }
  Eigen::Vector3d th;
  Eigen::Vector3d th_dot;
  Eigen::Vector3d tau_ext;
  trajectory(0, th, th_dot, tau_ext);
  plant->reset(th);
  const auto to_t = [](const Eigen::Vector3d& x) { return pc::Vec3<T>(T(x(0)), T(x(1)), T(x(2))); };
  const auto measure = [&]() {
    const sim::Sensors sn = plant->sense();
    c.m.q = to_t(sn.q);
    c.m.qdot = to_t(sn.qdot);
    c.m.tau_joint = to_t(sn.tau_joint);
  };
  measure();
  c.ctl.reset(c.m);

  std::uint64_t ticks_step = 0;
  std::uint64_t ticks_empty = 0;
  int saturated = 0;
  int moving = 0;
  int pushed = 0;
  bool finite = true;
  bool replay_same = true;
  for (int chunk = 0; chunk < kCalls / kChunk; ++chunk) {
    snapshot = c.ctl;
    for (int i = 0; i < kChunk; ++i) {
      const int k = chunk * kChunk + i;
      trajectory(k, th, th_dot, tau_ext);
      c.ref.theta = to_t(th);
      c.ref.theta_dot = to_t(th_dot);
      measure();
      samples[i] = Sample{c.ref.theta, c.ref.theta_dot, c.m.q, c.m.qdot, c.m.tau_joint};
      finger_step(c);
      saturated += c.cmd.saturated[0] || c.cmd.saturated[1] || c.cmd.saturated[2] ? 1 : 0;
      moving += phalanx::math::abs(c.m.qdot(2)) > T(0.2F) ? 1 : 0;
      pushed += tau_ext(2) != 0.0 ? 1 : 0;
      for (int j = 0; j < 3; ++j) finite = finite && c.cmd.pwm(j) == c.cmd.pwm(j);
      plant->set_external_torque(tau_ext);
      plant->step(Eigen::Vector3d(static_cast<double>(c.cmd.pwm(0)), static_cast<double>(c.cmd.pwm(1)),
                                  static_cast<double>(c.cmd.pwm(2))),
                  1.0e-3);
    }
    const pc::FingerCommand<T> last = c.cmd;
    c.ctl = snapshot;
    ticks_step += replay(finger_step, c, samples);
    replay_same = replay_same && c.cmd.pwm == last.pwm && c.cmd.tau_cmd == last.tau_cmd;
    ticks_empty += replay(finger_empty, c, samples);
  }
  using phalanx::board::icount::kInstructionsPerTick;
  const double gross = static_cast<double>(ticks_step * kInstructionsPerTick) / kCalls;
  const double overhead = static_cast<double>(ticks_empty * kInstructionsPerTick) / kCalls;
  phalanx::target::Line line;
  line.text("bench_step finger [FingerController::step: thumb FRS+FC, admittance on, limits; simulated-thumb inputs] ");
  line.text(kScalarName).text(" on ").text(kCoreName).text(": ");
  line.dec(kCalls).text(" calls, ").real(gross - overhead, 2).text(" instructions/step (+-");
  line.real(2.0 * kInstructionsPerTick / kChunk, 2).text(")");
  line.flush();
  line.text("  (with replay loop and call ").real(gross, 2).text(", loop and call alone ").real(overhead, 2);
  line.text("; steps with a limit active ").dec(saturated).text(", flexion motor > 0.2 rad/s ").dec(moving);
  line.text(", with external torque ").dec(pushed).text(")").flush();
  if (!finite) phalanx::target::write("bench_step: FAIL: NaN in the finger command\n");
  if (!replay_same) phalanx::target::write("bench_step: FAIL: the replay did not reproduce the closed loop\n");
  return finite && replay_same && saturated > 0 && moving > 0;
}
#endif
}  // namespace

int main() {
  phalanx::board::icount::start();
  Gains g;
  Io io;
  const std::uint32_t t_empty = run(empty_step, g, io);
  Io io2;
  const std::uint32_t t_step = run(placeholder_step, g, io2);
  report("placeholder [3-motor PD+FF MAC]", t_step, t_empty);
  // The plant must have moved and stayed bounded, or the numbers are for nothing.
  bool sane = io2.q[0] != T(0.0F) && io2.u[0] <= g.u_max && -g.u_max <= io2.u[0];
  if (!sane) phalanx::target::write("bench_step: FAIL: implausible state after the run\n");
#if defined(PHALANX_BENCH_FINGER)
  sane = bench_finger() && sane;
#endif
  return sane ? 0 : 1;
}
