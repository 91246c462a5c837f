// phalanx identify: friction and inertia identification end to end (SPEC §2,
// issue 8). For each addressed finger and motor the finger runs its
// sequence (firmware/identify), the tool uploads the log (0x2103), fits the
// thesis routine and Connette's three ways (host_tools/identify), writes
// DIR/identification.json, DIR/report.md, the logs and (if the fits are
// feasible, or with --force) a parameter-set file with the identified
// values; --flash writes, verifies and stores it through the params path.
// --from LOG... re-fits saved logs without a hand.
//
// Exit codes: 0 done (and feasible, and flashed if asked); 1 a sequence,
// an upload or the flash failed, or the fits are not feasible; 2 refused
// before anything was sent (bad options, a node that is not a finger, a
// log that cannot be read).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>

#include "board/sim/param_file.hpp"
#include "host_tools/bus/sim_hand_bus.hpp"
#include "host_tools/canopen/node_identity.hpp"
#include "host_tools/canopen/param_transfer.hpp"
#include "host_tools/canopen/param_write.hpp"
#include "host_tools/identify/friction_fit.hpp"
#include "host_tools/identify/id_compare.hpp"
#include "host_tools/identify/id_log.hpp"
#include "host_tools/identify/id_report.hpp"
#include "host_tools/identify/id_session.hpp"
#include "host_tools/identify/sim_person.hpp"
#include "host_tools/params/param_set_file.hpp"
#include "host_tools/phalanx/can_commands.hpp"
#include "host_tools/phalanx/can_context.hpp"

namespace phalanx::cli {
namespace {

namespace fs = std::filesystem;
namespace idf = host::identify;

struct IdentifyOptions {
  CanOptions can;
  std::vector<int> motors{1, 2, 3};
  bool guided = false;
  bool automatic = false;
  int repeat = 1;
  std::string out;
  bool flash = false;
  bool force = false;
  std::vector<std::string> from;
  std::vector<std::string> compare;  // identification directories to put side by side
  double max_drift = idf::FitOptions{}.max_temperature_drift;
  double max_condition = idf::FitOptions{}.max_condition;
  double consistency = 0.15;          // relative, of b and c against the earlier repetitions
  double consistency_inertia = 0.25;  // relative, of I (its repetitions scatter more, friction_fit.hpp)
  double timeout_s = 120.0;
  double velocity_lag = -1.0;  // s; < 0: from the simulated finger's sensor model, else 0
  bool no_plots = false;
};

const char* phase_text(std::uint8_t p) {
  static thread_local std::string s;
  s = idf::phase_name(p);
  return s.c_str();
}

/// What the person is asked to do in the guided phases (--guided).
const char* person_instruction(std::uint8_t phase) {
  if (phase == static_cast<std::uint8_t>(firmware::IdPhase::guided_negative)) return "its LOWER end";
  if (phase == static_cast<std::uint8_t>(firmware::IdPhase::guided_positive)) return "its UPPER end";
  return nullptr;
}

/// One line per phase (a terminal: the line is rewritten as samples come in).
class PhaseLines {
 public:
  PhaseLines(std::string finger, int motor, int rep, int reps, double rest_s)
      : prefix_(std::move(finger) + " motor " + std::to_string(motor) +
                (reps > 1 ? " rep " + std::to_string(rep) + "/" + std::to_string(reps) : "")),
        motor_(motor),
        rest_s_(rest_s),
        tty_(::isatty(2) != 0) {}
  ~PhaseLines() {
    if (tty_ && open_) std::fputc('\n', stderr);
  }
  PhaseLines(const PhaseLines&) = delete;
  PhaseLines& operator=(const PhaseLines&) = delete;
  void operator()(const idf::IdProgress& p) {
    const bool new_phase = p.phase != phase_ || p.run != run_;
    const double t = static_cast<double>(p.elapsed.count()) * 1e-6;
    if (new_phase && person_instruction(p.phase) != nullptr) {
      if (tty_ && open_) std::fputc('\n', stderr);
      open_ = false;
      std::fprintf(stderr, "%s: push motor %d by hand to %s and hold it there for %.1f s (the other motors hold)\n",
                   prefix_.c_str(), motor_, person_instruction(p.phase), rest_s_);
    }
    if (tty_) {
      if (new_phase && open_) std::fputc('\n', stderr);
      std::fprintf(stderr, "\r%s: %-16s run %u  samples %5u  %6.2f s", prefix_.c_str(), phase_text(p.phase),
                   static_cast<unsigned>(p.run), static_cast<unsigned>(p.samples), t);
      open_ = true;
    } else if (new_phase) {
      std::fprintf(stderr, "%s: %s run %u at %.2f s\n", prefix_.c_str(), phase_text(p.phase),
                   static_cast<unsigned>(p.run), t);
    }
    phase_ = p.phase;
    run_ = p.run;
  }

 private:
  std::string prefix_;
  int motor_;
  double rest_s_;
  bool tty_;
  bool open_ = false;
  std::uint8_t phase_ = 0xFF, run_ = 0xFF;
};

idf::FitOptions fit_options(const IdentifyOptions& o, const firmware::FirmwareParams& p, int motor, double lag) {
  idf::FitOptions f;
  f.velocity_lag = lag;
  f.kt = static_cast<double>(p.controller.actuator.kt);
  f.nominal_inertia = static_cast<double>(motor == 1   ? p.controller.frs_distal.nominal_inertia_1
                                          : motor == 2 ? p.controller.frs_base.nominal_inertia_2
                                                       : p.controller.frs_base.nominal_inertia_3);
  f.max_temperature_drift = o.max_drift;
  f.max_condition = o.max_condition;
  return f;
}

/// Fits every log (reps x motors) and checks the repetitions against each other.
/// The lag of the logged velocity (FitOptions::velocity_lag): --velocity-lag,
/// else the simulated finger's velocity estimate (its plant's sensor model).
double velocity_lag(const IdentifyOptions& o, const idf::IdentifyOutcome& out, const idf::IdLog& log) {
  if (o.velocity_lag >= 0.0) return o.velocity_lag;
  if (out.truth) return idf::first_order_velocity_lag(out.truth->params.sensors.velocity_cutoff, log.period);
  return 0.0;
}

void fit_all(const IdentifyOptions& o, const firmware::FirmwareParams& base,
             const std::vector<std::vector<idf::IdLog>>& logs, idf::IdentifyOutcome& out) {
  if (!logs.empty() && !logs.front().empty()) {
    const double lag = velocity_lag(o, out, logs.front().front());
    char note[200];
    std::snprintf(note, sizeof note, "velocity lag %.3f ms (%s)", lag * 1e3,
                  o.velocity_lag >= 0.0 ? "--velocity-lag"
                  : out.truth           ? "the simulated finger's velocity estimate"
                                        : "none given: the inertia is not corrected for it, see --velocity-lag");
    out.notes.emplace_back(note);
  }
  const auto t0 = std::chrono::steady_clock::now();
  out.reps.clear();
  for (const auto& rep : logs) {
    std::vector<idf::MotorFit> fits;
    fits.reserve(rep.size());
    for (const idf::IdLog& log : rep) {
      fits.push_back(idf::fit_motor(log, fit_options(o, base, log.motor + 1, velocity_lag(o, out, log))));
    }
    out.reps.push_back(std::move(fits));
  }
  for (std::size_t i = 1; i < out.reps.size(); ++i) {
    for (std::size_t k = 0; k < out.reps[i].size(); ++k) {
      std::vector<const idf::MotorFit*> earlier;
      for (std::size_t e = 0; e < i; ++e) earlier.push_back(&out.reps[e][k]);
      idf::check_consistency(out.reps[i][k], earlier, o.consistency, o.consistency_inertia);
    }
  }
  out.fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.kt = static_cast<double>(base.controller.actuator.kt);
  idf::choose(out);
}

void print_summary(const idf::IdentifyOutcome& out) {
  for (std::size_t k = 0; k < out.chosen.size(); ++k) {
    const idf::Chosen& c = out.chosen[k];
    std::printf("%s motor %d: b %.4f N m s/rad, c %.4f N m, I %.4g kg m^2, spread %.4f N m (%s)\n", out.finger.c_str(),
                c.motor, c.b, c.c, c.I, idf::friction_spread(out, k), c.feasible ? "feasible" : "NOT feasible");
    for (const auto& rep : out.reps) {
      for (const std::string& p : rep[k].problems) std::printf("  problem: %s\n", p.c_str());
      for (const idf::Fit& f : rep[k].fits) {
        if (f.routine != "thesis" && f.routine != "inertia") continue;
        for (const std::string& r : f.reasons) std::printf("  %s: %s\n", f.routine.c_str(), r.c_str());
      }
    }
  }
}

/// Writes the outputs; the parameter-set file only if feasible or forced.
void write_outputs(const IdentifyOptions& o, const fs::path& dir, const firmware::FirmwareParams& base,
                   idf::IdentifyOutcome& out, const std::vector<std::vector<idf::IdLog>>& logs) {
  if (out.feasible || o.force) {
    host::ParamSetFile f;
    f.finger = out.finger;
    f.description = std::string("identified by phalanx identify") + (out.feasible ? "" : " (NOT feasible, --force)");
    f.params = idf::identified_set(base, out.chosen);
    host::write_param_set_file(dir / (out.finger + ".toml"), f);
    // The controller part alone, for `phalanx experiment --controller`.
    sim::write_param_file((dir / "controller.toml").string(), f.params.controller,
                          "phalanx finger controller: identified by phalanx identify");
  } else {
    out.notes.emplace_back("no parameter-set file written: the fits are not feasible (use --force to write anyway)");
  }
  if (!o.no_plots && !idf::write_plots(dir, out, logs)) out.notes.emplace_back("no plots: gnuplot is not available");
  idf::write_json(dir / "identification.json", out);
  idf::write_markdown(dir / "report.md", out);
}

int run_from_logs(const IdentifyOptions& o) {
  std::vector<std::vector<idf::IdLog>> logs(1);
  for (const std::string& f : o.from) {
    try {
      logs[0].push_back(idf::load_id_log(f));
    } catch (const idf::IdLogError& e) {
      throw BadInput(e.what());
    }
  }
  const fs::path dir = o.out;
  fs::create_directories(dir);
  idf::IdentifyOutcome out;
  out.finger = o.can.fingers.empty() ? "thumb" : o.can.fingers.front();
  out.source = "saved logs";
  for (const std::string& f : o.from) out.source += " " + f;
  for (const auto& l : logs[0]) out.guided = out.guided || l.guided;
  const firmware::FirmwareParams base{};
  out.notes.emplace_back("re-fit of saved logs: kt and the nominal inertias are the default set's");
  fit_all(o, base, logs, out);
  out.forced = o.force && !out.feasible;
  write_outputs(o, dir, base, out, logs);
  print_summary(out);
  std::printf("wrote %s\n", (dir / "report.md").c_str());
  return out.feasible || o.force ? kExitOk : kExitFailure;
}

int identify_finger(const IdentifyOptions& o, CanSession& s, const Finger& finger, const host::IdentityCheck& id,
                    const fs::path& dir) {
  fs::create_directories(dir / "logs");
  host::ParamLink link(s.bus(), finger.node);
  link.set_identity(id);
  const firmware::FirmwareParams base = link.read_committed();
  idf::IdentifyOutcome out;
  out.finger = finger.name;
  out.node = finger.node;
  out.source = "bus " + s.bus().name();
  out.flash_requested = o.flash;
  out.guided = o.guided;
  if (auto* sim = dynamic_cast<host::SimHandBus*>(&s.bus()); sim != nullptr) {
    if (board::sim_hand::SimFinger* f = sim->hand().finger_by_node(finger.node); f != nullptr) {
      const std::string& file = f->entry().plant_file;
      out.truth = idf::PlantTruth{file.empty() ? "built-in default plant" : file, f->sim().plant().params()};
    }
  }
  idf::SessionOptions so;
  so.timeout = host::Micros(static_cast<std::int64_t>(o.timeout_s * 1e6));
  so.guided = o.guided;
  // On the simulated hand the person of --guided is simulated too
  // (host_tools/identify/sim_person.hpp): it follows the same prompts.
  board::host_sim::HostSim* sim_finger = nullptr;
  if (auto* sim = dynamic_cast<host::SimHandBus*>(&s.bus()); sim != nullptr && o.guided) {
    if (board::sim_hand::SimFinger* f = sim->hand().finger_by_node(finger.node); f != nullptr) {
      sim_finger = &f->sim();
      out.notes.emplace_back("--guided on the simulated hand: a simulated person moved each motor to its ends");
    }
  }
  std::vector<std::vector<idf::IdLog>> logs;
  bool sequences_ok = true;
  for (int rep = 1; rep <= o.repeat && sequences_ok; ++rep) {
    std::vector<idf::IdLog> rep_logs;
    std::vector<double> durations;
    for (const int motor : o.motors) {
      PhaseLines lines(finger.name, motor, rep, o.repeat, static_cast<double>(base.identify.guided_rest_time));
      so.on_progress = [&lines](const idf::IdProgress& p) { lines(p); };
      std::optional<idf::SimPerson> person;
      if (sim_finger != nullptr) person.emplace(*sim_finger, static_cast<std::uint8_t>(motor - 1));
      const idf::MotorRun run = idf::run_motor(s.bus(), finger.node, static_cast<std::uint8_t>(motor - 1), so);
      person.reset();
      durations.push_back(static_cast<double>(run.duration.count()) * 1e-6);
      if (!run.ok) {
        std::fprintf(stderr, "%s motor %d: %s\n", finger.name.c_str(), motor, run.error.c_str());
        out.notes.push_back("motor " + std::to_string(motor) + ", repetition " + std::to_string(rep) + ": " +
                            run.error);
        sequences_ok = false;
        break;
      }
      idf::save_id_log(dir / "logs" / ("rep" + std::to_string(rep) + "_motor" + std::to_string(motor) + ".bin"),
                       run.log);
      rep_logs.push_back(run.log);
    }
    if (!sequences_ok) break;
    logs.push_back(std::move(rep_logs));
    out.durations_s.push_back(durations);
  }
  if (!logs.empty()) fit_all(o, base, logs, out);
  out.feasible = out.feasible && sequences_ok;
  out.forced = o.force && !out.feasible && !logs.empty();
  if (o.flash && !logs.empty() && (out.feasible || o.force)) {
    host::WriteOptions w;
    w.store = true;
    w.retries = 2;
    w.identity = id;
    const host::WriteReport r = host::write_set(s.bus(), finger.node, idf::identified_set(base, out.chosen), w);
    out.flashed = r.ok;
    out.flash_summary = r.summary();
    std::printf("%s: flash: %s\n", finger.name.c_str(), out.flash_summary.c_str());
  } else if (o.flash) {
    out.flash_summary = "nothing written to the finger: the fits are not feasible";
  }
  if (auto* sim = dynamic_cast<host::SimHandBus*>(&s.bus()); sim != nullptr) {
    // What the fault injection (--sim-faults) did so far: the retries had something to do.
    const auto& st = sim->hand().bus().stats();
    std::printf("%s: simulated bus: %llu of %llu frames dropped, %llu duplicated, %llu corrupted\n",
                finger.name.c_str(), static_cast<unsigned long long>(st.dropped),
                static_cast<unsigned long long>(st.frames), static_cast<unsigned long long>(st.duplicated),
                static_cast<unsigned long long>(st.corrupted));
  }
  write_outputs(o, dir, base, out, logs);
  print_summary(out);
  std::printf("%s: wrote %s\n", finger.name.c_str(), (dir / "report.md").c_str());
  const bool ok = sequences_ok && (out.feasible || o.force) && (!o.flash || out.flashed);
  return ok ? kExitOk : kExitFailure;
}

int run_identify(const IdentifyOptions& o) {
  if (o.guided && !o.from.empty()) throw BadInput("--guided runs the finger's sequence: not with --from");
  std::set<int> seen;
  for (const int m : o.motors) {
    if (m < 1 || m > 3) throw BadInput("--motors: motor " + std::to_string(m) + " (motors are 1, 2, 3)");
    if (!seen.insert(m).second) throw BadInput("--motors: motor " + std::to_string(m) + " twice");
  }
  if (o.out.empty()) throw BadInput("--out DIR is required");
  if (!o.compare.empty()) {
    std::vector<fs::path> dirs(o.compare.begin(), o.compare.end());
    const fs::path file = fs::path(o.out) / "plants_side_by_side.md";
    try {
      fs::create_directories(o.out);
      idf::write_comparison(file, dirs);
    } catch (const idf::CompareError& e) {
      throw BadInput(e.what());
    }
    std::printf("wrote %s\n", file.c_str());
    return kExitOk;
  }
  if (!o.from.empty()) {
    if (o.flash) throw BadInput("--flash needs a finger: not with --from");
    return run_from_logs(o);
  }
  CanSession s(o.can);
  // Identity first: every addressed node, before anything is sent.
  std::vector<host::IdentityCheck> ids;
  for (const Finger& f : s.fingers()) {
    host::SdoClient sdo(s.bus(), f.node);
    host::IdentityCheck c = host::check_identity(sdo);
    if (!c.finger()) {
      if (c.kind == host::NodeKind::absent) {
        std::fprintf(stderr, "phalanx: %s\n", host::describe(c).c_str());
        return kExitFailure;
      }
      throw BadInput(host::describe(c) + ": nothing was sent");
    }
    ids.push_back(c);
  }
  int rc = kExitOk;
  const bool one = s.fingers().size() == 1;
  for (std::size_t i = 0; i < s.fingers().size(); ++i) {
    const Finger& f = s.fingers()[i];
    const int r = identify_finger(o, s, f, ids[i], one ? fs::path(o.out) : fs::path(o.out) / f.name);
    if (r != kExitOk) rc = r;
  }
  return rc;
}

}  // namespace

void register_identify(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& out) {
  auto o = std::make_shared<IdentifyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "identify", "friction and inertia identification: run the sequence, fit (thesis, Connette), report, flash");
  add_can_options(*cmd, o->can);
  cmd->add_option("--motors", o->motors, "motors to identify (1 = distal, 2, 3 = base)")->delimiter(',');
  auto* guided =
      cmd->add_flag("--guided", o->guided, "a person moves each motor to its ends (stops are not driven into)");
  cmd->add_flag("--automatic", o->automatic, "find the workspace by the stall search (default)")->excludes(guided);
  cmd->add_option("--repeat", o->repeat, "whole sequences back to back")->check(CLI::Range(1, 100));
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_flag("--flash", o->flash, "write, verify and store the identified set on the finger");
  cmd->add_flag("--force", o->force, "write the set even if the fits are not feasible (the report says so)");
  cmd->add_option("--from", o->from, "re-fit saved logs (DIR/logs/*.bin) instead of running the hand");
  cmd->add_option("--compare", o->compare,
                  "identification directories (of simulated plants) into one report: OUT/plants_side_by_side.md");
  cmd->add_option("--max-drift", o->max_drift, "K: largest temperature drift over a sequence")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--max-condition", o->max_condition, "largest condition number of a feasible fit")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e12));
  cmd->add_option("--consistency", o->consistency, "relative deviation of b, c from the earlier repetitions allowed")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--consistency-inertia", o->consistency_inertia, "the same for the inertia")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--timeout", o->timeout_s, "s of bus time for one motor's sequence")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 3600.0));
  cmd->add_flag("--no-plots", o->no_plots, "no gnuplot PNGs");
  cmd->add_option("--velocity-lag", o->velocity_lag,
                  "s the logged velocity lags the torque (filter + hold); default: the simulated finger's, else 0")
      ->check(CLI::Range(0.0, 0.1));
  out.emplace_back(cmd, [=] { return run_identify(*o); });
}

}  // namespace phalanx::cli
