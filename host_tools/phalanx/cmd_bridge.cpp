// phalanx bridge --bus sim|socketcan:IFACE [--hand FILE] [--domain N] [--name HAND]
//
// One hand's CAN bus on a DDS domain with ROS 2's conventions
// (host_tools/bridge/dds_bridge.hpp; topics in README, "The hand on DDS").
// Before anything is written: the bridge parameters (--param NAME=VALUE),
// the hand name, the URDF's joint names (--urdf), the domain, then every
// finger's identity and committed parameter set (reads only). Runs until
// SIGINT/SIGTERM (or --duration S), then commands idle to fingers that run.
// On --bus sim the simulated hand runs in this process, paced to the clock.
// Test hooks: --log FILE (candump -l of the frames it sent and received, wall
// clock), --stats FILE (JSON: counts, command-to-RPDO latency, CPU time).
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <utility>

#include <dds/dds.h>
#include <nlohmann/json.hpp>

#include "host_tools/bridge/bridge_error.hpp"
#include "host_tools/bridge/dds_bridge.hpp"
#include "host_tools/canlog/candump_log.hpp"
#include "host_tools/phalanx/can_commands.hpp"
#include "host_tools/phalanx/can_context.hpp"
#include "host_tools/phalanx/param_option.hpp"

namespace phalanx::cli {

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");
extern "C" void on_bridge_stop_signal(int /*signal*/) { g_stop.store(true); }

struct BridgeArgs {
  CanOptions can;
  std::string name = "hand";
  std::uint32_t domain = 0;
  std::string urdf;
  std::vector<std::string> params;
  double duration_s = 0.0;
  std::string log_file;
  std::string stats_file;
  bool list_params = false;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  return v[k];
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

int run_bridge(BridgeArgs a) {
  bridge::BridgeOptions o;
  o.hand_name = a.name;
  o.domain = a.domain;
  o.urdf = a.urdf;
  for (const std::string& item : a.params) apply_param_option(o.params, item, "bridge");
  if (a.list_params) {
    auto print = [](const control::ParamMeta& m, const float& v) {
      std::printf("%-18s %8.4f %-3s [%g, %g]  %s\n", std::string(m.name).c_str(), static_cast<double>(v),
                  std::string(m.unit).c_str(), static_cast<double>(m.min), static_cast<double>(m.max),
                  std::string(m.help).c_str());
    };
    bridge::BridgeParams::visit_params(std::as_const(o.params), print);
    return kExitOk;
  }
  a.can.realtime = true;  // the simulated hand at the wall clock's pace: DDS peers live in real time
  CanSession s(a.can);
  std::unique_ptr<bridge::DdsBridge> b;
  try {
    b = std::make_unique<bridge::DdsBridge>(s.bus(), s.hand(), o);
  } catch (const bridge::BridgeError& e) {
    throw BadInput(std::string("bridge: ") + e.what());
  }
  std::ofstream log;
  std::unique_ptr<host::CandumpWriter> writer;
  if (!a.log_file.empty()) {
    log.open(a.log_file);
    if (!log) throw BadInput("bridge: --log " + a.log_file + ": cannot be written");
    writer = std::make_unique<host::CandumpWriter>(log, "can0");
    b->link().set_tap([&writer](const drivers::CanFrame& f, bool sent) {
      host::LogEntry e;
      e.time_s = static_cast<double>(dds_time()) * 1e-9;
      e.iface = "can0";
      e.frame = f;
      e.direction = sent ? 'T' : 'R';
      writer->write(e);
    });
  }
  try {
    b->prepare();
  } catch (const bridge::BridgeError& e) {
    std::fprintf(stderr, "phalanx: bridge: %s\n", e.what());
    return kExitFailure;
  }
  std::printf("bridge: hand '%s' (%zu fingers, %zu joints) on DDS domain %u, bus %s\n", a.name.c_str(),
              s.hand().fingers.size(), b->joints().size(), a.domain, s.bus().name().c_str());
  std::fflush(stdout);
  g_stop.store(false);
  auto* prev_int = std::signal(SIGINT, on_bridge_stop_signal);
  auto* prev_term = std::signal(SIGTERM, on_bridge_stop_signal);
  const double cpu0 = cpu_seconds();
  const std::int64_t wall0 = dds_time();
  int rc = kExitOk;
  try {
    b->run(g_stop, a.duration_s);
  } catch (const host::BusError& e) {
    std::fprintf(stderr, "phalanx: bridge: bus: %s\n", e.what());
    rc = kExitFailure;
  }
  std::signal(SIGINT, prev_int);
  std::signal(SIGTERM, prev_term);
  const double wall = static_cast<double>(dds_time() - wall0) * 1e-9;
  const double cpu = cpu_seconds() - cpu0;
  const bridge::BridgeStats& st = b->stats();
  std::printf("bridge: %llu joint states, %llu commands accepted, %llu refused, %llu holds, %llu idles; CPU %.1f %%\n",
              static_cast<unsigned long long>(st.joint_states), static_cast<unsigned long long>(st.commands_accepted),
              static_cast<unsigned long long>(st.commands_refused), static_cast<unsigned long long>(st.holds),
              static_cast<unsigned long long>(st.idles), wall > 0.0 ? 100.0 * cpu / wall : 0.0);
  if (!a.stats_file.empty()) {
    nlohmann::json j;
    j["hand"] = a.name;
    j["joint_states"] = st.joint_states;
    j["commands_accepted"] = st.commands_accepted;
    j["commands_refused"] = st.commands_refused;
    j["last_refusal"] = st.last_refusal;
    j["trajectories"] = st.trajectories;
    j["holds"] = st.holds;
    j["idles"] = st.idles;
    j["loops"] = st.loops;
    j["wall_s"] = wall;
    j["cpu_s"] = cpu;
    j["command_to_rpdo_us"] = {{"samples", st.command_to_rpdo_us.size()},
                               {"median", percentile(st.command_to_rpdo_us, 0.5)},
                               {"p99", percentile(st.command_to_rpdo_us, 0.99)}};
    std::ofstream(a.stats_file) << j.dump(2) << "\n";
  }
  return rc;
}

}  // namespace

void register_bridge(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out) {
  auto a = std::make_shared<BridgeArgs>();
  CLI::App* cmd = app.add_subcommand("bridge", "the hand on a DDS domain, with ROS 2's topics, types and QoS");
  add_can_options(*cmd, a->can, false);
  cmd->add_option("--name", a->name, "hand name: the topics are rt/<name>/...")->capture_default_str();
  cmd->add_option("--domain", a->domain, "DDS domain id (ROS_DOMAIN_ID)")->capture_default_str();
  cmd->add_option("--urdf", a->urdf, "the hand's URDF: every joint name must be one of its joints");
  cmd->add_option("--param", a->params, "bridge parameter NAME=VALUE (--list-params)");
  cmd->add_flag("--list-params", a->list_params, "print the bridge parameters and exit");
  cmd->add_option("--duration", a->duration_s, "seconds, then stop (default: until SIGINT/SIGTERM)")
      ->check(CLI::Range(0.0, 1.0e6));
  cmd->add_option("--log", a->log_file, "candump -l log of the frames sent and received");
  cmd->add_option("--stats", a->stats_file, "JSON: counts, command-to-RPDO latency, CPU time");
  out.emplace_back(cmd, [a] { return run_bridge(*a); });
}

}  // namespace phalanx::cli
