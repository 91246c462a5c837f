#include "host_tools/experiment/family.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "board/sim/param_file.hpp"
#include "host_tools/experiment/number_text.hpp"

namespace phalanx::experiment {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPercent = 100.0;

std::string num(double v, int digits = 3) { return fixed_text(v, digits); }

const RunResult* find(const std::vector<RunResult>& runs, Controller c, Direction d, Reference r, Scalar s) {
  for (const RunResult& k : runs) {
    if (k.spec.controller == c && k.spec.direction == d && k.spec.reference == r && k.spec.scalar == s) return &k;
  }
  return nullptr;
}

double max_or_nan(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  return *std::max_element(v.begin(), v.end());
}

// Each plant's runs, and the jobs over all plants.
struct Job {
  std::size_t plant = 0;
  RunSpec spec;
  bool ok = false;
  std::string error;
  RunMetrics metrics;
};

}  // namespace

std::string_view to_string(FamilyTune t) { return t == FamilyTune::truth ? "truth" : "identified"; }

Distribution distribution_of(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double x) { return std::isnan(x); }), values.end());
  Distribution d;
  d.n = values.size();
  if (values.empty()) {
    d.median = d.p95 = d.worst = kNaN;
    return d;
  }
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    const double pos = q * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    const double w = pos - static_cast<double>(lo);
    return values[lo] + w * (values[hi] - values[lo]);
  };
  constexpr double kMedian = 0.5;
  constexpr double kP95 = 0.95;
  d.median = at(kMedian);
  d.p95 = at(kP95);
  d.worst = values.back();
  return d;
}

std::vector<RunSpec> family_runs(double bandwidth_rad_s, const FcShape& pd_fc_shape) {
  std::vector<RunSpec> out;
  for (const Reference r : kAllReferences) {
    for (const Direction d : kAllDirections) {
      for (const Scalar s : kAllScalars) {
        RunSpec k;
        k.controller = Controller::frs_fc;
        k.direction = d;
        k.reference = r;
        k.scalar = s;
        k.bandwidth_rad_s = bandwidth_rad_s;
        out.push_back(k);
      }
      RunSpec p;
      p.controller = Controller::pd_fc;
      p.direction = d;
      p.reference = r;
      p.scalar = Scalar::float32;
      p.bandwidth_rad_s = bandwidth_rad_s;
      p.fc_shape = pd_fc_shape;
      out.push_back(p);
    }
  }
  return out;
}

void judge_plant(PlantOutcome& p, double bw) {
  p.requirements = evaluate_requirements(p.runs, bw);
  p.failures.clear();
  for (const std::string& e : p.errors) p.failures.push_back("run failed: " + e);
  bool gated_ok = p.errors.empty();
  for (const Finding& f : p.requirements) {
    if (f.id == "R3") continue;  // reported, not gated
    if (!f.evaluated || !f.reproduced) gated_ok = false;
    for (const SubCheck& c : f.checks) {
      if ((c.kind == SubCheck::Kind::check && !c.holds) || c.kind == SubCheck::Kind::missing) {
        p.failures.push_back(f.id + ": " + c.text);
      }
    }
  }
  p.pass = gated_ok;

  std::vector<double> sse, sse_fixed, cross, q16, rms;
  p.rms_ratio.clear();
  for (const Reference r : kAllReferences) {
    for (const Direction d : kAllDirections) {
      const RunResult* f = find(p.runs, Controller::frs_fc, d, r, Scalar::float32);
      const RunResult* fx = find(p.runs, Controller::frs_fc, d, r, Scalar::fixed);
      const RunResult* pd = find(p.runs, Controller::pd_fc, d, r, Scalar::float32);
      if (f != nullptr) {
        sse.push_back(f->metrics.steady_state_error_deg);
        rms.push_back(f->metrics.rms_error_deg);
        const bool pure = d == Direction::a || d == Direction::b || d == Direction::c || d == Direction::d;
        if (pure && r == Reference::step) {
          cross.push_back(f->metrics.cross_axis_peak_deg / f->spec.amplitude_deg * kPercent);
        }
      }
      if (fx != nullptr) sse_fixed.push_back(fx->metrics.steady_state_error_deg);
      if (f != nullptr && fx != nullptr) {
        for (const auto field : {&RunMetrics::steady_state_error_deg, &RunMetrics::rms_error_deg,
                                 &RunMetrics::cross_axis_peak_deg, &RunMetrics::cross_axis_rms_deg}) {
          const double a = f->metrics.*field;
          const double b = fx->metrics.*field;
          q16.push_back(std::abs(b - a) / std::max(kFixedRel * std::abs(a), kFixedAbs_deg));
        }
      }
      if (f != nullptr && pd != nullptr && pd->metrics.rms_error_deg > 0) {
        p.rms_ratio.push_back(f->metrics.rms_error_deg / pd->metrics.rms_error_deg);
      }
    }
  }
  p.worst_sse_deg = max_or_nan(sse);
  p.worst_sse_fixed_deg = max_or_nan(sse_fixed);
  p.worst_cross_peak_pct = max_or_nan(cross);
  p.worst_q16_tolerance = max_or_nan(q16);
  p.worst_rms_deg = max_or_nan(rms);
  const Distribution ratio = distribution_of(p.rms_ratio);
  p.median_rms_ratio = ratio.median;
  p.worst_rms_ratio = ratio.worst;
}

FamilyResult run_family(const FamilyOptions& opt) {
  std::ostream& log = opt.log != nullptr ? *opt.log : std::cout;
  if (!opt.runner) throw std::invalid_argument("family: no closed-loop runner");
  if (opt.threads == 0) throw std::invalid_argument("family: threads must be at least 1");
  if (!(opt.bandwidth_rad_s > 0)) throw std::invalid_argument("family: bandwidth must be positive");
  if (opt.tune == FamilyTune::identified && !opt.identifier) {
    throw std::invalid_argument("family: --tune identified needs an identification, and none is available here");
  }
  if (!(opt.required_pass_fraction >= 0 && opt.required_pass_fraction <= 1)) {
    throw std::invalid_argument("family: the required pass fraction must be within [0, 1]");
  }
  FamilyResult res;
  res.family = generate_family(opt.base_plant, opt.ranges, opt.seed, opt.plants,
                               controller_torque_limit_nm(opt.base_controller));
  res.tune = opt.tune;
  res.bandwidth_rad_s = opt.bandwidth_rad_s;
  res.pd_fc_shape = opt.pd_fc_shape;
  res.required_pass_fraction = opt.required_pass_fraction;
  log << "family: seed " << opt.seed << ", " << res.family.plants.size() << " plants (" << res.family.refused.size()
      << " draws refused), tune " << to_string(opt.tune) << '\n';
  for (const RefusedDraw& r : res.family.refused) log << "  draw " << r.draw << " refused: " << r.reason << '\n';

  res.plants.resize(res.family.plants.size());
  for (std::size_t i = 0; i < res.plants.size(); ++i) {
    PlantOutcome& p = res.plants[i];
    p.index = res.family.plants[i].index;
    p.draw = res.family.plants[i].draw;
    if (opt.tune == FamilyTune::truth) {
      p.controller = controller_for_truth(opt.base_controller, p.draw.plant, opt.tau_max_over_c);
    }
  }
  if (opt.tune == FamilyTune::identified) {
    // One identification per plant, on the worker threads.
    const auto t_id = std::chrono::steady_clock::now();
    std::atomic<std::size_t> next_id{0};
    auto identify = [&] {
      for (std::size_t i = next_id.fetch_add(1); i < res.plants.size(); i = next_id.fetch_add(1)) {
        PlantOutcome& p = res.plants[i];
        try {
          p.controller = opt.identifier(p.index, p.draw.plant, opt.base_controller);
        } catch (const std::exception& e) {
          p.errors.push_back(std::string("identification: ") + e.what());
        }
      }
    };
    std::vector<std::thread> ids;
    const std::size_t n_id = std::min<std::size_t>(opt.threads, res.plants.size());
    ids.reserve(n_id);
    for (std::size_t k = 0; k < n_id; ++k) ids.emplace_back(identify);
    for (auto& th : ids) th.join();
    res.identify_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_id).count();
    log << "family: " << res.plants.size() << " identifications in " << num(res.identify_seconds, 1) << " s\n";
  }
  const auto t0 = std::chrono::steady_clock::now();

  const std::vector<RunSpec> specs = family_runs(opt.bandwidth_rad_s, opt.pd_fc_shape);
  std::vector<Job> jobs;
  for (std::size_t i = 0; i < res.plants.size(); ++i) {
    if (!res.plants[i].errors.empty()) continue;
    for (const RunSpec& s : specs) jobs.push_back(Job{i, s, false, {}, {}});
  }
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex log_mutex;
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= jobs.size()) return;
      Job& job = jobs[i];
      try {
        const RunTrace tr = opt.runner(job.spec, res.plants[job.plant].draw.plant, res.plants[job.plant].controller);
        if (const std::string why = check_trace(tr); !why.empty()) throw std::runtime_error("malformed trace: " + why);
        job.metrics = compute_metrics(job.spec, tr);
        job.ok = true;
      } catch (const std::exception& e) {
        job.error = e.what();
      }
      const std::size_t n = done.fetch_add(1) + 1;
      if (n % specs.size() == 0 || !job.ok) {
        const std::lock_guard<std::mutex> lock(log_mutex);
        log << "  [" << n << "/" << jobs.size() << "] runs done";
        if (!job.ok) log << "; plant " << job.plant << " " << run_name(job.spec) << " FAILED: " << job.error;
        log << '\n';
      }
    }
  };
  const unsigned n_threads =
      static_cast<unsigned>(std::min<std::size_t>(opt.threads, std::max<std::size_t>(1, jobs.size())));
  std::vector<std::thread> pool;
  pool.reserve(n_threads);
  for (unsigned k = 0; k < n_threads; ++k) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.runs = jobs.size();

  for (const Job& j : jobs) {
    PlantOutcome& p = res.plants[j.plant];
    if (j.ok) {
      p.runs.push_back({j.spec, j.metrics});
    } else {
      p.errors.push_back(run_name(j.spec) + ": " + j.error);
    }
  }
  for (PlantOutcome& p : res.plants) {
    judge_plant(p, opt.bandwidth_rad_s);
    if (p.pass) ++res.passed;
  }
  res.pass_fraction =
      res.plants.empty() ? 0.0 : static_cast<double>(res.passed) / static_cast<double>(res.plants.size());
  res.met = !res.plants.empty() && res.pass_fraction >= opt.required_pass_fraction;
  log << "family: " << res.passed << " of " << res.plants.size() << " plants pass ("
      << num(res.pass_fraction * kPercent, 1) << " %, required " << num(opt.required_pass_fraction * kPercent, 1)
      << " %): " << (res.met ? "MET" : "NOT MET") << "; " << res.runs << " runs in " << num(res.seconds, 1) << " s on "
      << n_threads << " thread(s)\n";
  if (!opt.out_dir.empty()) write_family(opt.out_dir, res);
  return res;
}

namespace {

struct Figure {
  const char* name;
  const char* unit;
  double PlantOutcome::*field;
  const char* what;
};

constexpr Figure kFigures[] = {
    {"worst_sse_deg", "deg", &PlantOutcome::worst_sse_deg, "FRS+FC steady-state error, float (bound 0.05)"},
    {"worst_sse_fixed_deg", "deg", &PlantOutcome::worst_sse_fixed_deg, "FRS+FC steady-state error, Q16"},
    {"worst_cross_peak_pct", "%", &PlantOutcome::worst_cross_peak_pct,
     "FRS+FC cross-axis peak of the a-d steps, % of the step (bound 5)"},
    {"worst_q16_tolerance", "", &PlantOutcome::worst_q16_tolerance,
     "FRS+FC |Q16 - float| / max(5 %, 0.02 deg) (bound 1)"},
    {"worst_rms_deg", "deg", &PlantOutcome::worst_rms_deg, "FRS+FC RMS error, float"},
    {"median_rms_ratio", "", &PlantOutcome::median_rms_ratio, "RMS FRS+FC / PD+FC, the plant's median over 16 runs"},
    {"worst_rms_ratio", "", &PlantOutcome::worst_rms_ratio, "RMS FRS+FC / PD+FC, the plant's largest"},
};

nlohmann::ordered_json dist_json(const Distribution& d) {
  nlohmann::ordered_json j;
  j["n"] = d.n;
  const auto v = [](double x) { return std::isnan(x) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(x); };
  j["median"] = v(d.median);
  j["p95"] = v(d.p95);
  j["worst"] = v(d.worst);
  return j;
}

Distribution figure_distribution(const FamilyResult& r, double PlantOutcome::*field) {
  std::vector<double> v;
  v.reserve(r.plants.size());
  for (const PlantOutcome& p : r.plants) v.push_back(p.*field);
  return distribution_of(v);
}

Distribution all_ratios(const FamilyResult& r) {
  std::vector<double> v;
  for (const PlantOutcome& p : r.plants) v.insert(v.end(), p.rms_ratio.begin(), p.rms_ratio.end());
  return distribution_of(v);
}

std::string plant_file_name(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "plant_%02d.toml", index);
  return buf;
}

}  // namespace

nlohmann::ordered_json family_json(const FamilyResult& r) {
  nlohmann::ordered_json j;
  j["seed"] = r.family.seed;
  j["tune"] = std::string(to_string(r.tune));
  j["bandwidth_rad_s"] = r.bandwidth_rad_s;
  j["pd_fc_shape"] = describe(r.pd_fc_shape);
  j["torque_limit_nm"] = r.family.torque_limit_nm;
  j["plants"] = r.plants.size();
  j["passed"] = r.passed;
  j["pass_fraction"] = r.pass_fraction;
  j["required_pass_fraction"] = r.required_pass_fraction;
  j["met"] = r.met;
  j["runs"] = r.runs;
  j["seconds"] = r.seconds;
  j["identify_seconds"] = r.identify_seconds;
  nlohmann::ordered_json dist = nlohmann::ordered_json::object();
  for (const Figure& f : kFigures) dist[f.name] = dist_json(figure_distribution(r, f.field));
  dist["rms_ratio_all_runs"] = dist_json(all_ratios(r));
  j["distribution"] = dist;
  nlohmann::ordered_json refused = nlohmann::ordered_json::array();
  for (const RefusedDraw& d : r.family.refused) refused.push_back({{"draw", d.draw}, {"reason", d.reason}});
  j["refused_draws"] = refused;
  nlohmann::ordered_json plants = nlohmann::ordered_json::array();
  for (const PlantOutcome& p : r.plants) {
    nlohmann::ordered_json pj;
    pj["index"] = p.index;
    pj["draw"] = p.draw.draw;
    pj["file"] = "plants/" + plant_file_name(p.index);
    pj["pass"] = p.pass;
    pj["failures"] = p.failures;
    nlohmann::ordered_json factors;
    for (int m = 0; m < 3; ++m) {
      factors.push_back({{"motor", m + 1},
                         {"inertia", p.draw.inertia_factor[m]},
                         {"b", p.draw.b_factor[m]},
                         {"c", p.draw.c_factor[m]},
                         {"stiction_ratio", p.draw.stiction_ratio[m]},
                         {"breakaway_nm", p.draw.breakaway_nm[m]}});
    }
    pj["factors"] = factors;
    pj["torque_noise_std_nm"] = p.draw.plant.sensors.torque_noise_std;
    for (const Figure& f : kFigures) {
      const double v = p.*(f.field);
      pj[f.name] = std::isnan(v) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(v);
    }
    pj["rms_ratio"] = p.rms_ratio;
    nlohmann::ordered_json req = nlohmann::ordered_json::array();
    for (const Finding& f : p.requirements) {
      req.push_back({{"id", f.id}, {"evaluated", f.evaluated}, {"met", f.reproduced}});
    }
    pj["requirements"] = req;
    plants.push_back(pj);
  }
  j["plant_results"] = plants;
  return j;
}

std::string family_markdown(const FamilyResult& r) {
  std::string s;
  s += "# A family of fingers (issue 9)\n\n";
  s += "Seed " + std::to_string(r.family.seed) + ", " + std::to_string(r.plants.size()) + " plants (" +
       std::to_string(r.family.refused.size()) + " draws refused), controller tuned to the " +
       std::string(r.tune == FamilyTune::truth ? "plants' true values (`--tune truth`)" : "identified values") +
       ", bandwidth " + num(r.bandwidth_rad_s, 0) + " rad/s, fair PD+FC compensator: " + describe(r.pd_fc_shape) +
       ". Ranges and the breakaway rule: `host_tools/experiment/plant_family.hpp`; what a plant must meet: "
       "`host_tools/experiment/family.hpp`. " +
       std::to_string(r.runs) + " runs in " + num(r.seconds, 1) + " s" +
       (r.tune == FamilyTune::identified ? ", after " + num(r.identify_seconds, 1) + " s of identification" : "") +
       ".\n\n";
  s += "**Acceptance: " + std::string(r.met ? "MET" : "NOT MET") + "**: " + std::to_string(r.passed) + " of " +
       std::to_string(r.plants.size()) + " plants (" + num(r.pass_fraction * kPercent, 1) +
       " %) meet R1 (FRS+FC steady-state error <= 0.05 deg, 8 directions x 2 references), R2 (a-d step "
       "cross-axis peak <= 5 % of the step) and R4 (Q16 within max(5 %, 0.02 deg) of float); required " +
       num(r.required_pass_fraction * kPercent, 1) + " %.\n\n";
  s += "## Distribution over the plants\n\n| figure | median | 95th percentile | worst | what "
       "|\n|---|---|---|---|---|\n";
  for (const Figure& f : kFigures) {
    const Distribution d = figure_distribution(r, f.field);
    s += std::string("| ") + f.name + " | " + num(d.median, 4) + " | " + num(d.p95, 4) + " | " + num(d.worst, 4) +
         " | " + f.what + " |\n";
  }
  const Distribution all = all_ratios(r);
  s += "| rms_ratio_all_runs | " + num(all.median, 4) + " | " + num(all.p95, 4) + " | " + num(all.worst, 4) +
       " | RMS FRS+FC / PD+FC over every run of every plant (" + std::to_string(all.n) + " runs; not gated) |\n\n";
  s += "## Plants\n\n| plant | draw | pass | worst sse (deg) | worst cross (%) | Q16 tol. | median RMS ratio | "
       "inertia f (m1 m2 m3) | c f | breakaway (N m) |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const PlantOutcome& p : r.plants) {
    s += "| " + std::to_string(p.index) + " | " + std::to_string(p.draw.draw) + " | " + (p.pass ? "yes" : "**no**") +
         " | " + num(p.worst_sse_deg, 4) + " | " + num(p.worst_cross_peak_pct, 2) + " | " +
         num(p.worst_q16_tolerance, 2) + " | " + num(p.median_rms_ratio, 3) + " | ";
    for (int m = 0; m < 3; ++m) s += num(p.draw.inertia_factor[m], 2) + (m < 2 ? " " : " | ");
    for (int m = 0; m < 3; ++m) s += num(p.draw.c_factor[m], 2) + (m < 2 ? " " : " | ");
    for (int m = 0; m < 3; ++m) s += num(p.draw.breakaway_nm[m], 3) + (m < 2 ? " " : " |\n");
  }
  s += "\n## Plants that fail, and why\n\n";
  bool any = false;
  for (const PlantOutcome& p : r.plants) {
    if (p.pass) continue;
    any = true;
    s += "- plant " + std::to_string(p.index) + " (`plants/" + plant_file_name(p.index) + "`):";
    constexpr std::size_t kMaxReasons = 8;
    for (std::size_t i = 0; i < p.failures.size() && i < kMaxReasons; ++i) s += (i ? "; " : " ") + p.failures[i];
    if (p.failures.size() > kMaxReasons) s += "; " + std::to_string(p.failures.size() - kMaxReasons) + " more";
    s += "\n";
  }
  if (!any) s += "None.\n";
  s += "\n## Refused draws\n\n";
  if (r.family.refused.empty()) s += "None.\n";
  for (const RefusedDraw& d : r.family.refused) s += "- draw " + std::to_string(d.draw) + ": " + d.reason + "\n";
  return s;
}

void write_family(const std::filesystem::path& dir, const FamilyResult& r) {
  std::filesystem::create_directories(dir / "plants");
  const auto write = [](const std::filesystem::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + p.string());
  };
  write(dir / "results.json", family_json(r).dump(2) + "\n");
  write(dir / "report.md", family_markdown(r));
  for (const PlantOutcome& p : r.plants) {
    sim::write_param_file(dir / "plants" / plant_file_name(p.index), p.draw.plant,
                          "phalanx family of fingers: seed " + std::to_string(r.family.seed) + ", draw " +
                              std::to_string(p.draw.draw) + " (host_tools/experiment/plant_family.hpp)");
  }
}

}  // namespace phalanx::experiment
