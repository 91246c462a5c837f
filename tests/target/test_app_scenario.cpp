// The finger application on the emulated board, plant in the loop
// (board/qemu_common/plant_board.hpp): FingerApp<Scalar, PlantIo<Scalar>>
// with the simulated thumb compiled into the image, sampling in SysTick,
// control in PendSV, commands and plant in thread mode. Scalar: the
// board's (float on the M4, Q16 on the M3).
//
//   app_scenario       the script of board/sim/app_scenario.hpp (boot, store
//                      the FRS + FC set, idle -> run, a 5 deg flexion and a
//                      5 deg abduction step via set_reference, heartbeats),
//                      back to back in simulated time (see app_loop.hpp for
//                      why); prints its `scenario ...` lines, which the host
//                      build's scenario.compare.app.* tests compare with
//                      host_sim --scenario app-steps, and the instructions
//                      per on_control() (icount: -icount shift=0);
//   app_timer_paced    the same application clocked by a running SysTick at
//                      the LoopConfig period (0.2 s: the spin costs 1e6
//                      instructions per ms), checking that every period
//                      samples once and controls once.
#include "board/qemu_common/plant_board.hpp"
#include "board/sim/app_scenario.hpp"
#include "control/fixed/fixed.hpp"
#include "tests/target/harness/ttest.hpp"

namespace {
using namespace phalanx;
#if defined(PHALANX_SCALAR_Q16)
using T = fixed::Q16;
constexpr const char* kScalar = "q16";
#else
using T = float;
constexpr const char* kScalar = "float";
#endif
using Board = board::PlantBoard<T>;

// The line writer of put_app_scenario_line (target::Line's dec takes int64).
struct LineOut {
  target::Line& l;
  LineOut& text(const char* s) {
    l.text(s);
    return *this;
  }
  LineOut& real(double v, int d) {
    l.real(v, d);
    return *this;
  }
  LineOut& dec(std::int64_t v) {
    l.dec(v);
    return *this;
  }
};

Board g_board(sim::default_plant_params(), sim::app_scenario_start_theta());
Board g_paced(sim::default_plant_params(), sim::app_scenario_start_theta(), board::AppLoop::Pacing::timer);
}  // namespace

TEST(app_scenario) {
  ASSERT_TRUE(g_board.ok());
  const firmware::BootReport boot = g_board.boot();
  ASSERT_TRUE(boot.source == firmware::BootSource::defaults);  // the RAM flash starts erased
  const sim::AppScenarioResult r = sim::run_app_scenario(g_board);
  g_board.stop();
  if (!r.ok) {
    target::Line l;
    l.text("app scenario failed: ").text(r.failure).text(" fault=").dec(static_cast<int>(r.fault)).flush();
  }
  ASSERT_TRUE(r.ok);
  for (const bool flexion : {true, false}) {
    target::Line l;
    LineOut o{l};
    sim::put_app_scenario_line(o, flexion, kScalar, flexion ? r.flexion : r.abduction);
    l.flush();
  }
  const auto& c = g_board.control_cost();
  {
    target::Line l;
    l.text("app_control ").text(kScalar).text(" steps=").udec(c.steps).text(" instructions_per_step=");
    l.real(static_cast<double>(c.instructions) / static_cast<double>(c.steps), 1);
    l.text(" run_steps=").udec(c.run_steps).text(" run_instructions_per_step=");
    l.real(static_cast<double>(c.run_instructions) / static_cast<double>(c.run_steps), 1);
    l.text(" cycles=").udec(r.cycles).text(" samples_missed=").udec(r.samples_missed);
    l.text(" stale=").udec(r.stale_samples).text(" overruns=").udec(board::AppLoop::overruns());
    l.flush();
  }
  ASSERT_EQ(r.samples_missed, 0U);
  ASSERT_EQ(r.stale_samples, 0U);
  ASSERT_EQ(board::AppLoop::overruns(), 0U);
  ASSERT_EQ(board::AppLoop::samples(), board::AppLoop::control_steps());
  ASSERT_TRUE(sim::app_phase_meets_requirement(r.flexion));
  ASSERT_TRUE(sim::app_phase_meets_requirement(r.abduction));
}

TEST(app_timer_paced) {
  ASSERT_TRUE(g_paced.ok());
  (void)g_paced.boot();
  ASSERT_EQ(board::AppLoop::period_us(), 1000U);  // the LoopConfig default, 1 kHz
  ASSERT_TRUE(g_paced.submit(firmware::Command::set_mode(firmware::Mode::run)).ok());
  const std::uint32_t t0 = board::icount::now();
  constexpr int kCycles = 200;
  for (int i = 0; i < kCycles; ++i) {
    if (i % 5 == 0) (void)g_paced.submit(firmware::Command::heartbeat());
    g_paced.cycle();
  }
  const std::uint32_t ticks = board::icount::now() - t0;
  g_paced.stop();
  const auto& app = g_paced.app();
  target::Line l;
  l.text("app_timer_paced cycles=").udec(app.status().cycles).text(" samples=").udec(board::AppLoop::samples());
  l.text(" virtual_ms=").real(static_cast<double>(ticks) / 25000.0, 3).flush();
  ASSERT_TRUE(app.mode() == firmware::Mode::run);
  ASSERT_EQ(app.status().samples_missed, 0U);
  ASSERT_EQ(app.status().stale_samples, 0U);
  ASSERT_EQ(board::AppLoop::overruns(), 0U);
  // 200 periods of 1 ms of virtual time (25 000 timer ticks each), +-1 period.
  ASSERT_TRUE(ticks > 199U * 25000U && ticks < 201U * 25000U);
}
