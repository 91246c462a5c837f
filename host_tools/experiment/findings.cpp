#include "host_tools/experiment/findings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace phalanx::experiment {
namespace {

std::string num(double v, int digits = 3) {
  if (std::isnan(v)) return "n/a";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// Collects sub-checks: each one adds a line of evidence; a missing run marks
// the whole finding as not evaluated.
class Checks {
 public:
  void check(bool ok, const std::string& text) {
    all_ok_ = all_ok_ && ok;
    add(std::string(ok ? "[yes] " : "[no] ") + text);
  }
  void missing(const std::string& what) {
    evaluated_ = false;
    add("[missing] " + what);
  }
  void note(const std::string& text) { add(text); }
  [[nodiscard]] Finding finish(std::string id, std::string statement) const {
    Finding f;
    f.id = std::move(id);
    f.statement = std::move(statement);
    f.evaluated = evaluated_;
    f.reproduced = evaluated_ && all_ok_;
    f.evidence = evidence_;
    return f;
  }

 private:
  void add(const std::string& s) {
    if (!evidence_.empty()) evidence_ += "; ";
    evidence_ += s;
  }
  bool all_ok_ = true;
  bool evaluated_ = true;
  std::string evidence_;
};

std::string label(Controller c, Direction d) {
  return std::string(to_string(c)) + "/" + std::string(to_string(d));
}

struct Ctx {
  const std::vector<RunResult>& runs;
  Reference ref;
  double bw;
  Scalar scalar = Scalar::float32;
  const RunResult* get(Controller c, Direction d, Checks& ch) const {
    const RunResult* r = find_run(runs, c, d, ref, scalar, bw);
    if (r == nullptr) {
      ch.missing(label(c, d) + " " + std::string(to_string(ref)) + " " + std::string(to_string(scalar)));
    }
    return r;
  }
};

std::string ref_suffix(Reference r) { return r == Reference::step ? "" : " (blended)"; }

Finding f1(const Ctx& x) {
  Checks ch;
  for (const Direction d : {Direction::a, Direction::b}) {
    const RunResult* pd = x.get(Controller::pd, d, ch);
    const RunResult* frs = x.get(Controller::frs, d, ch);
    if (pd == nullptr || frs == nullptr) continue;
    ch.check(frs->metrics.rms_error_deg < pd->metrics.rms_error_deg,
             std::string(to_string(d)) + ": RMS error frs " + num(frs->metrics.rms_error_deg) + " < pd " +
                 num(pd->metrics.rms_error_deg) + " deg");
    ch.check(frs->metrics.cross_axis_peak_deg < pd->metrics.cross_axis_peak_deg,
             std::string(to_string(d)) + ": peak abduction deviation frs " + num(frs->metrics.cross_axis_peak_deg) +
                 " < pd " + num(pd->metrics.cross_axis_peak_deg) + " deg");
  }
  return ch.finish("F1" + std::string(x.ref == Reference::step ? "" : "b"),
                   "flexion/extension" + ref_suffix(x.ref) +
                       ": FRS beats PD in tracking (RMS error) and in abduction deviation (peak cross-axis)");
}

Finding f2(const Ctx& x) {
  Checks ch;
  for (const Direction d : {Direction::a, Direction::b}) {
    const RunResult* frs = x.get(Controller::frs, d, ch);
    const RunResult* fc = x.get(Controller::frs_fc, d, ch);
    if (frs == nullptr || fc == nullptr) continue;
    const RunMetrics& a = frs->metrics;
    const RunMetrics& b = fc->metrics;
    const std::string dn(to_string(d));
    ch.check(b.overshoot_pct <= a.overshoot_pct + kSmootherOvershootSlack_pp,
             dn + ": smoother, overshoot frs_fc " + num(b.overshoot_pct, 2) + " <= frs " + num(a.overshoot_pct, 2) +
                 " + " + num(kSmootherOvershootSlack_pp, 1) + " %");
    ch.check(b.rms_error_deg < a.rms_error_deg,
             dn + ": better transient, RMS error frs_fc " + num(b.rms_error_deg) + " < frs " + num(a.rms_error_deg) +
                 " deg");
    ch.check(b.cross_axis_peak_deg < a.cross_axis_peak_deg,
             dn + ": less deviation, peak cross-axis frs_fc " + num(b.cross_axis_peak_deg) + " < frs " +
                 num(a.cross_axis_peak_deg) + " deg");
    const double margin = std::max(kSseBetterRel * a.steady_state_error_deg, kSseBetterAbs_deg);
    const bool better = b.steady_state_error_deg < a.steady_state_error_deg - margin;
    ch.check(!better, dn + ": steady-state error not better, frs_fc " + num(b.steady_state_error_deg, 4) +
                          " vs frs " + num(a.steady_state_error_deg, 4) +
                          " deg (better would be below frs by more than max(10 %, 0.005 deg) = " + num(margin, 4) +
                          ")");
  }
  return ch.finish("F2" + std::string(x.ref == Reference::step ? "" : "b"),
                   "flexion/extension" + ref_suffix(x.ref) +
                       ": with FC, FRS gets smoother trajectories, better transients and less deviation, but not a "
                       "better steady-state error");
}

Finding f3(const Ctx& x) {
  Checks ch;
  for (const Direction d : {Direction::a, Direction::b}) {
    const RunResult* pd = x.get(Controller::pd, d, ch);
    const RunResult* fc = x.get(Controller::pd_fc, d, ch);
    if (pd == nullptr || fc == nullptr) continue;
    const RunMetrics& a = pd->metrics;
    const RunMetrics& b = fc->metrics;
    const std::string dn(to_string(d));
    ch.check(b.along_axis_rms_error_deg < a.along_axis_rms_error_deg,
             dn + ": smaller flexion error, along-axis RMS error pd_fc " + num(b.along_axis_rms_error_deg) + " < pd " +
                 num(a.along_axis_rms_error_deg) + " deg");
    ch.check(b.cross_axis_peak_deg > kMuchMoreFactor * a.cross_axis_peak_deg,
             dn + ": much more abduction deviation, peak cross-axis pd_fc " + num(b.cross_axis_peak_deg) + " > " +
                 num(kMuchMoreFactor, 1) + " x pd " + num(a.cross_axis_peak_deg) + " deg");
    const double amp = fc->spec.amplitude_deg;
    ch.check(b.cross_axis_peak_deg >= kAlmostAsLargeFraction * amp,
             dn + ": almost as large as the movement, peak cross-axis pd_fc " + num(b.cross_axis_peak_deg) +
                 " >= " + num(kAlmostAsLargeFraction * 100, 0) + " % of " + num(amp, 1) + " deg");
  }
  return ch.finish("F3" + std::string(x.ref == Reference::step ? "" : "b"),
                   "PD + FC" + ref_suffix(x.ref) +
                       ": smaller flexion error but dramatically more abduction deviation, almost as large as the "
                       "flexion movement (motor 3 barely moves)");
}

Finding f4(const Ctx& x) {
  Checks ch;
  for (const Direction d : {Direction::e, Direction::f, Direction::g, Direction::h}) {
    const RunResult* frs = x.get(Controller::frs, d, ch);
    const RunResult* fc = x.get(Controller::frs_fc, d, ch);
    if (frs == nullptr || fc == nullptr) continue;
    const double a = frs->metrics.rms_error_deg;
    const double b = fc->metrics.rms_error_deg;
    ch.check(std::abs(a - b) <= kAlikeRel * std::max(a, b),
             std::string(to_string(d)) + ": FRS alike with and without FC, RMS frs " + num(a) + " vs frs_fc " +
                 num(b) + " deg (within 25 % of the larger)");
  }
  for (const Direction d : {Direction::e, Direction::f, Direction::g, Direction::h}) {
    const RunResult* pdfc = x.get(Controller::pd_fc, d, ch);
    const RunResult* fc = x.get(Controller::frs_fc, d, ch);
    if (pdfc == nullptr || fc == nullptr) continue;
    const double p = pdfc->metrics.rms_error_deg;
    const double f = fc->metrics.rms_error_deg;
    const bool as_good = p <= (1.0 + kAlikeRel) * f;
    const bool motor2 = d == Direction::e || d == Direction::f;
    ch.check(motor2 ? as_good : !as_good,
             std::string(to_string(d)) + (motor2 ? " (motor 2): PD+FC as good as FRS+FC" : " (motor 3): PD+FC not as good as FRS+FC") +
                 ", RMS pd_fc " + num(p) + (as_good ? " <= " : " > ") + "1.25 x frs_fc " + num(f) + " deg");
  }
  return ch.finish("F4" + std::string(x.ref == Reference::step ? "" : "b"),
                   "along a single motor" + ref_suffix(x.ref) +
                       ": FRS with and without FC behave alike; PD + FC is as good as FRS along motor 2, not along "
                       "motor 3");
}

Finding f5(const Ctx& x) {
  Checks ch;
  for (const Controller c : kAllControllers) {
    for (const auto& [m2, m3] : {std::pair{Direction::e, Direction::g}, std::pair{Direction::f, Direction::h}}) {
      const RunResult* r2 = x.get(c, m2, ch);
      const RunResult* r3 = x.get(c, m3, ch);
      if (r2 == nullptr || r3 == nullptr) continue;
      ch.check(r2->metrics.rms_error_deg < r3->metrics.rms_error_deg,
               std::string(to_string(c)) + ": RMS " + std::string(to_string(m2)) + " " +
                   num(r2->metrics.rms_error_deg) + " < " + std::string(to_string(m3)) + " " +
                   num(r3->metrics.rms_error_deg) + " deg");
    }
  }
  return ch.finish("F5" + std::string(x.ref == Reference::step ? "" : "b"),
                   "motor-2 directions (e, f) are better than motor-3 directions (g, h) for every controller" +
                       ref_suffix(x.ref) + " (RMS error, forwards e vs g, backwards f vs h)");
}

double peak_abs(const std::vector<Eigen::Vector3d>& v, const RunTrace& tr, double from, int j) {
  double p = 0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (tr.t[k] >= from) p = std::max(p, std::abs(v[k](j)));
  }
  return p;
}
double rms(const std::vector<Eigen::Vector3d>& v, const RunTrace& tr, double from, int j) {
  double s = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (tr.t[k] >= from) {
      s += v[k](j) * v[k](j);
      ++n;
    }
  }
  return n == 0 ? 0.0 : std::sqrt(s / static_cast<double>(n));
}

std::string mm(const MotorMagnitudes& m) {
  return "motor " + std::to_string(m.motor) + ": friction peak " + num(m.friction_peak_nm) + " rms " +
         num(m.friction_rms_nm) + ", DOB peak " + num(m.dob_peak_nm) + " rms " + num(m.dob_rms_nm) + " N m";
}

}  // namespace

std::string_view to_string(FvdCase c) {
  switch (c) {
    case FvdCase::external_torque: return "external_torque";
    case FvdCase::step10: return "step10";
    case FvdCase::blended10: return "blended10";
    case FvdCase::fc_off_step10: return "fc_off_step10";
    case FvdCase::fc_off_blended10: return "fc_off_blended10";
  }
  return "?";
}

RunSpec friction_vs_dob_spec(FvdCase c, double bandwidth_rad_s, Scalar scalar) {
  RunSpec s;
  s.direction = Direction::a;
  s.scalar = scalar;
  s.bandwidth_rad_s = bandwidth_rad_s;
  s.amplitude_deg = 10;
  s.torque_dob_feedback = false;
  switch (c) {
    case FvdCase::external_torque:
      s.controller = Controller::frs_fc;
      s.reference = Reference::step;
      s.amplitude_deg = 0;
      s.scenario = Scenario::external_torque;
      s.external_torque_nm = kExternalTorque_nm;
      s.external_torque_hz = kExternalTorque_hz;
      break;
    case FvdCase::step10: s.controller = Controller::frs_fc; s.reference = Reference::step; break;
    case FvdCase::blended10: s.controller = Controller::frs_fc; s.reference = Reference::blended; break;
    case FvdCase::fc_off_step10: s.controller = Controller::frs; s.reference = Reference::step; break;
    case FvdCase::fc_off_blended10: s.controller = Controller::frs; s.reference = Reference::blended; break;
  }
  return s;
}

const FrictionVsDobCase* FrictionVsDobResult::find(FvdCase c) const {
  for (const auto& k : cases) {
    if (k.which == c) return &k;
  }
  return nullptr;
}

FrictionVsDobCase friction_vs_dob_magnitudes(FvdCase c, const RunSpec& spec, const RunTrace& tr) {
  if (tr.tau_friction.size() != tr.t.size() || tr.tau_dob.size() != tr.t.size() || tr.t.empty()) {
    throw std::invalid_argument("friction_vs_dob_magnitudes(" + run_name(spec) +
                                "): tau_friction and tau_dob must have one sample per t");
  }
  FrictionVsDobCase out;
  out.which = c;
  out.spec = spec;
  for (int i = 0; i < 2; ++i) {
    const int j = i + 1;  // motor 2 -> index 1, motor 3 -> index 2
    MotorMagnitudes& m = out.motors[static_cast<std::size_t>(i)];
    m.motor = j + 1;
    m.friction_peak_nm = peak_abs(tr.tau_friction, tr, spec.move_start_s, j);
    m.friction_rms_nm = rms(tr.tau_friction, tr, spec.move_start_s, j);
    m.dob_peak_nm = peak_abs(tr.tau_dob, tr, spec.move_start_s, j);
    m.dob_rms_nm = rms(tr.tau_dob, tr, spec.move_start_s, j);
  }
  return out;
}

const RunResult* find_run(const std::vector<RunResult>& runs, Controller c, Direction d, Reference r, Scalar s,
                          double bandwidth_rad_s) {
  for (const auto& run : runs) {
    const RunSpec& k = run.spec;
    if (k.controller == c && k.direction == d && k.reference == r && k.scalar == s &&
        k.scenario == Scenario::tracking && std::abs(k.bandwidth_rad_s - bandwidth_rad_s) < 1e-9) {
      return &run;
    }
  }
  return nullptr;
}

std::vector<Finding> evaluate_tracking_findings(const std::vector<RunResult>& runs, Reference ref,
                                                double bandwidth_rad_s) {
  const Ctx x{runs, ref, bandwidth_rad_s};
  return {f1(x), f2(x), f3(x), f4(x), f5(x)};
}

std::vector<Finding> evaluate_friction_vs_dob(const FrictionVsDobResult& fvd) {
  std::vector<Finding> out;
  {
    Checks ch;
    if (const auto* k = fvd.find(FvdCase::external_torque); k == nullptr) {
      ch.missing("external_torque case");
    } else {
      for (const auto& m : k->motors) {
        const bool similar = m.dob_rms_nm <= kSimilarRatio * m.friction_rms_nm &&
                             m.friction_rms_nm <= kSimilarRatio * m.dob_rms_nm;
        ch.check(similar, mm(m) + " (similar: RMS ratio within [1/2, 2])" +
                              (m.friction_peak_nm > kZeroTorque_nm ? "" : " [friction module output identically zero]"));
      }
    }
    out.push_back(ch.finish("P1", "external torque (finger held, moved by hand): friction module and torque DOB "
                                  "outputs have similar magnitudes"));
  }
  {
    Checks ch;
    if (const auto* k = fvd.find(FvdCase::step10); k == nullptr) {
      ch.missing("step10 case");
    } else {
      for (const auto& m : k->motors) {
        ch.check(m.dob_peak_nm >= kMuchLargerFactor * m.friction_peak_nm,
                 mm(m) + " (much larger: DOB peak >= 2 x friction peak)");
      }
    }
    out.push_back(ch.finish("P2", "10 deg step: the DOB output is much larger than the friction module's "
                                  "(stiction over-compensation)"));
  }
  {
    Checks ch;
    if (const auto* k = fvd.find(FvdCase::blended10); k == nullptr) {
      ch.missing("blended10 case");
    } else {
      for (const auto& m : k->motors) {
        ch.check(m.friction_rms_nm > m.dob_rms_nm, mm(m) + " (friction RMS > DOB RMS)");
      }
    }
    out.push_back(ch.finish("P3", "10 deg blended trajectory: the friction module output is larger than the DOB's"));
  }
  {
    Checks ch;
    for (const FvdCase c : {FvdCase::fc_off_step10, FvdCase::fc_off_blended10}) {
      if (const auto* k = fvd.find(c); k == nullptr) {
        ch.missing(std::string(to_string(c)) + " case");
      } else {
        for (const auto& m : k->motors) {
          if (!(m.friction_peak_nm > kZeroTorque_nm)) {
            // The model's output must be computed (for telemetry) with FC off;
            // an identically zero module output would make this check pass vacuously.
            ch.missing(std::string(to_string(c)) + " motor " + std::to_string(m.motor) +
                       ": friction module output identically zero with FC off (model not evaluated), " + mm(m));
            continue;
          }
          ch.check(m.dob_rms_nm > m.friction_rms_nm,
                   std::string(to_string(c)) + " " + mm(m) + " (DOB RMS > friction RMS)");
        }
      }
    }
    out.push_back(ch.finish("P4", "with FC off (10 deg step and blended), the DOB output exceeds the friction "
                                  "model's"));
  }
  return out;
}

std::vector<Finding> evaluate_findings(const std::vector<RunResult>& runs, const FrictionVsDobResult& fvd,
                                       double bandwidth_rad_s) {
  std::vector<Finding> out = evaluate_tracking_findings(runs, Reference::step, bandwidth_rad_s);
  const std::vector<Finding> blended = evaluate_tracking_findings(runs, Reference::blended, bandwidth_rad_s);
  {
    Checks ch;
    for (const Finding& f : blended) {
      if (!f.evaluated) {
        ch.missing(f.id + ": " + f.evidence);
      } else {
        ch.check(f.reproduced, f.id + " (" + f.statement + "): " + f.evidence);
      }
    }
    out.push_back(ch.finish("F6", "the same (F1-F5) holds for blended trajectories"));
  }
  for (Finding& f : evaluate_friction_vs_dob(fvd)) out.push_back(std::move(f));
  return out;
}

namespace {

struct Tol {
  const char* name;
  double RunMetrics::*field;
  double abs_tol;
  const char* unit;
};

constexpr Tol kFixedTolerances[] = {
    {"rise_time_s", &RunMetrics::rise_time_s, kFixedAbsRise_s, "s"},
    {"overshoot_pct", &RunMetrics::overshoot_pct, kFixedAbsOvershoot_pp, "%"},
    {"steady_state_error_deg", &RunMetrics::steady_state_error_deg, kFixedAbs_deg, "deg"},
    {"rms_error_deg", &RunMetrics::rms_error_deg, kFixedAbs_deg, "deg"},
    {"cross_axis_peak_deg", &RunMetrics::cross_axis_peak_deg, kFixedAbs_deg, "deg"},
    {"cross_axis_rms_deg", &RunMetrics::cross_axis_rms_deg, kFixedAbs_deg, "deg"},
};

}  // namespace

std::vector<Finding> evaluate_requirements(const std::vector<RunResult>& runs, double bw) {
  std::vector<Finding> out;
  {
    Checks ch;
    for (const Reference r : kAllReferences) {
      const Ctx x{runs, r, bw};
      for (const Direction d : kAllDirections) {
        const RunResult* k = x.get(Controller::frs_fc, d, ch);
        if (k == nullptr) continue;
        const double v = k->metrics.steady_state_error_deg;
        if (!(v <= kSseBound_deg)) {
          ch.check(false, std::string(to_string(d)) + " " + std::string(to_string(r)) + ": " + num(v, 4) + " deg");
        }
      }
    }
    double worst = 0;
    for (const auto& k : runs) {
      if (k.spec.controller == Controller::frs_fc && k.spec.scalar == Scalar::float32 &&
          k.spec.scenario == Scenario::tracking && std::abs(k.spec.bandwidth_rad_s - bw) < 1e-9) {
        worst = std::max(worst, k.metrics.steady_state_error_deg);
      }
    }
    ch.note("worst " + num(worst, 4) + " deg, bound " + num(kSseBound_deg, 3) + " deg");
    out.push_back(ch.finish("R1", "FRS+FC, float, all 8 directions and both references: steady-state error <= 0.05 deg"));
  }
  {
    Checks ch;
    const Ctx x{runs, Reference::step, bw};
    for (const Direction d : {Direction::a, Direction::b, Direction::c, Direction::d}) {
      const RunResult* k = x.get(Controller::frs_fc, d, ch);
      if (k == nullptr) continue;
      const double bound = kCrossPeakBoundFraction * k->spec.amplitude_deg;
      ch.check(k->metrics.cross_axis_peak_deg <= bound, std::string(to_string(d)) + ": peak cross-axis " +
                                                            num(k->metrics.cross_axis_peak_deg) + " <= " +
                                                            num(bound) + " deg (5 % of the step)");
    }
    out.push_back(ch.finish("R2", "FRS+FC, float, pure flexion/extension/abduction/adduction steps: peak cross-axis "
                                  "deviation <= 5 % of the step"));
  }
  {
    Checks ch;
    int wins = 0;
    int total = 0;
    for (const Reference r : kAllReferences) {
      const Ctx x{runs, r, bw};
      for (const Direction d : kAllDirections) {
        const RunResult* f = x.get(Controller::frs_fc, d, ch);
        const RunResult* p = x.get(Controller::pd_fc, d, ch);
        if (f == nullptr || p == nullptr) continue;
        ++total;
        if (f->metrics.rms_error_deg < p->metrics.rms_error_deg) {
          ++wins;
        } else {
          ch.check(false, std::string(to_string(d)) + " " + std::string(to_string(r)) + ": frs_fc " +
                              num(f->metrics.rms_error_deg) + " >= pd_fc " + num(p->metrics.rms_error_deg) + " deg");
        }
      }
    }
    ch.note("frs_fc lower RMS in " + std::to_string(wins) + " of " + std::to_string(total) + " runs");
    out.push_back(ch.finish("R3", "at the default bandwidth, FRS+FC has a lower RMS tracking error than PD+FC on "
                                  "every direction and both references"));
  }
  {
    Checks ch;
    int compared = 0;
    int failures = 0;
    for (const auto& fx : runs) {
      if (fx.spec.scalar != Scalar::fixed) continue;
      RunSpec fs = fx.spec;
      fs.scalar = Scalar::float32;
      const auto it = std::find_if(runs.begin(), runs.end(), [&](const RunResult& r) { return r.spec == fs; });
      if (it == runs.end()) {
        ch.missing("float twin of " + run_name(fx.spec));
        continue;
      }
      ++compared;
      for (const Tol& t : kFixedTolerances) {
        const double a = it->metrics.*(t.field);
        const double b = fx.metrics.*(t.field);
        const bool both_nan = std::isnan(a) && std::isnan(b);
        const double tol = std::max(kFixedRel * std::abs(a), t.abs_tol);
        const bool ok = both_nan || (!std::isnan(a) && !std::isnan(b) && std::abs(a - b) <= tol);
        if (!ok) {
          ++failures;
          if (failures <= 12) {
            ch.check(false, run_name(fx.spec) + " " + t.name + ": fixed " + num(b, 4) + " vs float " + num(a, 4) +
                                " " + t.unit + " (tolerance " + num(tol, 4) + ")");
          }
        }
      }
    }
    if (compared == 0) ch.missing("no fixed-point runs");
    if (failures > 12) ch.check(false, std::to_string(failures - 12) + " more metric(s) outside tolerance");
    ch.note(std::to_string(compared) + " fixed/float pairs compared, " + std::to_string(failures) +
            " metric(s) outside max(5 %, 0.02 deg | 0.001 s | 0.4 %)");
    out.push_back(ch.finish("R4", "the Q-format build gives metrics within 5 % (or 0.02 deg, whichever is larger) of "
                                  "the float build on every run"));
  }
  return out;
}

}  // namespace phalanx::experiment
