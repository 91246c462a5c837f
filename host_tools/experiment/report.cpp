#include "host_tools/experiment/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "host_tools/experiment/number_text.hpp"

namespace phalanx::experiment {
namespace fs = std::filesystem;
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

nlohmann::ordered_json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

std::string num(double v, int digits) { return fixed_text(v, digits, "–"); }

std::string direction_title(Direction d) {
  switch (d) {
    case Direction::a:
      return "a: flexion";
    case Direction::b:
      return "b: extension";
    case Direction::c:
      return "c: abduction";
    case Direction::d:
      return "d: adduction";
    case Direction::e:
      return "e: motor 2 forwards (q3 fixed)";
    case Direction::f:
      return "f: motor 2 backwards (q3 fixed)";
    case Direction::g:
      return "g: motor 3 forwards (q2 fixed)";
    case Direction::h:
      return "h: motor 3 backwards (q2 fixed)";
  }
  return "?";
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open " + p.string() + " for writing");
  f << text;
  f.close();
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

std::string escape_md(const std::string& s) {
  std::string out;
  for (const char ch : s) {
    if (ch == '|')
      out += "\\|";
    else if (ch == '\n')
      out += ' ';
    else
      out += ch;
  }
  return out;
}

std::string verdict(const Finding& f) {
  if (!f.evaluated) return "NOT EVALUATED";
  return f.reproduced ? "REPRODUCED" : "NOT REPRODUCED";
}

std::string requirement_verdict(const Finding& f) {
  if (!f.evaluated) return "NOT EVALUATED";
  return f.reproduced ? "MET" : "NOT MET";
}

void metrics_table(std::ostringstream& md, const std::vector<const RunResult*>& rows, bool with_bandwidth) {
  md << "| direction | controller |" << (with_bandwidth ? " bandwidth (rad/s) |" : "")
     << " rise (s) | overshoot (%) | steady-state (deg) | RMS error (deg) | cross peak (deg) | cross RMS (deg) | "
        "saturated |\n|---|---|"
     << (with_bandwidth ? "---|" : "") << "---|---|---|---|---|---|---|\n";
  for (const RunResult* r : rows) {
    const RunMetrics& m = r->metrics;
    md << "| " << to_string(r->spec.direction) << " | " << to_string(r->spec.controller) << " | ";
    if (with_bandwidth) md << num(r->spec.bandwidth_rad_s, 0) << " | ";
    md << num(m.rise_time_s, 3) << " | " << num(m.overshoot_pct, 2) << " | " << num(m.steady_state_error_deg, 4)
       << " | " << num(m.rms_error_deg, 3) << " | " << num(m.cross_axis_peak_deg, 3) << " | "
       << num(m.cross_axis_rms_deg, 3) << " | " << (m.saturated ? "yes" : "no") << " |\n";
  }
  md << '\n';
}

std::vector<const RunResult*> select(const std::vector<RunResult>& runs, Reference ref, Scalar s) {
  std::vector<const RunResult*> out;
  for (const Direction d : kAllDirections) {
    for (const Controller c : kAllControllers) {
      for (const auto& r : runs) {
        if (r.spec.reference == ref && r.spec.scalar == s && r.spec.direction == d && r.spec.controller == c &&
            r.spec.scenario == Scenario::tracking) {
          out.push_back(&r);
        }
      }
    }
  }
  return out;
}

std::vector<Direction> directions_of(const std::vector<RunResult>& runs) {
  std::vector<Direction> out;
  for (const Direction d : kAllDirections) {
    if (std::any_of(runs.begin(), runs.end(), [&](const RunResult& r) { return r.spec.direction == d; })) {
      out.push_back(d);
    }
  }
  return out;
}

std::vector<Controller> controllers_of(const std::vector<RunResult>& runs) {
  std::vector<Controller> out;
  for (const Controller c : kAllControllers) {
    if (std::any_of(runs.begin(), runs.end(), [&](const RunResult& r) { return r.spec.controller == c; })) {
      out.push_back(c);
    }
  }
  return out;
}

fs::path plot_dir(const fs::path& dir) { return dir / "plots"; }

}  // namespace

nlohmann::ordered_json to_json(const RunResult& r) {
  const RunMetrics& m = r.metrics;
  nlohmann::ordered_json j;
  j["controller"] = std::string(to_string(r.spec.controller));
  j["direction"] = std::string(to_string(r.spec.direction));
  j["reference"] = std::string(to_string(r.spec.reference));
  j["scalar"] = std::string(to_string(r.spec.scalar));
  j["bandwidth_rad_s"] = r.spec.bandwidth_rad_s;
  j["amplitude_deg"] = r.spec.amplitude_deg;
  j["rise_time_s"] = number_or_null(m.rise_time_s);
  j["overshoot_pct"] = number_or_null(m.overshoot_pct);
  j["steady_state_error_deg"] = number_or_null(m.steady_state_error_deg);
  j["rms_error_deg"] = number_or_null(m.rms_error_deg);
  j["cross_axis_peak_deg"] = number_or_null(m.cross_axis_peak_deg);
  j["cross_axis_rms_deg"] = number_or_null(m.cross_axis_rms_deg);
  j["saturated"] = m.saturated;
  j["along_axis_steady_state_error_deg"] = number_or_null(m.along_axis_steady_state_error_deg);
  j["along_axis_rms_error_deg"] = number_or_null(m.along_axis_rms_error_deg);
  return j;
}

namespace {

const char* kind_name(SubCheck::Kind k) {
  switch (k) {
    case SubCheck::Kind::check:
      return "check";
    case SubCheck::Kind::missing:
      return "missing";
    case SubCheck::Kind::note:
      return "note";
  }
  return "?";
}

nlohmann::ordered_json checks_json(const Finding& f) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const SubCheck& c : f.checks) {
    nlohmann::ordered_json k;
    k["kind"] = kind_name(c.kind);
    if (c.kind == SubCheck::Kind::check) k["holds"] = c.holds;
    k["text"] = c.text;
    nlohmann::ordered_json n = nlohmann::ordered_json::object();
    for (const CheckNumber& x : c.numbers) n[x.name] = number_or_null(x.value);
    k["numbers"] = n;
    a.push_back(k);
  }
  return a;
}

}  // namespace

nlohmann::ordered_json to_json(const Finding& f) {
  return {{"id", f.id},
          {"statement", f.statement},
          {"evaluated", f.evaluated},
          {"reproduced", f.reproduced},
          {"checks", checks_json(f)},
          {"evidence", f.evidence()},
          {"explanation", f.explanation}};
}

nlohmann::ordered_json to_json(const FrictionVsDobResult& r) {
  nlohmann::ordered_json cases = nlohmann::ordered_json::array();
  for (const auto& c : r.cases) {
    nlohmann::ordered_json motors = nlohmann::ordered_json::array();
    for (const auto& m : c.motors) {
      motors.push_back({{"motor", m.motor},
                        {"friction_peak_nm", number_or_null(m.friction_peak_nm)},
                        {"friction_rms_nm", number_or_null(m.friction_rms_nm)},
                        {"dob_peak_nm", number_or_null(m.dob_peak_nm)},
                        {"dob_rms_nm", number_or_null(m.dob_rms_nm)},
                        {"speed_peak_rad_s", number_or_null(m.speed_peak_rad_s)},
                        {"speed_rms_rad_s", number_or_null(m.speed_rms_rad_s)}});
    }
    cases.push_back({{"case", std::string(to_string(c.which))},
                     {"controller", std::string(to_string(c.spec.controller))},
                     {"direction", std::string(to_string(c.spec.direction))},
                     {"reference", std::string(to_string(c.spec.reference))},
                     {"scenario", std::string(to_string(c.spec.scenario))},
                     {"scalar", std::string(to_string(c.spec.scalar))},
                     {"bandwidth_rad_s", c.spec.bandwidth_rad_s},
                     {"amplitude_deg", c.spec.amplitude_deg},
                     {"hand_stiffness_nm_per_rad", c.spec.hand_stiffness_nm_per_rad},
                     {"hand_damping_nms_per_rad", c.spec.hand_damping_nms_per_rad},
                     {"hand_amplitude_deg", c.spec.hand_amplitude_deg},
                     {"hand_frequency_hz", c.spec.hand_frequency_hz},
                     {"motion_peak_deg", number_or_null(c.motion_peak_deg)},
                     {"hand_torque_peak_nm", number_or_null(c.hand_torque_peak_nm)},
                     {"hand_torque_rms_nm", number_or_null(c.hand_torque_rms_nm)},
                     {"torque_dob_feedback", c.spec.torque_dob_feedback},
                     {"window", "t >= move_start_s"},
                     {"motors", motors}});
  }
  return {{"cases", cases}};
}

namespace {

nlohmann::ordered_json to_json(const FcShape& s) {
  return {{"v_dead_rad_s", s.v_dead_rad_s},
          {"v_full_rad_s", s.v_full_rad_s},
          {"source", std::string(control::velocity_source_names[static_cast<std::size_t>(s.source)])},
          {"error_window_rad", s.error_window_rad}};
}

nlohmann::ordered_json to_json(const PdFcTuning& t) {
  nlohmann::ordered_json j;
  j["done"] = t.done;
  if (!t.done) return j;
  j["objective"] = "mean RMS error of PD+FC over the runs, float, at the experiment's bandwidth";
  j["base"] = to_json(t.base);
  j["chosen"] = to_json(t.chosen);
  j["chosen_index"] = t.chosen_index;
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  for (const auto& k : t.runs) runs.push_back(run_name(k));
  j["runs"] = runs;
  nlohmann::ordered_json cands = nlohmann::ordered_json::array();
  for (const auto& c : t.candidates) {
    nlohmann::ordered_json k = to_json(c.shape);
    k["ok"] = c.ok;
    if (c.ok) {
      k["mean_rms_deg"] = number_or_null(c.mean_rms_deg);
      k["worst_rms_deg"] = number_or_null(c.worst_rms_deg);
      k["rms_deg"] = c.rms_deg;
    } else {
      k["error"] = c.error;
    }
    cands.push_back(k);
  }
  j["candidates"] = cands;
  return j;
}

void tuning_section(std::ostream& md, const ExperimentResult& r) {
  const PdFcTuning& t = r.pd_fc_tuning;
  md << "## The PD+FC baseline (compensator search)\n\n";
  if (!t.done) {
    md << "No search ran: PD+FC used "
       << (r.pd_fc_shape ? describe(*r.pd_fc_shape) : std::string("the base set's compensator shape")) << ".\n\n";
    return;
  }
  const PdFcCandidate& best = t.candidates[t.chosen_index];
  const PdFcCandidate& base = t.candidates[t.base_index];
  md << "PD's gains stay on the bandwidth rule; its friction compensator's shape (dead band, ramp, velocity "
        "source, error window) is chosen by a grid search (`host_tools/experiment/pd_fc_tuning.hpp`) minimising "
        "PD+FC's mean RMS error over "
     << t.runs.size() << " runs (every direction and reference, float, " << num(r.bandwidth_rad_s, 0) << " rad/s). "
     << t.candidates.size() << " candidates. Chosen: **" << describe(t.chosen) << "**, mean RMS "
     << num(best.mean_rms_deg, 4) << " deg (worst run " << num(best.worst_rms_deg, 4) << " deg); the base set's "
     << describe(t.base) << ": mean " << num(base.mean_rms_deg, 4) << " deg. Every PD+FC run of this report "
     << "(main and sweep) uses the chosen shape; FRS+FC keeps the base set's (its error window is there for the "
     << "integral action). The sweep's PD+FC uses the shape chosen at " << num(r.bandwidth_rad_s, 0) << " rad/s.\n\n";
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < t.candidates.size(); ++i) {
    if (t.candidates[i].ok) order.push_back(i);
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return t.candidates[a].mean_rms_deg < t.candidates[b].mean_rms_deg ||
           (t.candidates[a].mean_rms_deg == t.candidates[b].mean_rms_deg && a < b);
  });
  constexpr std::size_t kShown = 8;  // the best few; all of them are in results.json
  md << "| rank | candidate | mean RMS (deg) | worst RMS (deg) |\n|---|---|---|---|\n";
  for (std::size_t k = 0; k < order.size() && k < kShown; ++k) {
    const PdFcCandidate& c = t.candidates[order[k]];
    md << "| " << k + 1 << " | " << describe(c.shape) << (order[k] == t.base_index ? " (base)" : "") << " | "
       << num(c.mean_rms_deg, 4) << " | " << num(c.worst_rms_deg, 4) << " |\n";
  }
  std::size_t failed = 0;
  for (const auto& c : t.candidates) failed += c.ok ? 0U : 1U;
  md << "\n"
     << failed << " candidate(s) failed to run. All candidates with per-run RMS: `results.json`, key "
     << "`pd_fc_tuning`.\n\n";
}

}  // namespace

nlohmann::ordered_json results_json(const ExperimentResult& r) {
  nlohmann::ordered_json j;
  j["plant"] = nlohmann::ordered_json(r.plant);  // keys as the plant writes them (sorted)
  j["plant_source"] = r.plant_source;
  j["runs"] = nlohmann::ordered_json::array();
  for (const auto& k : r.runs) j["runs"].push_back(to_json(k));
  j["sweep"] = nlohmann::ordered_json::array();
  for (const auto& k : r.sweep) j["sweep"].push_back(to_json(k));
  j["friction_vs_dob"] = to_json(r.friction_vs_dob);
  j["findings"] = nlohmann::ordered_json::array();
  for (const auto& f : r.findings) j["findings"].push_back(to_json(f));
  j["requirements"] = nlohmann::ordered_json::array();
  for (const auto& f : r.requirements) j["requirements"].push_back(to_json(f));
  j["sweep_findings"] = nlohmann::ordered_json::array();
  for (const auto& row : r.sweep_findings) {
    nlohmann::ordered_json cells = nlohmann::ordered_json::array();
    for (const auto& c : row.cells) {
      cells.push_back({{"bandwidth_rad_s", c.bandwidth_rad_s},
                       {"evaluated", c.finding.evaluated},
                       {"reproduced", c.finding.reproduced},
                       {"checks", checks_json(c.finding)},
                       {"evidence", c.finding.evidence()}});
    }
    j["sweep_findings"].push_back(
        {{"id", row.id}, {"direction", std::string(to_string(row.direction))}, {"cells", cells}});
  }
  j["sweep_analysis"] = r.sweep_analysis;
  j["pd_fc_tuning"] = to_json(r.pd_fc_tuning);
  if (r.admittance) j["admittance"] = to_json(*r.admittance);
  j["failures"] = r.failures;
  return j;
}

std::string report_markdown(const ExperimentResult& r, bool with_plots) {
  std::ostringstream md;
  md << "# Controller experiment (SPEC §5) on the simulated thumb\n\n"
     << "Plant: " << r.plant_source << " (all parameters in `results.json`, key `plant`). "
     << "Default bandwidth " << num(r.bandwidth_rad_s, 0) << " rad/s for PD and FRS alike. " << r.runs.size()
     << " runs, " << r.sweep.size() << " sweep runs, " << r.friction_vs_dob.cases.size()
     << " friction-vs-DOB cases.\n\n";
  if (!r.failures.empty()) {
    md << "## Failed runs\n\n";
    for (const auto& f : r.failures) md << "- " << escape_md(f) << '\n';
    md << '\n';
  }

  md << "## Findings (SPEC §5)\n\n| id | thesis says | result | evidence |\n|---|---|---|---|\n";
  for (const auto& f : r.findings) {
    md << "| " << f.id << " | " << escape_md(f.statement) << " | **" << verdict(f) << "** | " << escape_md(f.evidence())
       << " |\n";
  }
  md << "\n### Why (explanations, computed from the numbers)\n\n";
  for (const auto& f : r.findings) {
    if (!f.explanation.empty())
      md << "- **" << f.id << " (" << verdict(f) << ")**: " << escape_md(f.explanation) << '\n';
  }
  if (!r.sweep_findings.empty()) {
    std::vector<double> bws;
    for (const auto& c : r.sweep_findings.front().cells) bws.push_back(c.bandwidth_rad_s);
    md << "\n### Finding x bandwidth (sweep: step, float, one direction per row)\n\n| finding | direction |";
    for (const double bw : bws) md << ' ' << num(bw, 0) << " rad/s |";
    md << "\n|---|---|";
    for (std::size_t i = 0; i < bws.size(); ++i) md << "---|";
    md << '\n';
    for (const auto& row : r.sweep_findings) {
      md << "| " << row.id << " | " << to_string(row.direction) << " |";
      for (const auto& c : row.cells) {
        const int yes = c.finding.holding();
        const int all = c.finding.judged();
        md << ' ' << (!c.finding.evaluated ? "n/a" : (c.finding.reproduced ? "**yes**" : "no")) << " (" << yes << "/"
           << all << ") |";
      }
      md << '\n';
    }
    md << "\n(k/n: sub-checks that hold; the same thresholds as above, on the sweep's runs. F1-F3 on direction c "
          "read \"abduction\" for \"flexion\", as the thesis does for Fig 5.19c/d. F4-F6 and P1-P4 need runs the "
          "sweep does not have (directions e-h, blended, the §5.2 cases) and are judged at the default bandwidth "
          "only.)\n";
  }
  md << "\nF1-F5 use the step runs in float at the default bandwidth; F6 repeats F1-F5 on the blended runs. "
        "Thresholds: see `host_tools/experiment/findings.hpp` (each is quoted in the evidence).\n\n";

  tuning_section(md, r);

  md << "## Issue requirements\n\n| id | requirement | result | evidence |\n|---|---|---|---|\n";
  for (const auto& f : r.requirements) {
    md << "| " << f.id << " | " << escape_md(f.statement) << " | **" << requirement_verdict(f) << "** | "
       << escape_md(f.evidence()) << " |\n";
  }
  md << '\n';

  for (const Scalar s : kAllScalars) {
    for (const Reference ref : kAllReferences) {
      const auto rows = select(r.runs, ref, s);
      if (rows.empty()) continue;
      md << "## " << (ref == Reference::step ? "Step" : "Blended") << " reference, " << to_string(s) << ", "
         << num(r.bandwidth_rad_s, 0) << " rad/s\n\n";
      metrics_table(md, rows, false);
    }
  }

  if (!r.sweep.empty()) {
    md << "## Bandwidth sweep (step, float)\n\n";
    std::vector<const RunResult*> rows;
    std::vector<double> bws;
    for (const auto& k : r.sweep) {
      if (std::find(bws.begin(), bws.end(), k.spec.bandwidth_rad_s) == bws.end()) bws.push_back(k.spec.bandwidth_rad_s);
    }
    std::sort(bws.begin(), bws.end());
    for (const Direction d : directions_of(r.sweep)) {
      for (const double bw : bws) {
        for (const Controller c : kAllControllers) {
          for (const auto& k : r.sweep) {
            if (k.spec.direction == d && k.spec.controller == c && k.spec.bandwidth_rad_s == bw) rows.push_back(&k);
          }
        }
      }
    }
    metrics_table(md, rows, true);
    if (!r.sweep_analysis.empty()) {
      md << "Where each controller wins, by how much, and why (stiffness against stiction):\n\n";
      for (const auto& line : r.sweep_analysis) md << "- " << escape_md(line) << '\n';
      md << '\n';
    }
    md << "Where each controller wins (lowest value per bandwidth and direction):\n\n"
       << "| direction | bandwidth (rad/s) | lowest RMS error | lowest cross peak | lowest steady-state |\n"
       << "|---|---|---|---|---|\n";
    for (const Direction d : directions_of(r.sweep)) {
      for (const double bw : bws) {
        const RunResult* best_rms = nullptr;
        const RunResult* best_cross = nullptr;
        const RunResult* best_sse = nullptr;
        for (const auto& k : r.sweep) {
          if (k.spec.direction != d || k.spec.bandwidth_rad_s != bw) continue;
          if (best_rms == nullptr || k.metrics.rms_error_deg < best_rms->metrics.rms_error_deg) best_rms = &k;
          if (best_cross == nullptr || k.metrics.cross_axis_peak_deg < best_cross->metrics.cross_axis_peak_deg)
            best_cross = &k;
          if (best_sse == nullptr || k.metrics.steady_state_error_deg < best_sse->metrics.steady_state_error_deg)
            best_sse = &k;
        }
        if (best_rms == nullptr) continue;
        md << "| " << to_string(d) << " | " << num(bw, 0) << " | " << to_string(best_rms->spec.controller) << " ("
           << num(best_rms->metrics.rms_error_deg, 3) << ") | " << to_string(best_cross->spec.controller) << " ("
           << num(best_cross->metrics.cross_axis_peak_deg, 3) << ") | " << to_string(best_sse->spec.controller) << " ("
           << num(best_sse->metrics.steady_state_error_deg, 4) << ") |\n";
      }
    }
    md << '\n';
  }

  if (!r.friction_vs_dob.cases.empty()) {
    md << "## Friction module vs torque-level DOB (SPEC §5.2)\n\n"
       << "Magnitudes over t >= move start; the torque DOB is observed in the loop (not fed back unless stated).\n\n"
       << "| case | controller | reference | motor | friction peak (N m) | friction RMS (N m) | DOB peak (N m) | DOB "
          "RMS (N m) | DOB/friction RMS |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& c : r.friction_vs_dob.cases) {
      for (const auto& m : c.motors) {
        const double ratio = m.friction_rms_nm > 0 ? m.dob_rms_nm / m.friction_rms_nm : std::nan("");
        md << "| " << to_string(c.which) << " | " << to_string(c.spec.controller) << " | "
           << (c.spec.scenario == Scenario::external_torque
                   ? std::string("hand ") + num(c.spec.hand_amplitude_deg, 1) + " deg, " +
                         num(c.spec.hand_frequency_hz, 2) + " Hz, k " + num(c.spec.hand_stiffness_nm_per_rad, 0) +
                         " N m/rad"
                   : std::string(to_string(c.spec.reference)) + " " + num(c.spec.amplitude_deg, 0) + " deg")
           << (c.spec.torque_dob_feedback ? " (DOB fed back)" : "") << " | " << m.motor << " | "
           << num(m.friction_peak_nm, 3) << " | " << num(m.friction_rms_nm, 3) << " | " << num(m.dob_peak_nm, 3)
           << " | " << num(m.dob_rms_nm, 3) << " | " << num(ratio, 2) << " |\n";
      }
    }
    md << '\n';
  }

  if (with_plots) {
    md << "## Plots (Fig 5.19 style, float)\n\n";
    for (const Reference ref : kAllReferences) {
      if (select(r.runs, ref, Scalar::float32).empty()) continue;
      const std::string n(to_string(ref));
      md << "- " << n << ": [along-axis position](plots/along_" << n << ".png), [cross-axis deviation](plots/cross_"
         << n << ".png), [joint-space path](plots/path_" << n << ".png)\n";
    }
    if (!r.friction_vs_dob.cases.empty()) md << "- [friction module vs torque DOB](plots/friction_vs_dob.png)\n";
    md << '\n';
  }

  md << "## Metric definitions\n\n"
     << "With A the amplitude, u the commanded unit vector in the (abd, flex) plane, c = u turned by +90 deg, "
        "p = u.(theta - start) the along-axis progress, x = c.(theta - start) the cross-axis deviation and "
        "e = |theta_ref - theta| the joint-space error norm:\n\n"
     << "- rise time: from p first reaching 10 % of A to p first reaching 90 % of A, searched from the start of "
        "the motion (step time or start of the blended ramp, so the blended rise time includes the ramp), "
        "interpolated between samples; empty if never reached;\n"
     << "- overshoot: max(0, max p - A) / A in %;\n"
     << "- steady-state error: mean of e over the last 0.5 s (the full joint-space error norm);\n"
     << "- RMS error: RMS of e over the whole run;\n"
     << "- cross peak / cross RMS: max |x| and RMS of x over the whole run;\n"
     << "- saturated: any sample with a limited output.\n"
     << "- results.json also carries along_axis_steady_state_error_deg (mean |u.(theta_ref - theta)| over the last "
        "0.5 s) and along_axis_rms_error_deg (RMS of u.(theta_ref - theta)); F3's \"flexion error\" uses the latter.\n";
  if (r.admittance) md << '\n' << admittance_markdown(*r.admittance);
  return md.str();
}

void write_tracking_plot_data(const fs::path& dir, const RunSpec& spec, const RunTrace& tr) {
  const fs::path pd = plot_dir(dir);
  fs::create_directories(pd);
  std::ostringstream out;
  out << "# " << run_name(spec)
      << "\n# t_s ref_along_deg along_deg cross_deg abd_deg flex_deg ref_abd_deg ref_flex_deg\n";
  const Eigen::Vector2d u = direction_unit(spec.direction);
  const Eigen::Vector2d c = cross_unit(spec.direction);
  const std::size_t stride = std::max<std::size_t>(1, tr.t.size() / 2000);
  char line[256];
  for (std::size_t k = 0; k < tr.t.size(); k += stride) {
    const Eigen::Vector2d d = (tr.theta[k] - tr.start) * kRadToDeg;
    const Eigen::Vector2d dr = (tr.theta_ref[k] - tr.start) * kRadToDeg;
    std::snprintf(line, sizeof line, "%.5f %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n", tr.t[k], u.dot(dr), u.dot(d),
                  c.dot(d), d.x(), d.y(), dr.x(), dr.y());
    out << line;
  }
  write_file(pd / (run_name(spec) + ".dat"), out.str());
}

void write_fvd_plot_data(const fs::path& dir, FvdCase which, const RunTrace& tr) {
  const fs::path pd = plot_dir(dir);
  fs::create_directories(pd);
  std::ostringstream out;
  out << "# " << to_string(which) << "\n# t_s friction_m2 friction_m3 dob_m2 dob_m3 (N m)\n";
  const std::size_t stride = std::max<std::size_t>(1, tr.t.size() / 2000);
  const std::size_t n = std::min({tr.t.size(), tr.tau_friction.size(), tr.tau_dob.size()});
  char line[160];
  for (std::size_t k = 0; k < n; k += stride) {
    std::snprintf(line, sizeof line, "%.5f %.6f %.6f %.6f %.6f\n", tr.t[k], tr.tau_friction[k](1),
                  tr.tau_friction[k](2), tr.tau_dob[k](1), tr.tau_dob[k](2));
    out << line;
  }
  write_file(pd / ("fvd_" + std::string(to_string(which)) + ".dat"), out.str());
}

std::string write_plots(const fs::path& dir, const ExperimentResult& r, bool run_gnuplot) {
  const fs::path pd = plot_dir(dir);
  fs::create_directories(pd);
  std::ostringstream gp;
  gp << "# Fig 5.19-style plots of the controller experiment. Run from this folder: gnuplot plots.gp\n"
     << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) { set terminal pngcairo size 1800,900 font ',9' } "
        "else { set terminal png size 1800,900 }\n"
     << "set termoption noenhanced\nset grid\n"
        "# legend outside the plot area: inside, it hid curves that end in the corner it sat in\n"
        "set key outside right top vertical samplen 2\n";
  const auto directions = directions_of(r.runs);
  const auto controllers = controllers_of(r.runs);
  const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"};
  int images = 0;
  for (const Reference ref : kAllReferences) {
    if (select(r.runs, ref, Scalar::float32).empty()) continue;
    const std::string rn(to_string(ref));
    struct Kind {
      const char* file;
      const char* title;
      const char* ylabel;
      int column;
    };
    const Kind kinds[] = {{"along", "along-axis position", "along-axis (deg)", 3},
                          {"cross", "cross-axis deviation (e.g. abduction during flexion)", "cross-axis (deg)", 4},
                          {"path", "joint-space path", "flex (deg)", 0}};
    for (const Kind& k : kinds) {
      gp << "set output '" << k.file << '_' << rn << ".png'\n"
         << "set multiplot layout 2,4 title '" << rn << " reference, " << k.title << ", float, "
         << num(r.bandwidth_rad_s, 0) << " rad/s'\n";
      for (const Direction d : directions) {
        gp << "set title '" << direction_title(d) << "'\n";
        if (k.column == 0) {
          gp << "set xlabel 'abd (deg)'\nset ylabel '" << k.ylabel << "'\nset size ratio -1\n";
        } else {
          gp << "set xlabel 't (s)'\nset ylabel '" << k.ylabel << "'\nset size noratio\n";
        }
        std::vector<std::string> items;
        for (std::size_t ci = 0; ci < controllers.size(); ++ci) {
          const RunResult* rr = find_run(r.runs, controllers[ci], d, ref, Scalar::float32, r.bandwidth_rad_s);
          if (rr == nullptr) continue;
          const std::string file = run_name(rr->spec) + ".dat";
          if (items.empty()) {
            if (k.column == 3) items.push_back("'" + file + "' u 1:2 w l lc rgb 'black' dt 2 t 'reference'");
            if (k.column == 0) items.push_back("'" + file + "' u 7:8 w l lc rgb 'black' dt 2 t 'reference'");
          }
          const std::string using_ = k.column == 0 ? "5:6" : "1:" + std::to_string(k.column);
          std::string item = "'" + file + "' u " + using_ + " w l lw 1.5 lc rgb '";
          item += colours[ci % 4];
          item += "' t '";
          item += to_string(controllers[ci]);
          item += "'";
          items.push_back(std::move(item));
        }
        if (items.empty()) continue;
        gp << "plot ";
        for (std::size_t i = 0; i < items.size(); ++i) gp << (i == 0 ? "" : ", \\\n     ") << items[i];
        gp << '\n';
      }
      gp << "unset multiplot\nset size noratio\n";
      ++images;
    }
  }
  if (!r.friction_vs_dob.cases.empty()) {
    gp << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) { set terminal pngcairo size 1200,"
       << 260 * r.friction_vs_dob.cases.size() << " font ',9' } else { set terminal png size 1200,"
       << 260 * r.friction_vs_dob.cases.size() << " }\n"
       << "set termoption noenhanced\n"
       << "set key below horizontal samplen 2\n"
       << "set output 'friction_vs_dob.png'\n"
       << "set multiplot layout " << r.friction_vs_dob.cases.size()
       << ",2 title 'friction module vs torque-level DOB (SPEC 5.2)'\nset xlabel 't (s)'\nset ylabel 'N m'\n";
    for (const auto& c : r.friction_vs_dob.cases) {
      const std::string file = "fvd_" + std::string(to_string(c.which)) + ".dat";
      for (int m = 0; m < 2; ++m) {
        gp << "set title '" << to_string(c.which) << ", motor " << (m + 2) << "'\n"
           << "plot '" << file << "' u 1:" << (2 + m) << " w l lc rgb '#1f77b4' t 'friction module', '" << file
           << "' u 1:" << (4 + m) << " w l lc rgb '#d62728' t 'torque DOB'\n";
      }
    }
    gp << "unset multiplot\n";
    ++images;
  }
  write_file(pd / "plots.gp", gp.str());
  if (!run_gnuplot) return "plot data and script written to " + pd.string() + " (gnuplot not run)";
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    return "gnuplot not found: plot data and script written to " + pd.string() + " (run: cd " + pd.string() +
           " && gnuplot plots.gp)";
  }
  const std::string cmd = "cd '" + pd.string() + "' && gnuplot plots.gp >gnuplot.log 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    return "gnuplot failed (see " + (pd / "gnuplot.log").string() + "); data and script are in " + pd.string();
  }
  return "plots written: " + std::to_string(images) + " PNG images in " + pd.string();
}

void write_report(const fs::path& dir, const ExperimentResult& r, bool plots, std::ostream& log) {
  fs::create_directories(dir);
  write_file(dir / "results.json", results_json(r).dump(2) + "\n");
  write_file(dir / "report.md", report_markdown(r, plots));
  log << "wrote " << (dir / "results.json").string() << " and " << (dir / "report.md").string() << '\n';
  if (plots) log << write_plots(dir, r, true) << '\n';
}

}  // namespace phalanx::experiment
