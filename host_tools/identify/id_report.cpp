#include "host_tools/identify/id_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

namespace phalanx::host::identify {
namespace {

std::string num(double x, const char* f = "%.4g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

const sim::MotorFrictionParams& friction_of(const sim::PlantParams& p, int motor) {
  return motor == 1 ? p.friction.motor1 : (motor == 2 ? p.friction.motor2 : p.friction.motor3);
}

double mean_temperature(const IdentifyOutcome& o, std::size_t k) {
  double t = 0.0;
  for (const auto& rep : o.reps) t += rep[k].temperature_mean;
  return o.reps.empty() ? 0.0 : t / static_cast<double>(o.reps.size());
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + path.string());
}

/// The cosine between the two unit columns of a matrix whose condition number is k.
double cosine_of_two_columns(double k) { return std::isfinite(k) ? (k * k - 1.0) / (k * k + 1.0) : 1.0; }

}  // namespace

Expected expected_of(const sim::PlantParams& p, int motor, double temperature) {
  const sim::MotorFrictionParams& f = friction_of(p, motor);
  const sim::FrictionEffects& e = p.friction.enable;
  const double s = e.thermal ? std::max(0.0, 1.0 + f.alpha * (temperature - p.thermal.reference)) : 1.0;
  Expected x;
  x.b = e.viscous ? f.b * s : 0.0;
  x.c_pos = e.coulomb ? f.c * s : 0.0;
  x.c_neg = x.c_pos * (e.asymmetry ? 1.0 + f.asym : 1.0);
  x.c_mean = 0.5 * (x.c_pos + x.c_neg);
  const sim::InertiaParams& in = p.inertia;
  x.I = motor == 1 ? in.rotor1 + in.link_dist
                   : (motor == 2 ? in.rotor2 : in.rotor3) + 0.25 * (in.link_abd + in.link_flex);
  return x;
}

void choose(IdentifyOutcome& o) {
  o.chosen.clear();
  o.feasible = !o.reps.empty();
  if (o.reps.empty()) return;
  for (std::size_t k = 0; k < o.reps.front().size(); ++k) {
    Chosen c;
    c.motor = o.reps.front()[k].motor;
    c.feasible = true;
    double n = 0.0;
    for (const auto& rep : o.reps) {
      const MotorFit& m = rep[k];
      c.feasible = c.feasible && m.feasible();
      const Fit* t = m.find("thesis");
      const Fit* i = m.find("inertia");
      if (t == nullptr || i == nullptr) continue;
      c.b += t->b;
      c.c += t->c;
      c.c_pos += t->c_pos;
      c.c_neg += t->c_neg;
      c.I += i->I;
      n += 1.0;
    }
    if (n > 0.0) {
      c.b /= n;
      c.c /= n;
      c.c_pos /= n;
      c.c_neg /= n;
      c.I /= n;
    }
    o.feasible = o.feasible && c.feasible;
    o.chosen.push_back(c);
  }
}

double friction_spread(const IdentifyOutcome& o, std::size_t k, double v_max) {
  constexpr int kSteps = 40;  // grid per direction
  double spread = 0.0;
  for (int s = -kSteps; s <= kSteps; ++s) {
    if (s == 0) continue;
    const double v = v_max * static_cast<double>(s) / static_cast<double>(kSteps + 1);
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    for (const auto& rep : o.reps) {
      const Fit* t = rep[k].find("thesis");
      if (t == nullptr) continue;
      lo = std::min(lo, t->friction(v));
      hi = std::max(hi, t->friction(v));
    }
    if (hi >= lo) spread = std::max(spread, hi - lo);
  }
  return spread;
}

firmware::FirmwareParams identified_set(const firmware::FirmwareParams& base, const std::vector<Chosen>& chosen) {
  firmware::FirmwareParams p = base;
  for (const Chosen& c : chosen) {
    auto& f = p.controller.friction[static_cast<std::size_t>(c.motor - 1)];
    f.b = static_cast<float>(c.b);
    f.c = static_cast<float>(c.c);
    const auto I = static_cast<float>(c.I);
    if (c.motor == 1) p.controller.frs_distal.nominal_inertia_1 = I;
    if (c.motor == 2) p.controller.frs_base.nominal_inertia_2 = I;
    if (c.motor == 3) p.controller.frs_base.nominal_inertia_3 = I;
  }
  return p;
}

void write_json(const std::filesystem::path& path, const IdentifyOutcome& o) {
  using nlohmann::json;
  json j;
  j["finger"] = o.finger;
  j["node"] = o.node;
  j["source"] = o.source;
  j["feasible"] = o.feasible;
  j["forced"] = o.forced;
  j["flash_requested"] = o.flash_requested;
  j["flashed"] = o.flashed;
  j["flash"] = o.flash_summary;
  j["fit_ms"] = o.fit_ms;
  j["repetitions"] = o.reps.size();
  j["workspace"] = o.guided ? "guided" : "automatic";
  json fits = json::array();
  json temps = json::array();
  for (std::size_t i = 0; i < o.reps.size(); ++i) {
    for (std::size_t k = 0; k < o.reps[i].size(); ++k) {
      const MotorFit& m = o.reps[i][k];
      json t{{"repetition", i + 1},      {"motor", m.motor},           {"start", m.temperature_start},
             {"end", m.temperature_end}, {"mean", m.temperature_mean}, {"problems", m.problems}};
      if (i < o.durations_s.size() && k < o.durations_s[i].size()) t["sequence_s"] = o.durations_s[i][k];
      temps.push_back(t);
      for (const Fit& f : m.fits) {
        json e{{"repetition", i + 1},
               {"motor", m.motor},
               {"routine", f.routine},
               {"b", f.b},
               {"c", f.c},
               {"I", f.I},
               {"condition", std::isfinite(f.condition) ? json(f.condition) : json(nullptr)},
               {"condition_scaled", std::isfinite(f.condition_scaled) ? json(f.condition_scaled) : json(nullptr)},
               {"sse", f.sse},
               {"sse_ls", f.sse_ls},
               {"rows", f.rows},
               {"feasible", f.feasible},
               {"reasons", f.reasons},
               {"temperature", m.temperature_mean}};
        if (f.routine == "thesis") {
          e["c_pos"] = f.c_pos;
          e["c_neg"] = f.c_neg;
        }
        fits.push_back(e);
      }
    }
  }
  j["fits"] = fits;
  j["temperatures"] = temps;
  json chosen = json::array();
  for (std::size_t k = 0; k < o.chosen.size(); ++k) {
    const Chosen& c = o.chosen[k];
    json e{{"motor", c.motor},
           {"b", c.b},
           {"c", c.c},
           {"c_pos", c.c_pos},
           {"c_neg", c.c_neg},
           {"I", c.I},
           {"feasible", c.feasible},
           {"friction_spread_2rad_s", friction_spread(o, k)}};
    if (o.truth) {
      const Expected x = expected_of(o.truth->params, c.motor, mean_temperature(o, k));
      e["true"] = {{"b", x.b}, {"c_pos", x.c_pos}, {"c_neg", x.c_neg}, {"c_mean", x.c_mean}, {"I", x.I}};
      e["error_percent"] = {{"b", 100.0 * (c.b - x.b) / x.b},
                            {"c", 100.0 * (c.c - x.c_mean) / x.c_mean},
                            {"c_pos", 100.0 * (c.c_pos - x.c_pos) / x.c_pos},
                            {"c_neg", 100.0 * (c.c_neg - x.c_neg) / x.c_neg},
                            {"I", 100.0 * (c.I - x.I) / x.I}};
    }
    chosen.push_back(e);
  }
  j["identified"] = chosen;
  if (o.truth) j["plant"] = o.truth->name;
  j["notes"] = o.notes;
  write_text(path, j.dump(2) + "\n");
}

void write_markdown(const std::filesystem::path& path, const IdentifyOutcome& o) {
  std::ostringstream md;
  md << "# Friction identification: " << o.finger << " (node " << o.node << ")\n\n";
  md << "Source: " << o.source << ". Repetitions: " << o.reps.size()
     << ". Workspace: " << (o.guided ? "guided (a person moved each motor to its ends)" : "automatic (stall search)")
     << ". Host fit time: " << num(o.fit_ms, "%.2f") << " ms.\n\n";
  md << "Verdict: **" << (o.feasible ? "feasible" : "NOT feasible") << "**";
  if (o.forced) md << " — written with --force";
  md << ". Flash: " << (o.flash_requested ? (o.flashed ? "written, verified, stored" : "not written") : "not asked");
  if (!o.flash_summary.empty()) md << " (" << o.flash_summary << ")";
  md << ".\n\n";
  md << "## Identified values (written to the parameter set)\n\n";
  md << "Mean over the repetitions: thesis routine b, c (symmetric); inertia segment I.\n\n";
  if (o.truth) {
    md << "Plant: " << o.truth->name << ", true values at the mean logged temperature.\n\n";
    md << "| motor | T (degC) | b | b true | err | c | c true (mean of +/-) | err | I | I true | err | spread |v|<2 (N "
          "m) |\n";
    md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  } else {
    md << "| motor | T (degC) | b | c | I | spread |v|<2 (N m) |\n|---|---|---|---|---|---|\n";
  }
  for (std::size_t k = 0; k < o.chosen.size(); ++k) {
    const Chosen& c = o.chosen[k];
    const double T = mean_temperature(o, k);
    md << "| " << c.motor << " | " << num(T, "%.2f") << " | " << num(c.b);
    if (o.truth) {
      const Expected x = expected_of(o.truth->params, c.motor, T);
      md << " | " << num(x.b) << " | " << num(100.0 * (c.b - x.b) / x.b, "%+.2f %%") << " | " << num(c.c) << " | "
         << num(x.c_mean) << " | " << num(100.0 * (c.c - x.c_mean) / x.c_mean, "%+.2f %%") << " | " << num(c.I) << " | "
         << num(x.I) << " | " << num(100.0 * (c.I - x.I) / x.I, "%+.2f %%");
    } else {
      md << " | " << num(c.c) << " | " << num(c.I);
    }
    md << " | " << num(friction_spread(o, k), "%.4f") << " |\n";
  }
  md << "\n## Every fit\n\n";
  md << "sse: sum of squared torque errors over the friction runs' samples (N m)^2, the same samples for every "
        "routine.\n\n";
  md << "| rep | motor | routine | b | c | c+ | c- | I | condition | sse | feasible | reasons |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < o.reps.size(); ++i) {
    for (const MotorFit& m : o.reps[i]) {
      for (const Fit& f : m.fits) {
        std::string reasons;
        for (const std::string& r : f.reasons) reasons += (reasons.empty() ? "" : "; ") + r;
        md << "| " << i + 1 << " | " << m.motor << " | " << f.routine << " | " << num(f.b) << " | " << num(f.c) << " | "
           << (f.routine == "thesis" ? num(f.c_pos) : "") << " | " << (f.routine == "thesis" ? num(f.c_neg) : "")
           << " | " << num(f.I) << (f.I_fitted ? "" : " (fixed)") << " | " << num(f.condition) << " | " << num(f.sse)
           << " | " << (f.feasible ? "yes" : "no") << " | " << reasons << " |\n";
      }
    }
  }
  md << "\n## Thesis against Connette\n\n";
  md << "| rep | motor | thesis cond | Connette I-fixed cond | thesis cond, unit columns | Connette I-fixed cond, unit "
        "columns | thesis sse | Connette I-fixed sse | thesis better in both (unit columns) |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  int better = 0;
  int compared = 0;
  double rho_thesis = 0.0;
  double rho_connette = 0.0;
  for (std::size_t i = 0; i < o.reps.size(); ++i) {
    for (const MotorFit& m : o.reps[i]) {
      const Fit* t = m.find("thesis");
      const Fit* c = m.find("connette_i_fixed");
      if (t == nullptr || c == nullptr) continue;
      const bool win = t->condition_scaled < c->condition_scaled && t->sse < c->sse;
      rho_thesis += cosine_of_two_columns(t->condition_scaled);
      rho_connette += cosine_of_two_columns(c->condition_scaled);
      ++compared;
      if (win) ++better;
      md << "| " << i + 1 << " | " << m.motor << " | " << num(t->condition) << " | " << num(c->condition) << " | "
         << num(t->condition_scaled) << " | " << num(c->condition_scaled) << " | " << num(t->sse) << " | "
         << num(c->sse) << " | " << (win ? "yes" : "no") << " |\n";
    }
  }
  md << "\nThesis better in both in " << better << " of " << compared
     << " motor fits. The thesis routine's sse is never above Connette's with the same fixed I: with I fixed it "
        "minimises exactly this sum (Connette's minimises a power balance). The raw condition numbers are of "
        "differently scaled matrices (thesis: columns v and sign v; Connette: (v1^2 + v0^2) ts/2 and (|v1| + |v0|) "
        "ts/2, each run with its own sample spacing ts), so they are not on a common scale; with every column "
        "scaled to unit length (the unit-columns figures) they are, and the verdict uses those.";
  if (compared > 0) {
    md << " With unit columns a two-column matrix has the condition number sqrt((1 + r) / (1 - r)), r the cosine "
          "between its columns: here r = "
       << num(rho_thesis / compared) << " for the thesis (v and sgn v) against " << num(rho_connette / compared)
       << " for Connette (the v^2 and |v| integrals), the mean over the fits. For the thesis v sgn v = |v|, so r is "
          "mean |v| / rms v over the samples: close to 1 unless the velocity levels spread widely (here 4:1). Its "
          "columns are the more collinear on this sequence; its advantage is the sse.";
  }
  md << "\n";
  md << "\n## Temperatures and sequence times\n\n| rep | motor | start | end | mean | sequence (s) | problems |\n"
        "|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < o.reps.size(); ++i) {
    for (std::size_t k = 0; k < o.reps[i].size(); ++k) {
      const MotorFit& m = o.reps[i][k];
      std::string problems;
      for (const std::string& p : m.problems) problems += (problems.empty() ? "" : "; ") + p;
      const double d = i < o.durations_s.size() && k < o.durations_s[i].size() ? o.durations_s[i][k] : 0.0;
      md << "| " << i + 1 << " | " << m.motor << " | " << num(m.temperature_start, "%.2f") << " | "
         << num(m.temperature_end, "%.2f") << " | " << num(m.temperature_mean, "%.2f") << " | " << num(d, "%.2f")
         << " | " << problems << " |\n";
    }
  }
  if (!o.plots.empty()) {
    md << "\n## Plots\n\n";
    md << "Per motor, the last repetition: torque against velocity with every fitted model (Fig 2.2/2.3 style); "
          "commanded torque kt u against the estimated torque I a + b v + c+/- sgn v of the identified model over the "
          "logged samples, runs end to end (Fig 5.7/5.8 style). With repetitions: the largest and smallest friction "
          "torque of the thesis model over them and their difference for |v| < 2 rad/s (Fig 5.3-5.6 style).\n\n";
    for (const std::string& p : o.plots) md << "![" << p << "](" << p << ")\n\n";
  }
  if (!o.notes.empty()) {
    md << "\n## Notes\n\n";
    for (const std::string& n : o.notes) md << "- " << n << "\n";
  }
  write_text(path, md.str());
}

}  // namespace phalanx::host::identify
