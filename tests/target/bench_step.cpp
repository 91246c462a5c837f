// bench_step: instructions per call of a control step on the emulated
// boards, measured with the icount timer (board/qemu_common/icount.hpp; QEMU
// runs with -icount shift=0, so the count is exact and independent of the
// host). Built once per scalar:
//   float on the M4 (FPU), Q16 on the M3, float on the M3 (soft-float).
//
// Two steps are measured:
//  - `finger`: phalanx::control::FingerController<T>::step() with the default
//    FingerControllerConfig (3 motors; FRS, friction compensation,
//    admittance, limits as that config selects), when
//    control/finger/finger_controller.hpp exists;
//  - `placeholder`: a 3-motor PD + feed-forward multiply-accumulate,
//      u_i = sat(kp_i (r_i - q_i) + kd_i (rd_i - qd_i) + ff_i, +-u_max),
//    as a fixed yardstick of the scalar's arithmetic cost.
//
// Method: N calls through a volatile function pointer, once with the step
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
struct FingerCtx {
  pc::FingerController<T> ctl;
  pc::FingerReference<T> ref;
  pc::FingerMeasurement<T> m;
  pc::FingerCommand<T> cmd;
};
using FingerFn = void (*)(FingerCtx&);

[[gnu::noinline]] void finger_step(FingerCtx& c) { c.cmd = c.ctl.step(c.ref, c.m); }
[[gnu::noinline]] void finger_empty(FingerCtx& c) { asm volatile("" : : "r"(&c) : "memory"); }

// A crude plant closes the loop so that every step sees a new state:
// qdot = 4 * pwm (rad/s per unit duty), q integrates it.
std::uint32_t run_finger(FingerFn step, FingerCtx& c) {
  FingerFn volatile fn = step;
  const T dt = T(0.001F);
  const T gain = T(4.0F);
  const std::uint32_t t0 = phalanx::board::icount::now();
  for (int k = 0; k < kCalls; ++k) {
    fn(c);
    const int j = k % 3;
    c.m.qdot(j) = gain * c.cmd.pwm(j);
    c.m.q(j) = c.m.q(j) + c.m.qdot(j) * dt;
  }
  return phalanx::board::icount::now() - t0;
}

bool bench_finger() {
  static FingerCtx c;  // static: the controller state is large for a stack
  const pc::Validation v = c.ctl.configure(pc::FingerControllerConfig{});
  if (!v.ok()) {
    phalanx::target::write("bench_step: FAIL: default FingerControllerConfig refused\n");
    return false;
  }
  c.ref.theta << T(0.3F), T(0.05F), T(0.4F);
  c.ctl.reset(c.m);
  const std::uint32_t t_empty = run_finger(finger_empty, c);
  c.ctl.reset(c.m);
  const std::uint32_t t_step = run_finger(finger_step, c);
  report("finger [FingerController::step, default config]", t_step, t_empty);
  bool finite = true;
  for (int j = 0; j < 3; ++j) finite = finite && c.cmd.pwm(j) == c.cmd.pwm(j);
  if (!finite) phalanx::target::write("bench_step: FAIL: NaN in the finger command\n");
  return finite;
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
