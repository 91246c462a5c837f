// host_sim: the finger application as a Linux process against the simulated
// finger. Boots from an (emulated, in-memory) flash, runs a scripted
// scenario or idles, and prints one telemetry line every --every cycles.
//
//   host_sim                                  idle for 1 s
//   host_sim --scenario step --duration 2     run, flexion step of +20 deg at 0.2 s
//   host_sim --scenario identify --motor 1    identification of motor 2 (index 1)
//   host_sim --scenario heartbeat-loss        run; the host stops its heartbeat at 0.5 s
//   host_sim --scenario app-steps             the application scenario (board/sim/app_scenario.hpp):
//                                             prints its `scenario ...` lines, exit 1 if a
//                                             step or a requirement fails
//   options: --rate <Hz>, --realtime, --every <cycles>, --scalar float|q16
#include <cmath>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "board/host_sim/host_sim.hpp"
#include "board/sim/app_scenario.hpp"
#include "board/sim/string_line_out.hpp"
#include "control/fixed/fixed.hpp"

namespace {

using namespace phalanx;
using board::host_sim::BasicHostSim;
using board::host_sim::HostSimOptions;
using firmware::Command;
using firmware::Mode;

struct Args {
  std::string scenario = "idle";
  double duration = 1.0;
  float rate = 1000.0F;
  bool realtime = false;
  unsigned every = 100;
  unsigned motor = 1;
  std::string scalar = "float";
};

void report(const char* what, firmware::CommandResult r) {
  if (!r.ok())
    std::printf("# %s refused: %.*s\n", what, static_cast<int>(to_string(r.error).size()), to_string(r.error).data());
}

// The application scenario, the same script as on the emulated boards
// (tests/target/test_app_scenario.cpp); scenario.compare.app.* compares.
template <typename Scalar>
int run_app_steps(const Args& a) {
  HostSimOptions o;
  o.start_theta = sim::app_scenario_start_theta();
  BasicHostSim<Scalar> sim(o);
  (void)sim.boot();
  const sim::AppScenarioResult r = sim::run_app_scenario(sim);
  const char* scalar = a.scalar == "q16" ? "q16" : "float";
  if (!r.ok) {
    std::printf("# app scenario failed: %s (fault=%.*s)\n", r.failure, static_cast<int>(to_string(r.fault).size()),
                to_string(r.fault).data());
    return 1;
  }
  bool meets = true;
  for (const bool flexion : {true, false}) {
    const sim::ScenarioMetrics& m = flexion ? r.flexion : r.abduction;
    sim::StringLineOut line;
    sim::put_app_scenario_line(line, flexion, scalar, m);
    std::printf("%s\n", line.s.c_str());
    meets = meets && sim::app_phase_meets_requirement(m);
  }
  std::printf("# cycles=%u samples_missed=%u stale=%u late_refusals=%u\n", r.cycles, r.samples_missed, r.stale_samples,
              r.late_refusals);
  if (!meets) std::printf("# a step phase misses the requirement\n");
  return meets ? 0 : 1;
}

template <typename Scalar>
int run(const Args& a) {
  if (a.scenario == "app-steps") return run_app_steps<Scalar>(a);
  HostSimOptions o;
  o.realtime = a.realtime;
  BasicHostSim<Scalar> sim(o);
  if (a.rate != firmware::FirmwareParams{}.loop.rate_hz) {
    // Store the set with the requested rate, then power-cycle so that the
    // board boots with it (the rate is read at boot).
    (void)sim.boot();
    const auto s = sim.store(firmware::params_at_rate(firmware::FirmwareParams{}, a.rate));
    if (!s.ok()) {
      std::printf("# storing the parameter set failed: %.*s\n", static_cast<int>(to_string(s.error).size()),
                  to_string(s.error).data());
      return 1;
    }
  }
  const auto boot = a.rate != firmware::FirmwareParams{}.loop.rate_hz ? sim.power_cycle() : sim.boot();
  std::printf("# boot: source=%s sequence=%u rate=%.0f Hz scenario=%s\n",
              boot.source == firmware::BootSource::defaults
                  ? "defaults"
                  : (boot.source == firmware::BootSource::slot_a ? "slot_a" : "slot_b"),
              boot.sequence, static_cast<double>(sim.app().active_parameters().loop.rate_hz), a.scenario.c_str());
  std::uint64_t printed = 0;
  sim.set_telemetry_sink([&](const firmware::Telemetry<Scalar>& t) {
    if (printed++ % a.every == 0U) std::printf("%s\n", board::host_sim::format_telemetry(t).c_str());
  });

  const auto cycles_for = [&](double s) { return static_cast<std::uint64_t>(std::llround(s / sim.period_s())); };
  const std::uint32_t keepalive = static_cast<std::uint32_t>(cycles_for(0.005) == 0U ? 1U : cycles_for(0.005));
  const std::uint64_t total = cycles_for(a.duration);

  if (a.scenario == "idle") {
    sim.run(total);
  } else if (a.scenario == "step" || a.scenario == "heartbeat-loss") {
    sim.set_keepalive(keepalive);
    report("set_mode(run)", sim.submit(Command::set_mode(Mode::run)));
    const std::uint64_t at = cycles_for(0.2);
    sim.run(at);
    const auto theta = sim.app().reference().theta;
    report("set_reference", sim.submit(Command::reference(static_cast<float>(theta(0)), static_cast<float>(theta(1)),
                                                          static_cast<float>(theta(2)) + 0.349F)));
    if (a.scenario == "heartbeat-loss") {
      sim.run(cycles_for(0.3));
      std::printf("# host stops its heartbeat at t=%.4f\n", sim.time_s());
      sim.set_keepalive(0);
    }
    while (sim.cycles() < total) sim.cycle();
  } else if (a.scenario == "identify") {
    sim.set_keepalive(keepalive);
    report("set_mode(identify)", sim.submit(Command::set_mode(Mode::identify, static_cast<std::uint8_t>(a.motor))));
    const std::uint64_t limit = cycles_for(a.duration < 60.0 ? 120.0 : a.duration);
    sim.run_until([&] { return sim.app().mode() != Mode::identify && sim.cycles() > 2U; }, limit);
    const auto& log = sim.app().identification_log();
    std::printf("# identification: mode=%.*s error=%s motor=%u q_min=%.4f q_max=%.4f v100=%.4f N=%zu\n",
                static_cast<int>(to_string(sim.app().mode()).size()), to_string(sim.app().mode()).data(),
                to_string(sim.app().identification().error()), log.motor(), static_cast<double>(log.q_min()),
                static_cast<double>(log.q_max()), static_cast<double>(log.v100()), log.samples_per_run());
    for (std::size_t r = 0; r < firmware::kIdRuns; ++r) {
      double sum_v = 0.0, sum_d = 0.0;
      for (std::size_t i = 0; i < log.run_size(r); ++i) {
        sum_v += static_cast<double>(log.velocity(log.run_begin(r) + i));
        sum_d += static_cast<double>(log.duty(log.run_begin(r) + i));
      }
      const double n = log.run_size(r) == 0U ? 1.0 : static_cast<double>(log.run_size(r));
      std::printf("# run %zu: v_cmd=%+.4f samples=%zu mean_v=%+.4f mean_duty=%+.4f\n", r,
                  static_cast<double>(log.run_velocity(r)), log.run_size(r), sum_v / n, sum_d / n);
    }
  } else {
    std::printf("# unknown scenario '%s'\n", a.scenario.c_str());
    return 2;
  }
  std::printf("# end: t=%.4f mode=%.*s fault=%.*s\n", sim.time_s(),
              static_cast<int>(to_string(sim.app().mode()).size()), to_string(sim.app().mode()).data(),
              static_cast<int>(to_string(sim.app().fault()).size()), to_string(sim.app().fault()).data());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App cli{"host_sim: the finger application against the simulated finger"};
  cli.add_option("--scenario", a.scenario, "idle | step | identify | heartbeat-loss | app-steps");
  cli.add_option("--duration", a.duration, "simulated seconds");
  cli.add_option("--rate", a.rate, "loop rate (Hz), stored and booted");
  cli.add_flag("--realtime", a.realtime, "pace the loop to the wall clock");
  cli.add_option("--every", a.every, "print telemetry every N cycles")->check(CLI::PositiveNumber);
  cli.add_option("--motor", a.motor, "motor index for identify (0, 1, 2)");
  cli.add_option("--scalar", a.scalar, "float | q16")->check(CLI::IsMember({"float", "q16"}));
  CLI11_PARSE(cli, argc, argv);
  return a.scalar == "q16" ? run<fixed::Q16>(a) : run<float>(a);
}
