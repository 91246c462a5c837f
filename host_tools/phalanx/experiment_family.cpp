#include "host_tools/phalanx/experiment_family.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#if defined(PHALANX_HAVE_SIM)
#include "board/sim/finger_plant_host.hpp"
#include "board/sim/param_file.hpp"
#include "control/finger/representability_check.hpp"
#include "control/fixed/fixed.hpp"
#include "host_tools/experiment/closed_loop.hpp"
#include "host_tools/experiment/family.hpp"
#endif

namespace phalanx::cli {

#if defined(PHALANX_HAVE_SIM)

namespace ex = experiment;

std::string q16_refusal(const control::FingerControllerConfig& base, const std::vector<double>& bandwidths) {
  const auto check = [](const control::FingerControllerConfig& cfg) -> std::string {
    if (const control::Validation v = cfg.validate(); !v.ok())
      return std::string(v.field) + ": " + std::string(v.reason);
    if (const control::Validation v = control::check_representable<fixed::Q16>(cfg); !v.ok()) {
      return std::string(v.field) + ": " + std::string(v.reason);
    }
    return {};
  };
  if (std::string why = check(base); !why.empty()) return why + " (the file as written)";
  for (const double bw : bandwidths) {
    for (const ex::Controller c : {ex::Controller::pd, ex::Controller::frs_fc}) {
      ex::RunSpec s;
      s.controller = c;
      s.bandwidth_rad_s = bw;
      s.scalar = ex::Scalar::fixed;
      if (std::string why = check(ex::controller_for(s, base)); !why.empty()) {
        return why + " (tuned to " + std::to_string(static_cast<int>(bw)) + " rad/s for " +
               std::string(ex::to_string(c)) + ")";
      }
    }
  }
  return {};
}

namespace {

/// "--tune identified": the plant identified as a finger is, by this tool's
/// own `phalanx identify` (host_tools/identify: the finger's sequence over the
/// simulated bus, the thesis fit) on a hand of one finger on that plant, in a
/// child process; the controller set it writes is the plant's base set.
/// DIR/identify/plant_NN/ keeps the plant and hand files, the log and the report.
control::FingerControllerConfig identify_plant(const std::filesystem::path& out, int index,
                                               const sim::PlantParams& plant,
                                               const control::FingerControllerConfig& base) {
  char name[32];
  std::snprintf(name, sizeof name, "plant_%02d", index);
  const std::filesystem::path dir = out / "identify" / name;
  std::filesystem::create_directories(dir);
  sim::write_param_file(dir / "plant.toml", plant, "phalanx family plant (identified by phalanx identify)");
  {
    std::ofstream hand(dir / "hand.toml");
    hand << "# One finger on a plant of the family (phalanx experiment --tune identified).\n"
         << "name = \"family " << name << "\"\n\n[[finger]]\nname = \"thumb\"\nnode = 1\nplant = \"plant.toml\"\n";
    if (!hand) throw std::runtime_error("cannot write " + (dir / "hand.toml").string());
  }
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string cmd = "'" + self + "' identify --hand '" + (dir / "hand.toml").string() +
                          "' --sim-state none --motors 1,2,3 --no-plots --out '" + (dir / "id").string() + "' >'" +
                          (dir / "identify.log").string() + "' 2>&1";
  if (const int rc = std::system(cmd.c_str()); rc != 0) {
    throw std::runtime_error("phalanx identify failed (status " + std::to_string(rc) + ", see " +
                             (dir / "identify.log").string() + ")");
  }
  control::FingerControllerConfig cfg = base;
  // One finger addressed: identify writes into --out itself, no per-finger subdirectory.
  const sim::ParamLoadResult r = sim::load_param_file(dir / "id" / "controller.toml", cfg);
  if (!r.ok()) throw std::runtime_error("identified controller set: " + r.to_string());
  return cfg;
}

}  // namespace

int run_family_command(const FamilyArgs& a, const control::FingerControllerConfig& base) {
  constexpr int kOk = 0;
  constexpr int kRunFailure = 1;
  constexpr int kBadInput = 2;
  ex::FamilyOptions opt;
  opt.plants = a.plants;
  opt.seed = a.seed;
  opt.base_controller = base;
  opt.bandwidth_rad_s = a.bandwidth_rad_s;
  opt.threads = a.threads;
  opt.out_dir = a.out;
  if (a.tune == "truth") {
    opt.tune = ex::FamilyTune::truth;
  } else if (a.tune == "identified") {
    opt.tune = ex::FamilyTune::identified;
    opt.identifier = [out = std::filesystem::path(a.out)](int index, const sim::PlantParams& plant,
                                                          const control::FingerControllerConfig& base_set) {
      return identify_plant(out, index, plant, base_set);
    };
  } else {
    std::cerr << "phalanx experiment: --tune must be truth or identified, not '" << a.tune << "'\n";
    return kBadInput;
  }
  if (!a.ranges_file.empty()) {
    const sim::ParamLoadResult r = sim::load_param_file(a.ranges_file, opt.ranges);
    if (!r.ok()) {
      std::cerr << "phalanx experiment: family ranges refused, nothing was run:\n" << r.to_string() << '\n';
      return kBadInput;
    }
  }
  if (!a.plant_file.empty()) {
    try {
      opt.base_plant = sim::load_plant_file(a.plant_file);
    } catch (const std::exception& e) {
      std::cerr << "phalanx experiment: plant file refused, nothing was run:\n" << e.what() << '\n';
      return kBadInput;
    }
  }
  opt.runner = [](const ex::RunSpec& s, const sim::PlantParams& p, const control::FingerControllerConfig& c) {
    return ex::run_closed_loop(s, p, c);
  };
  ex::FamilyResult r;
  try {
    r = ex::run_family(opt);
  } catch (const std::invalid_argument& e) {
    std::cerr << "phalanx experiment: " << e.what() << "; nothing was run\n";
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "phalanx experiment: " << e.what() << '\n';
    return kRunFailure;
  }
  std::cout << "wrote " << (std::filesystem::path(a.out) / "results.json").string() << ", report.md, plants/\n";
  for (const ex::PlantOutcome& p : r.plants) {
    if (!p.errors.empty()) return kRunFailure;
  }
  return kOk;
}

#else

std::string q16_refusal(const control::FingerControllerConfig&, const std::vector<double>&) { return {}; }

int run_family_command(const FamilyArgs&, const control::FingerControllerConfig&) {
  std::cerr << "phalanx experiment: not available (this build has no simulated finger)\n";
  return 2;
}

#endif

}  // namespace phalanx::cli
