// phalanx: the host command-line tool.
//
//   phalanx experiment [--plant FILE] [--out DIR] [--bandwidth RAD_S]
//                      [--controllers pd,pd_fc,frs,frs_fc] [--directions a,..,h]
//                      [--references step,blended] [--scalars float,fixed]
//                      [--no-plots] [--no-sweep] [--no-friction-vs-dob] [--no-admittance] [--threads N]
//                      [--plants N --seed S --tune truth|identified --family-ranges FILE]
//   phalanx plant --dump FILE
//   phalanx scan | params ... | monitor | decode FILE | eds | dbc | budget
//       (CAN: host_tools/phalanx/can_commands.hpp; --bus sim | socketcan:IFACE,
//        before or after the subcommand)
//
// Exit codes: 0 ok, 1 a run (or writing its results) failed, 2 bad input
// (command line or plant file; the plant loader's message names the file,
// line, key and reason).
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

// CLI11 2.1's string splitting trips GCC 12's -Wnull-dereference (a false
// positive inside libstdc++'s basic_string once inlined); silenced for this file.
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <CLI/CLI.hpp>

#include "host_tools/experiment/experiment.hpp"
#include "host_tools/experiment/run_spec.hpp"
#include "host_tools/phalanx/can_commands.hpp"
#include "host_tools/phalanx/can_context.hpp"
#include "host_tools/phalanx/experiment_family.hpp"

#if defined(PHALANX_HAVE_SIM)
#include "board/sim/finger_plant_host.hpp"
#include "board/sim/param_file.hpp"
#include "host_tools/experiment/closed_loop.hpp"
#endif

namespace {

namespace ex = phalanx::experiment;

constexpr int kExitOk = 0;
constexpr int kExitRunFailure = 1;
constexpr int kExitBadInput = 2;

// Parses a list of names into enum values; false (with a message) on an unknown name.
template <typename E>
bool parse_names(const std::vector<std::string>& names, const char* what, std::vector<E>& out) {
  if (names.empty()) return true;  // keep the default: all
  out.clear();
  for (const auto& n : names) {
    const auto v = ex::from_string<E>(n);
    if (!v) {
      std::cerr << "phalanx experiment: unknown " << what << " '" << n << "'\n";
      return false;
    }
    out.push_back(*v);
  }
  return true;
}

struct ExperimentArgs {
  std::string plant;
  std::string controller;
  std::string out = "out/experiment";
  double bandwidth = ex::kDefaultBandwidth_rad_s;
  std::vector<std::string> controllers, directions, references, scalars;
  bool no_plots = false;
  bool no_sweep = false;
  bool no_fvd = false;
  bool no_admittance = false;
  unsigned threads = 2;
  phalanx::cli::FamilyArgs family;  // --plants N: the family of fingers instead of one plant
};

int run_experiment_command(const ExperimentArgs& a) {
  ex::ExperimentOptions opt;
  opt.out_dir = a.out;
  opt.bandwidth_rad_s = a.bandwidth;
  opt.plots = !a.no_plots;
  opt.sweep = !a.no_sweep;
  opt.friction_vs_dob = !a.no_fvd;
  opt.admittance = !a.no_admittance;
  opt.threads = a.threads;
  if (!parse_names(a.controllers, "controller", opt.controllers) ||
      !parse_names(a.directions, "direction", opt.directions) ||
      !parse_names(a.references, "reference", opt.references) || !parse_names(a.scalars, "scalar", opt.scalars)) {
    return kExitBadInput;
  }
#if defined(PHALANX_HAVE_SIM)
  namespace sim = phalanx::sim;
  sim::PlantParams plant = sim::realistic_plant_params();  // the thumb, realistic drive on (issue 9)
  if (!a.plant.empty()) {
    opt.plant_file = a.plant;
    try {
      plant = sim::load_plant_file(a.plant);
    } catch (const sim::ParamFileError& e) {
      std::cerr << "phalanx experiment: plant file refused, nothing was run:\n" << e.what() << '\n';
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "phalanx experiment: plant file " << a.plant << ": " << e.what() << '\n';
      return kExitBadInput;
    }
  }
  opt.plant = sim::params_to_json(plant);
  phalanx::control::FingerControllerConfig base = ex::thumb_controller_defaults(plant);  // matched to its drive
  if (!a.controller.empty()) {
    const sim::ParamLoadResult r = sim::load_param_file(a.controller, base);
    if (!r.ok()) {
      std::cerr << "phalanx experiment: controller file refused, nothing was run:\n" << r.to_string() << '\n';
      return kExitBadInput;
    }
    // The Q16 build must hold every constant derived from the set, at every
    // bandwidth the experiment tunes it to, before anything runs (issue 9).
    const bool fixed_runs = a.family.plants > 0 ||
                            std::find(opt.scalars.begin(), opt.scalars.end(), ex::Scalar::fixed) != opt.scalars.end();
    std::vector<double> bandwidths{a.bandwidth};
    if (opt.sweep && a.family.plants == 0) {
      bandwidths.insert(bandwidths.end(), opt.sweep_bandwidths.begin(), opt.sweep_bandwidths.end());
    }
    if (const std::string why = phalanx::cli::q16_refusal(base, bandwidths); fixed_runs && !why.empty()) {
      std::cerr << "phalanx experiment: controller file refused, nothing was run:\n"
                << a.controller << ": " << why << '\n';
      return kExitBadInput;
    }
  }
  if (a.family.plants > 0) {
    phalanx::cli::FamilyArgs f = a.family;
    f.plant_file = a.plant;
    f.out = a.out;
    f.bandwidth_rad_s = a.bandwidth;
    f.threads = a.threads;
    return phalanx::cli::run_family_command(f, base);
  }
  opt.runner = [plant, base](const ex::RunSpec& s) { return ex::run_closed_loop(s, plant, base); };
#else
  std::cerr << "phalanx experiment: not available (this build has no simulated finger)\n";
  return kExitBadInput;
#endif
  if (const std::string why = ex::check_options(opt); !why.empty()) {
    std::cerr << "phalanx experiment: " << why << '\n';
    return kExitBadInput;
  }
  return ex::run_experiment(opt);
}

template <typename Config>
int dump_params(const char* command, const std::string& path, const Config& cfg, const char* title) {
#if defined(PHALANX_HAVE_SIM)
  try {
    phalanx::sim::write_param_file(path, cfg, title);
  } catch (const std::exception& e) {
    std::cerr << "phalanx " << command << " --dump: " << e.what() << '\n';
    return kExitRunFailure;
  }
  std::cout << "wrote " << path << '\n';
  return kExitOk;
#else
  (void)path;
  (void)cfg;
  (void)title;
  std::cerr << "phalanx " << command << " --dump: not available (this build has no parameter files)\n";
  return kExitBadInput;
#endif
}

int dump_plant(const std::string& path) {
#if defined(PHALANX_HAVE_SIM)
  return dump_params("plant", path, phalanx::sim::default_plant_params(),
                     "phalanx simulated finger: the thumb of the thesis (generated from the defaults)");
#else
  return dump_params("plant", path, 0, "");
#endif
}

int dump_controller(const std::string& path) {
#if defined(PHALANX_HAVE_SIM)
  return dump_params("controller", path, ex::thumb_controller_defaults(),
                     "phalanx finger controller: the thumb's parameter set (generated from the defaults)");
#else
  return dump_params("controller", path, 0, "");
#endif
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"phalanx: host tools for the phalanx finger controllers"};
  app.require_subcommand(1);

  ExperimentArgs ea;
  CLI::App* exp = app.add_subcommand("experiment", "reproduce SPEC §5 on the simulated thumb");
  exp->add_option("--plant", ea.plant,
                  "plant parameter file (TOML); default: the built-in thumb with the realistic drive "
                  "(= board/sim/thumb_realistic.toml)")
      ->check(CLI::ExistingFile);
  exp->add_option("--controller", ea.controller,
                  "controller parameter file (TOML); its gains are re-tuned per run by the bandwidth rule")
      ->check(CLI::ExistingFile);
  exp->add_option("--out", ea.out, "output directory")->capture_default_str();
  exp->add_option("--bandwidth", ea.bandwidth, "nominal closed-loop bandwidth (rad/s)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  exp->add_option("--controllers", ea.controllers, "pd,pd_fc,frs,frs_fc (default all)")->delimiter(',');
  exp->add_option("--directions", ea.directions, "a..h (default all)")->delimiter(',');
  exp->add_option("--references", ea.references, "step,blended (default both)")->delimiter(',');
  exp->add_option("--scalars", ea.scalars, "float,fixed (default both)")->delimiter(',');
  exp->add_flag("--no-plots", ea.no_plots, "do not write plots");
  exp->add_flag("--no-sweep", ea.no_sweep, "skip the bandwidth sweep");
  exp->add_flag("--no-friction-vs-dob", ea.no_fvd, "skip the §5.2 friction-vs-DOB cases");
  exp->add_flag("--no-admittance", ea.no_admittance, "skip the admittance study (stiffness sweep, external push)");
  exp->add_option("--threads", ea.threads, "worker threads")->capture_default_str()->check(CLI::Range(1U, 64U));
  exp->add_option("--plants", ea.family.plants,
                  "run the acceptance set on N random plants around --plant (the family of fingers)")
      ->check(CLI::Range(1, 1000));
  exp->add_option("--seed", ea.family.seed, "seed of the family of plants")->capture_default_str();
  exp->add_option("--tune", ea.family.tune, "family: controller from the plants' true values or identified ones")
      ->capture_default_str();
  exp->add_option("--family-ranges", ea.family.ranges_file, "family: the ranges as a parameter file (TOML)")
      ->check(CLI::ExistingFile);

  std::string dump_path;
  CLI::App* plant = app.add_subcommand("plant", "plant parameter files");
  plant->add_option("--dump", dump_path, "write the default plant parameter file to FILE")->required();
  std::string controller_dump_path;
  CLI::App* controller = app.add_subcommand("controller", "controller parameter files");
  controller->add_option("--dump", controller_dump_path, "write the thumb's controller parameter file to FILE")
      ->required();

  // --bus, --hand, ... before the subcommand; each CAN command takes them
  // unless it was given its own (can_context.hpp).
  phalanx::cli::CanOptions global_can;
  phalanx::cli::add_global_can_options(app, global_can);
  const auto can_commands = phalanx::cli::add_can_commands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  try {
    if (exp->parsed()) return run_experiment_command(ea);
    if (plant->parsed()) return dump_plant(dump_path);
    if (controller->parsed()) return dump_controller(controller_dump_path);
    if (const auto code = phalanx::cli::run_can_command(*can_commands)) return *code;
  } catch (const std::exception& e) {
    std::cerr << "phalanx: " << e.what() << '\n';
    return kExitRunFailure;
  }
  return kExitBadInput;
}
