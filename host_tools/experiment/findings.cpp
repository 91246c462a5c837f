#include "host_tools/experiment/findings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "host_tools/experiment/number_text.hpp"

namespace phalanx::experiment {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

constexpr double kNaNd = std::numeric_limits<double>::quiet_NaN();

std::string num(double v, int digits = 3) { return fixed_text(v, digits); }

// Collects sub-checks; a missing run marks the whole finding as not evaluated.
class Checks {
 public:
  void check(bool ok, const std::string& text, std::vector<CheckNumber> numbers = {}) {
    all_ok_ = all_ok_ && ok;
    checks_.push_back({SubCheck::Kind::check, ok, text, std::move(numbers)});
  }
  void missing(const std::string& what) {
    evaluated_ = false;
    checks_.push_back({SubCheck::Kind::missing, false, what, {}});
  }
  void note(const std::string& text, std::vector<CheckNumber> numbers = {}) {
    checks_.push_back({SubCheck::Kind::note, false, text, std::move(numbers)});
  }
  [[nodiscard]] Finding finish(std::string id, std::string statement) const {
    Finding f;
    f.id = std::move(id);
    f.statement = std::move(statement);
    f.evaluated = evaluated_;
    f.reproduced = evaluated_ && all_ok_;
    f.checks = checks_;
    return f;
  }

 private:
  bool all_ok_ = true;
  bool evaluated_ = true;
  std::vector<SubCheck> checks_;
};

std::string label(Controller c, Direction d) { return std::string(to_string(c)) + "/" + std::string(to_string(d)); }

struct Ctx {
  const std::vector<RunResult>& runs;
  Reference ref;
  double bw;
  Scalar scalar = Scalar::float32;
  std::vector<Direction> dirs{Direction::a, Direction::b};  // F1..F3: the flexion/extension pair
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
  for (const Direction d : x.dirs) {
    const RunResult* pd = x.get(Controller::pd, d, ch);
    const RunResult* frs = x.get(Controller::frs, d, ch);
    if (pd == nullptr || frs == nullptr) continue;
    ch.check(frs->metrics.rms_error_deg < pd->metrics.rms_error_deg, std::string(to_string(d)) + ": RMS error frs " +
                                                                         num(frs->metrics.rms_error_deg) + " < pd " +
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
  for (const Direction d : x.dirs) {
    const RunResult* frs = x.get(Controller::frs, d, ch);
    const RunResult* fc = x.get(Controller::frs_fc, d, ch);
    if (frs == nullptr || fc == nullptr) continue;
    const RunMetrics& a = frs->metrics;
    const RunMetrics& b = fc->metrics;
    const std::string dn(to_string(d));
    ch.check(b.overshoot_pct <= a.overshoot_pct + kSmootherOvershootSlack_pp,
             dn + ": smoother, overshoot frs_fc " + num(b.overshoot_pct, 2) + " <= frs " + num(a.overshoot_pct, 2) +
                 " + " + num(kSmootherOvershootSlack_pp, 1) + " %");
    ch.check(b.rms_error_deg < a.rms_error_deg, dn + ": better transient, RMS error frs_fc " + num(b.rms_error_deg) +
                                                    " < frs " + num(a.rms_error_deg) + " deg");
    ch.check(b.cross_axis_peak_deg < a.cross_axis_peak_deg, dn + ": less deviation, peak cross-axis frs_fc " +
                                                                num(b.cross_axis_peak_deg) + " < frs " +
                                                                num(a.cross_axis_peak_deg) + " deg");
    const double margin = std::max(kSseBetterRel * a.steady_state_error_deg, kSseBetterAbs_deg);
    const bool better = b.steady_state_error_deg < a.steady_state_error_deg - margin;
    ch.check(!better, dn + ": steady-state error not better, frs_fc " + num(b.steady_state_error_deg, 4) + " vs frs " +
                          num(a.steady_state_error_deg, 4) +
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
  for (const Direction d : x.dirs) {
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
             std::string(to_string(d)) + ": FRS alike with and without FC, RMS frs " + num(a) + " vs frs_fc " + num(b) +
                 " deg (within 25 % of the larger)");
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
             std::string(to_string(d)) +
                 (motor2 ? " (motor 2): PD+FC as good as FRS+FC" : " (motor 3): PD+FC not as good as FRS+FC") +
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
double rms(const std::vector<Eigen::Vector3d>& v, const RunTrace& tr, double from, int j,
           double until = std::numeric_limits<double>::infinity()) {
  double s = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (tr.t[k] >= from && tr.t[k] < until) {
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

int Finding::judged() const {
  return static_cast<int>(
      std::count_if(checks.begin(), checks.end(), [](const SubCheck& c) { return c.kind == SubCheck::Kind::check; }));
}

int Finding::holding() const {
  return static_cast<int>(std::count_if(checks.begin(), checks.end(),
                                        [](const SubCheck& c) { return c.kind == SubCheck::Kind::check && c.holds; }));
}

std::string Finding::evidence() const {
  std::string s;
  for (const SubCheck& c : checks) {
    if (!s.empty()) s += "; ";
    switch (c.kind) {
      case SubCheck::Kind::check:
        s += c.holds ? "[yes] " : "[no] ";
        break;
      case SubCheck::Kind::missing:
        s += "[missing] ";
        break;
      case SubCheck::Kind::note:
        break;
    }
    s += c.text;
  }
  return s;
}

std::string_view to_string(FvdCase c) {
  switch (c) {
    case FvdCase::external_torque:
      return "external_torque";
    case FvdCase::step10:
      return "step10";
    case FvdCase::blended10:
      return "blended10";
    case FvdCase::fc_off_step10:
      return "fc_off_step10";
    case FvdCase::fc_off_blended10:
      return "fc_off_blended10";
    case FvdCase::external_torque_soft_hand:
      return "external_torque_soft_hand";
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
    case FvdCase::external_torque_soft_hand:
      s.controller = Controller::frs_fc;
      s.reference = Reference::step;
      s.amplitude_deg = 0;
      s.scenario = Scenario::external_torque;
      s.hand_stiffness_nm_per_rad =
          c == FvdCase::external_torque ? kHandStiffness_nm_per_rad : kSoftHandStiffness_nm_per_rad;
      s.hand_damping_nms_per_rad = kHandDamping_nms_per_rad;
      s.hand_amplitude_deg = kHandAmplitude_deg;
      s.hand_frequency_hz = kHandFrequency_hz;
      break;
    case FvdCase::step10:
      s.controller = Controller::frs_fc;
      s.reference = Reference::step;
      break;
    case FvdCase::blended10:
      s.controller = Controller::frs_fc;
      s.reference = Reference::blended;
      break;
    case FvdCase::fc_off_step10:
      s.controller = Controller::frs;
      s.reference = Reference::step;
      break;
    case FvdCase::fc_off_blended10:
      s.controller = Controller::frs;
      s.reference = Reference::blended;
      break;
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
    const double until = spec.move_start_s + spec.blended_duration_s;
    m.friction_rms_motion_nm = rms(tr.tau_friction, tr, spec.move_start_s, j, until);
    m.dob_rms_motion_nm = rms(tr.tau_dob, tr, spec.move_start_s, j, until);
  }
  // Motor speeds (backward difference of the true q) and the finger's motion along u.
  const Eigen::Vector2d u = direction_unit(spec.direction);
  const bool with_q = tr.q.size() == tr.t.size() && tr.theta.size() == tr.t.size();
  std::array<double, 2> s2{0.0, 0.0};
  double h2 = 0;
  std::size_t n = 0;
  for (std::size_t k = 1; with_q && k < tr.t.size(); ++k) {
    if (tr.t[k] < spec.move_start_s) continue;
    const double dt = tr.t[k] - tr.t[k - 1];
    if (!(dt > 0)) continue;
    ++n;
    for (int i = 0; i < 2; ++i) {
      const double v = (tr.q[k](i + 1) - tr.q[k - 1](i + 1)) / dt;
      MotorMagnitudes& m = out.motors[static_cast<std::size_t>(i)];
      m.speed_peak_rad_s = std::max(m.speed_peak_rad_s, std::abs(v));
      s2[static_cast<std::size_t>(i)] += v * v;
    }
    const double x = u.dot(tr.theta[k] - tr.start);
    out.motion_peak_deg = std::max(out.motion_peak_deg, std::abs(x) * kRadToDeg);
    if (spec.scenario == Scenario::external_torque) {
      const double xdot = u.dot(tr.theta[k] - tr.theta[k - 1]) / dt;
      const double tau = hand_torque_nm(spec, tr.t[k], x, xdot);
      out.hand_torque_peak_nm = std::max(out.hand_torque_peak_nm, std::abs(tau));
      h2 += tau * tau;
    }
  }
  if (n > 0) {
    for (int i = 0; i < 2; ++i) {
      out.motors[static_cast<std::size_t>(i)].speed_rms_rad_s =
          std::sqrt(s2[static_cast<std::size_t>(i)] / static_cast<double>(n));
    }
    out.hand_torque_rms_nm = std::sqrt(h2 / static_cast<double>(n));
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
        const bool similar =
            m.dob_rms_nm <= kSimilarRatio * m.friction_rms_nm && m.friction_rms_nm <= kSimilarRatio * m.dob_rms_nm;
        ch.check(similar,
                 mm(m) + " (similar: RMS ratio within [1/2, 2])" +
                     (m.friction_peak_nm > kZeroTorque_nm ? "" : " [friction module output identically zero]"));
      }
    }
    out.push_back(ch.finish("P1",
                            "external torque (finger held, moved by hand): friction module and torque DOB "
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
    out.push_back(ch.finish("P2",
                            "10 deg step: the DOB output is much larger than the friction module's "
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
    out.push_back(ch.finish("P4",
                            "with FC off (10 deg step and blended), the DOB output exceeds the friction "
                            "model's"));
  }
  return out;
}

// ---- Explanations ------------------------------------------------------------
// Every sentence below is assembled from numbers: the run metrics, the plant's
// friction (ExplainContext), the tuning rule (kp = In w^2, g = min(r w, g_max))
// and the sweep. Nothing states a result that the numbers do not carry.
namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

bool known(double v) { return std::isfinite(v); }

std::string pct(double part, double whole) { return whole > 0 ? num(100.0 * part / whole, 0) + " %" : "n/a"; }

/// Signed change in % of `from` (e.g. "-14 %").
std::string rel_change(double from, double to) {
  if (!(std::abs(from) > 0)) return "n/a";
  const double r = 100.0 * (to - from) / from;
  return (r >= 0 ? "+" : "") + num(r, 0) + " %";
}

std::vector<double> bandwidths_of(const std::vector<RunResult>& runs) {
  std::vector<double> bws;
  for (const auto& k : runs) {
    if (std::find(bws.begin(), bws.end(), k.spec.bandwidth_rad_s) == bws.end()) bws.push_back(k.spec.bandwidth_rad_s);
  }
  std::sort(bws.begin(), bws.end());
  return bws;
}

const RunResult* in_sweep(const ExplainContext& ctx, Controller c, Direction d, double bw) {
  return find_run(ctx.sweep, c, d, Reference::step, Scalar::float32, bw);
}

/// Motor displacements (q2, q3) in rad for a move of `amplitude_deg` along d
/// (q2 = flex + abd, q3 = flex - abd).
std::pair<double, double> motor_steps(Direction d, double amplitude_deg) {
  const Eigen::Vector2d u = direction_unit(d) * amplitude_deg / kDegPerRad;
  return {u.y() + u.x(), u.y() - u.x()};
}

/// Breakaway torque of a motor moved in the sign of `dq`.
double breakaway(const ExplainContext::MotorFriction& m, double dq) {
  return dq >= 0 ? m.tau_s : (1.0 + (known(m.asym) ? m.asym : 0.0)) * m.tau_s;
}

double pd_kp(const ExplainContext& ctx, double bw) { return ctx.nominal_inertia * bw * bw; }
double dob_cutoff(const ExplainContext& ctx, double bw) { return std::min(ctx.dob_ratio * bw, ctx.dob_max_rad_s); }
double count_deg(const ExplainContext& ctx) { return known(ctx.counts_per_rev) ? 360.0 / ctx.counts_per_rev : kNaNd; }

/// "PD kp = In w^2 = 2.0e-3 x 120^2 = 28.8 N m/rad; 5 deg along a is dq2 = 5.00, dq3 = 5.00 deg:
///  kp dq2 = 2.51 N m vs breakaway tau_s2 = 0.405 (moves), kp |dq3| = ... (moves)".
std::string stiffness_vs_stiction(const ExplainContext& ctx, Direction d, double amp_deg, double bw) {
  if (!known(ctx.nominal_inertia) || !known(ctx.motor2.tau_s) || !known(ctx.motor3.tau_s)) {
    return "(plant friction or nominal inertia unknown: no stiffness-vs-stiction estimate)";
  }
  const double kp = pd_kp(ctx, bw);
  const auto [dq2, dq3] = motor_steps(d, amp_deg);
  const double b2 = breakaway(ctx.motor2, dq2);
  const double b3 = breakaway(ctx.motor3, dq3);
  char in[32];
  std::snprintf(in, sizeof in, "%.1e", ctx.nominal_inertia);
  auto motor = [&](int j, double dq, double ba) {
    const double t = kp * std::abs(dq);
    return "kp |dq" + std::to_string(j) + "| = " + num(t, 3) + " N m " + (t > ba ? ">" : "<=") + " breakaway " +
           num(ba, 3) + " N m (" + (t > ba ? "moves" : "stays stuck") + ")";
  };
  return "PD kp = In w^2 = " + std::string(in) + " x " + num(bw, 0) + "^2 = " + num(kp, 1) + " N m/rad; the " +
         num(amp_deg, 1) + " deg step along " + std::string(to_string(d)) + " is dq2 = " + num(dq2 * kDegPerRad, 2) +
         ", dq3 = " + num(dq3 * kDegPerRad, 2) + " deg: motor 2 " + motor(2, dq2, b2) + ", motor 3 " +
         motor(3, dq3, b3);
}

/// PD's static error estimate c_j / kp per motor and in joint space, vs the measured one.
std::string pd_static_error(const ExplainContext& ctx, Direction d, double bw, double measured_sse_deg,
                            double amp_deg = 5.0) {
  if (!known(ctx.nominal_inertia) || !known(ctx.motor2.c) || !known(ctx.motor3.c)) return "";
  const double kp = pd_kp(ctx, bw);
  const auto [dq2, dq3] = motor_steps(d, 1.0);
  // A motor that moves stops where kp e falls below its friction: e ~ c/kp
  // (c..tau_s); the joint error is J e with abd = (e2 - e3)/2, flex = (e2 + e3)/2.
  // A motor whose kp dq stays below its breakaway does not move at all (e = dq).
  const auto [m2, m3] = motor_steps(d, 1.0);
  (void)m2;
  (void)m3;
  const double e2 = std::abs(dq2) < 1e-12 ? 0.0 : std::min(ctx.motor2.c / kp, std::abs(dq2) * amp_deg);
  const double e3 = std::abs(dq3) < 1e-12 ? 0.0 : std::min(ctx.motor3.c / kp, std::abs(dq3) * amp_deg);
  const double s2 = dq2 >= 0 ? 1.0 : -1.0;
  const double s3 = dq3 >= 0 ? 1.0 : -1.0;
  const double joint = 0.5 * std::hypot(s2 * e2 - s3 * e3, s2 * e2 + s3 * e3);
  return "PD's static error ~ c/kp: motor 2 " + num(e2 * kDegPerRad, 3) + ", motor 3 " + num(e3 * kDegPerRad, 3) +
         " deg, i.e. ~" + num(joint * kDegPerRad, 3) + " deg in joint space (measured steady-state " +
         num(measured_sse_deg, 3) + " deg)";
}

std::string frs_integral(const ExplainContext& ctx, double bw, double sse_deg) {
  std::string s = "the FRS observers (cut-off g = min(" + num(ctx.dob_ratio, 0) + " w, " + num(ctx.dob_max_rad_s, 0) +
                  ") = " + num(dob_cutoff(ctx, bw), 0) +
                  " rad/s) act as integral action and remove the static error: "
                  "steady-state " +
                  num(sse_deg, 4) + " deg";
  if (known(count_deg(ctx)))
    s += " (" + num(sse_deg / count_deg(ctx), 1) + " encoder counts of " + num(count_deg(ctx), 5) + " deg)";
  return s;
}

const RunResult* at(const std::vector<RunResult>& runs, Controller c, Direction d, Reference r, double bw) {
  return find_run(runs, c, d, r, Scalar::float32, bw);
}

std::string explain_f1(const Finding& f, const std::vector<RunResult>& runs, Reference ref, double bw,
                       const ExplainContext& ctx) {
  const RunResult* pd = at(runs, Controller::pd, Direction::a, ref, bw);
  const RunResult* frs = at(runs, Controller::frs, Direction::a, ref, bw);
  if (pd == nullptr || frs == nullptr) return "runs missing";
  std::string s = std::string(f.reproduced ? "Reproduced" : "Not reproduced") + ": on a, FRS RMS " +
                  num(frs->metrics.rms_error_deg) + " vs PD " + num(pd->metrics.rms_error_deg) + " deg (" +
                  rel_change(pd->metrics.rms_error_deg, frs->metrics.rms_error_deg) + "), cross peak " +
                  num(frs->metrics.cross_axis_peak_deg) + " vs " + num(pd->metrics.cross_axis_peak_deg) + " deg. ";
  const std::string pse = pd_static_error(ctx, Direction::a, bw, pd->metrics.steady_state_error_deg);
  if (!pse.empty()) s += pse + "; ";
  s += frs_integral(ctx, bw, frs->metrics.steady_state_error_deg) + ".";
  return s;
}

std::string explain_f2(const Finding& f, const std::vector<RunResult>& runs, Reference ref, double bw,
                       const ExplainContext& ctx) {
  std::string s = f.reproduced ? "Reproduced. " : "Not reproduced. ";
  for (const Direction d : {Direction::a, Direction::b}) {
    const RunResult* frs = at(runs, Controller::frs, d, ref, bw);
    const RunResult* fc = at(runs, Controller::frs_fc, d, ref, bw);
    if (frs == nullptr || fc == nullptr) continue;
    s += std::string(to_string(d)) + ": FC changes FRS's RMS error by " +
         num(fc->metrics.rms_error_deg - frs->metrics.rms_error_deg, 4) + " deg (" +
         rel_change(frs->metrics.rms_error_deg, fc->metrics.rms_error_deg) + ") and its cross peak by " +
         num(fc->metrics.cross_axis_peak_deg - frs->metrics.cross_axis_peak_deg, 3) + " deg (" +
         rel_change(frs->metrics.cross_axis_peak_deg, fc->metrics.cross_axis_peak_deg) + "). ";
  }
  bool small_change = true;
  for (const Direction d : {Direction::a, Direction::b}) {
    const RunResult* frs = at(runs, Controller::frs, d, ref, bw);
    const RunResult* fc = at(runs, Controller::frs_fc, d, ref, bw);
    if (frs == nullptr || fc == nullptr) continue;
    const double a = frs->metrics.rms_error_deg;
    const double b = fc->metrics.rms_error_deg;
    small_change = small_change && std::abs(a - b) <= kAlikeRel * std::max(a, b);
  }
  s += "At " + num(bw, 0) + " rad/s the FRS observers have g = " + num(dob_cutoff(ctx, bw), 0) +
       " rad/s (time constant " + num(1000.0 / dob_cutoff(ctx, bw), 2) +
       " ms); FC changes FRS's RMS error on a and b " +
       (small_change ? "by at most " + num(kAlikeRel * 100, 0) + " %: the observers already cancel most of the friction"
                     : "by more than " + num(kAlikeRel * 100, 0) + " % on at least one of them");
  const double cnt = count_deg(ctx);
  if (ref == Reference::blended && known(cnt)) {
    const RunResult* fc = at(runs, Controller::frs_fc, Direction::a, ref, bw);
    if (fc != nullptr) {
      s += "; on the blended runs the errors compared are the residual stick-slip hunting (FRS+FC steady-state " +
           num(fc->metrics.steady_state_error_deg, 4) + " deg = " + num(fc->metrics.steady_state_error_deg / cnt, 1) +
           " encoder counts), not tracking";
    }
  }
  s += ".";
  if (!ctx.sweep.empty() && ref == Reference::step) {
    std::string rms_part, cross_part, helps_cross, helps_rms;
    for (const double b : bandwidths_of(ctx.sweep)) {
      const RunResult* a0 = in_sweep(ctx, Controller::frs, Direction::a, b);
      const RunResult* a1 = in_sweep(ctx, Controller::frs_fc, Direction::a, b);
      if (a0 == nullptr || a1 == nullptr) continue;
      rms_part += (rms_part.empty() ? "" : ", ") + num(b, 0) + ": " +
                  rel_change(a0->metrics.rms_error_deg, a1->metrics.rms_error_deg) + " (g " +
                  num(dob_cutoff(ctx, b), 0) + ")";
      cross_part += (cross_part.empty() ? "" : ", ") + num(b, 0) + ": " +
                    rel_change(a0->metrics.cross_axis_peak_deg, a1->metrics.cross_axis_peak_deg);
      if (a1->metrics.cross_axis_peak_deg < a0->metrics.cross_axis_peak_deg) {
        helps_cross += (helps_cross.empty() ? "" : ", ") + num(b, 0);
      }
      if (a1->metrics.rms_error_deg < a0->metrics.rms_error_deg) {
        helps_rms += (helps_rms.empty() ? "" : ", ") + num(b, 0);
      }
    }
    if (!rms_part.empty()) {
      s += " Sweep (a, step), FC's change of FRS's RMS error per bandwidth: " + rms_part +
           "; of its cross peak: " + cross_part + ". FC lowers FRS's RMS error at " +
           (helps_rms.empty() ? std::string("none") : helps_rms + " rad/s") + " and FRS's cross peak at " +
           (helps_cross.empty() ? std::string("none") : helps_cross + " rad/s") + " of the swept bandwidths.";
    }
  }
  return s;
}

std::string explain_f3(const Finding& f, const std::vector<RunResult>& runs, Reference ref, double bw,
                       const ExplainContext& ctx) {
  const RunResult* pd = at(runs, Controller::pd, Direction::a, ref, bw);
  const RunResult* fc = at(runs, Controller::pd_fc, Direction::a, ref, bw);
  if (pd == nullptr || fc == nullptr) return "runs missing";
  const double amp = fc->spec.amplitude_deg;
  std::string s = std::string(f.reproduced ? "Reproduced" : "Not reproduced") +
                  ": on a, PD+FC's abduction deviation is " + num(fc->metrics.cross_axis_peak_deg) +
                  " deg = " + pct(fc->metrics.cross_axis_peak_deg, amp) + " of the " + num(amp, 1) + " deg step (PD " +
                  num(pd->metrics.cross_axis_peak_deg) +
                  " deg). If motor 3 stayed put and motor 2 arrived, it would be A/2 = " + num(amp / 2, 2) + " deg. " +
                  stiffness_vs_stiction(ctx, Direction::a, amp, bw) + ".";
  if (known(ctx.nominal_inertia) && known(ctx.motor2.tau_s) && known(ctx.motor3.tau_s)) {
    const auto [dq2, dq3] = motor_steps(Direction::a, amp);
    const double w_lo = std::sqrt(breakaway(ctx.motor2, dq2) / (ctx.nominal_inertia * std::abs(dq2)));
    const double w_hi = std::sqrt(breakaway(ctx.motor3, dq3) / (ctx.nominal_inertia * std::abs(dq3)));
    s += " \"Motor 3 barely moves\" needs tau_s2 < kp dq < tau_s3, i.e. " + num(w_lo, 1) + " < w < " + num(w_hi, 1) +
         " rad/s.";
  }
  if (!ctx.sweep.empty() && ref == Reference::step) {
    std::string part;
    double best = -1;
    double best_bw = 0;
    for (const double b : bandwidths_of(ctx.sweep)) {
      const RunResult* p0 = in_sweep(ctx, Controller::pd, Direction::a, b);
      const RunResult* p1 = in_sweep(ctx, Controller::pd_fc, Direction::a, b);
      if (p0 == nullptr || p1 == nullptr) continue;
      part += (part.empty() ? "" : ", ") + num(b, 0) + ": " + num(p1->metrics.cross_axis_peak_deg, 3) + " deg (" +
              pct(p1->metrics.cross_axis_peak_deg, amp) + ", " +
              (p0->metrics.cross_axis_peak_deg > 0
                   ? num(p1->metrics.cross_axis_peak_deg / p0->metrics.cross_axis_peak_deg, 2) + " x PD"
                   : std::string("PD 0")) +
              ")";
      if (p1->metrics.cross_axis_peak_deg > best) {
        best = p1->metrics.cross_axis_peak_deg;
        best_bw = b;
      }
    }
    if (!part.empty()) {
      s += " Sweep (a, step), PD+FC's peak abduction deviation: " + part + ". Largest at " + num(best_bw, 0) +
           " rad/s: " + num(best, 3) + " deg = " + pct(best, amp) + " of A (" +
           (best >= kAlmostAsLargeFraction * amp ? "reaches" : "short of") + " the " +
           num(kAlmostAsLargeFraction * 100, 0) + " % threshold); " +
           stiffness_vs_stiction(ctx, Direction::a, amp, best_bw) + ".";
    }
  }
  return s;
}

std::string explain_f4(const Finding& f, const std::vector<RunResult>& runs, Reference ref, double bw,
                       const ExplainContext& ctx) {
  std::string s = f.reproduced ? "Reproduced. " : "Not reproduced. ";
  const double cnt = count_deg(ctx);
  for (const Direction d : {Direction::e, Direction::f, Direction::g, Direction::h}) {
    const RunResult* frs = at(runs, Controller::frs, d, ref, bw);
    const RunResult* fc = at(runs, Controller::frs_fc, d, ref, bw);
    const RunResult* pfc = at(runs, Controller::pd_fc, d, ref, bw);
    if (frs == nullptr || fc == nullptr || pfc == nullptr) continue;
    const bool m2 = d == Direction::e || d == Direction::f;
    s += std::string(to_string(d)) +
         ": PD+FC / FRS+FC RMS = " + num(pfc->metrics.rms_error_deg / fc->metrics.rms_error_deg, 2) +
         " (PD+FC standing error " + num(pfc->metrics.steady_state_error_deg, 3) + " deg)";
    const double a = frs->metrics.rms_error_deg;
    const double b = fc->metrics.rms_error_deg;
    if (std::abs(a - b) > kAlikeRel * std::max(a, b) && known(cnt)) {
      s += "; FRS vs FRS+FC differ by " + num(std::abs(a - b), 4) + " deg = " + num(std::abs(a - b) / cnt, 1) +
           " encoder counts (stick-slip hunting; FRS+FC steady-state " + num(fc->metrics.steady_state_error_deg, 4) +
           " deg)";
    }
    s += "; ";
    (void)m2;
  }
  if (known(ctx.nominal_inertia) && known(ctx.motor2.c)) {
    const RunResult* fc = at(runs, Controller::frs_fc, Direction::e, ref, bw);
    const RunResult* pfc = at(runs, Controller::pd_fc, Direction::e, ref, bw);
    const double kp = pd_kp(ctx, bw);
    // Along e only motor 2 moves; its error e2 is e2/sqrt2 in joint space.
    const double est_joint = ctx.motor2.c / kp * kDegPerRad / std::sqrt(2.0);
    s += "Along motor 2, a PD against friction alone would stand at c2/kp = " + num(ctx.motor2.c, 3) + "/" +
         num(kp, 1) + " = " + num(ctx.motor2.c / kp * kDegPerRad, 3) + " deg, " + num(est_joint, 3) +
         " deg in joint space; PD+FC's compensator has dead band " + num(ctx.pd_fc_v_dead, 3) + " rad/s and " +
         (ctx.pd_fc_error_window > 0 ? "error window " + num(ctx.pd_fc_error_window, 3) + " rad"
                                     : std::string("no error window"));
    if (pfc != nullptr) {
      const double measured = pfc->metrics.steady_state_error_deg;
      s += ", measured standing error " + num(measured, 3) + " deg: " +
           (measured < 0.5 * est_joint ? "below half that estimate, the compensator still acts at rest"
                                       : "of the order of that estimate, the compensator does not act at rest");
    }
    if (fc != nullptr && pfc != nullptr) {
      const double allowed = (1.0 + kAlikeRel) * fc->metrics.rms_error_deg / kDegPerRad * std::sqrt(2.0);
      const double w_needed = std::sqrt(ctx.motor2.c / (ctx.nominal_inertia * allowed));
      s += "; the c2/kp estimate drops below 1.25 x FRS+FC's RMS (" + num(fc->metrics.rms_error_deg, 3) +
           " deg) only for w >= ~" + num(w_needed, 0) + " rad/s (rough, from c2/kp)";
    }
    s += ".";
  }
  return s;
}

std::string explain_f5(const Finding& f, const ExplainContext& ctx) {
  std::string s = f.reproduced ? "Reproduced" : "Not reproduced";
  s += ": " + std::to_string(f.holding()) + " of " + std::to_string(f.judged()) +
       " controller/direction pairs track better along motor 2 than along motor 3";
  if (known(ctx.motor2.c) && known(ctx.motor3.c)) {
    const bool m3_larger = ctx.motor3.c > ctx.motor2.c && ctx.motor3.tau_s > ctx.motor2.tau_s;
    s += "; the plant's friction ratios motor 3 / motor 2: c " + num(ctx.motor3.c / ctx.motor2.c, 2) + ", tau_s " +
         num(ctx.motor3.tau_s / ctx.motor2.tau_s, 2) + ", b " + num(ctx.motor3.b / ctx.motor2.b, 2) + " (asymmetry " +
         num(ctx.motor2.asym, 2) + " vs " + num(ctx.motor3.asym, 2) + ")" +
         (m3_larger ? ": motor 3 has the larger Coulomb and breakaway friction"
                    : ": motor 3 does not have both the larger Coulomb and the larger breakaway friction");
  }
  s += ".";
  return s;
}

std::string explain_tracking(const Finding& f, const std::vector<RunResult>& runs, Reference ref, double bw,
                             const ExplainContext& ctx) {
  const std::string id = f.id.substr(0, 2);
  if (!f.evaluated) return "Not evaluated: runs missing.";
  if (id == "F1") return explain_f1(f, runs, ref, bw, ctx);
  if (id == "F2") return explain_f2(f, runs, ref, bw, ctx);
  if (id == "F3") return explain_f3(f, runs, ref, bw, ctx);
  if (id == "F4") return explain_f4(f, runs, ref, bw, ctx);
  if (id == "F5") return explain_f5(f, ctx);
  return {};
}

std::string explain_p(const Finding& f, const FrictionVsDobResult& fvd, const ExplainContext& ctx) {
  if (!f.evaluated) return "Not evaluated: case missing.";
  std::string s = f.reproduced ? "Reproduced. " : "Not reproduced. ";
  auto ratios = [](const FrictionVsDobCase& k) {
    std::string r;
    for (const auto& m : k.motors) {
      r += (r.empty() ? "" : ", ") + std::string("motor ") + std::to_string(m.motor) + " DOB/friction RMS " +
           (m.friction_rms_nm > kZeroTorque_nm ? num(m.dob_rms_nm / m.friction_rms_nm, 2) : std::string("inf"));
    }
    return r;
  };
  if (f.id == "P1") {
    const auto* k = fvd.find(FvdCase::external_torque);
    if (k == nullptr) return s;
    s += "The hand (k " + num(k->spec.hand_stiffness_nm_per_rad, 0) + " N m/rad, d " +
         num(k->spec.hand_damping_nms_per_rad, 2) + " N m s/rad, " + num(k->spec.hand_amplitude_deg, 1) + " deg at " +
         num(k->spec.hand_frequency_hz, 2) + " Hz) moves the finger by " + num(k->motion_peak_deg, 2) + " deg (" +
         pct(k->motion_peak_deg, k->spec.hand_amplitude_deg) + " of its motion), pushing with up to " +
         num(k->hand_torque_peak_nm, 2) + " N m (RMS " + num(k->hand_torque_rms_nm, 2) + ") about flexion";
    if (known(ctx.drive_torque_nm)) s += " against the drive's 2 x " + num(ctx.drive_torque_nm, 1) + " N m";
    s += ". A flexion torque reaches each base motor halved (J^T): ~" + num(k->hand_torque_rms_nm / 2, 2) +
         " N m RMS per motor, and the torque DOB estimates it as disturbance: DOB RMS " +
         num(k->motors[0].dob_rms_nm, 2) + " / " + num(k->motors[1].dob_rms_nm, 2) +
         " N m (motors 2/3) against the friction module's " + num(k->motors[0].friction_rms_nm, 3) + " / " +
         num(k->motors[1].friction_rms_nm, 3) + " N m, which models friction only (motor speeds RMS " +
         num(k->motors[0].speed_rms_rad_s, 3) + " / " + num(k->motors[1].speed_rms_rad_s, 3) + " rad/s";
    if (known(ctx.fc_v_full)) s += ", full Coulomb compensation from " + num(ctx.fc_v_full, 2) + " rad/s";
    s += "). Similar magnitudes need the hand's torque per motor to be of the order of the friction (c2 " +
         num(ctx.motor2.c, 3) + ", c3 " + num(ctx.motor3.c, 3) +
         " N m), i.e. a hand that pushes no harder than the friction: then the drive holds the finger.";
    if (const auto* soft = fvd.find(FvdCase::external_torque_soft_hand); soft != nullptr) {
      bool soft_similar = true;
      for (const auto& m : soft->motors) {
        soft_similar = soft_similar && m.dob_rms_nm <= kSimilarRatio * m.friction_rms_nm &&
                       m.friction_rms_nm <= kSimilarRatio * m.dob_rms_nm;
      }
      s += " With a " + num(soft->spec.hand_stiffness_nm_per_rad, 0) + " N m/rad grip the finger moves only " +
           num(soft->motion_peak_deg, 3) + " deg (hand torque peak " + num(soft->hand_torque_peak_nm, 2) +
           " N m is held by the FRS loop), friction module RMS " + num(soft->motors[0].friction_rms_nm, 4) + " / " +
           num(soft->motors[1].friction_rms_nm, 4) + " vs DOB " + num(soft->motors[0].dob_rms_nm, 2) + " / " +
           num(soft->motors[1].dob_rms_nm, 2) + " N m: " + (soft_similar ? "similar" : "not similar") + ".";
    }
    return s;
  }
  if (f.id == "P2") {
    if (const auto* k = fvd.find(FvdCase::step10); k != nullptr) {
      s += "The step's breakaway makes the torque DOB pile up (peaks " + num(k->motors[0].dob_peak_nm, 2) + " / " +
           num(k->motors[1].dob_peak_nm, 2) + " N m) while FC is limited to tau_max (peaks " +
           num(k->motors[0].friction_peak_nm, 2) + " / " + num(k->motors[1].friction_peak_nm, 2) + " N m); " +
           ratios(*k) + ".";
    }
    return s;
  }
  if (f.id == "P3") {
    const auto* on = fvd.find(FvdCase::blended10);
    const auto* off = fvd.find(FvdCase::fc_off_blended10);
    if (on == nullptr) return s;
    s += ratios(*on) + " over t >= move start; during the move (" + num(on->spec.blended_duration_s, 1) +
         " s) friction module " + num(on->motors[0].friction_rms_motion_nm, 3) + " / " +
         num(on->motors[1].friction_rms_motion_nm, 3) + " vs DOB " + num(on->motors[0].dob_rms_motion_nm, 3) + " / " +
         num(on->motors[1].dob_rms_motion_nm, 3) + " N m RMS (motors 2/3).";
    if (off != nullptr) {
      bool same = true;
      for (std::size_t i = 0; i < 2; ++i) {
        const double a = off->motors[i].dob_rms_nm;
        const double b = on->motors[i].dob_rms_nm;
        same = same && std::abs(a - b) <= kSameRel * std::max(a, b);
      }
      s += " With FC off the DOB's RMS is " + num(off->motors[0].dob_rms_nm, 3) + " / " +
           num(off->motors[1].dob_rms_nm, 3) + " vs " + num(on->motors[0].dob_rms_nm, 3) + " / " +
           num(on->motors[1].dob_rms_nm, 3) + " N m with FC on: " +
           (same ? "within " + num(kSameRel * 100, 0) +
                       " % on both motors, so the observed torque DOB estimates the plant's whole friction, not a "
                       "residual left by FC."
                 : "not within " + num(kSameRel * 100, 0) + " % on both motors.");
    }
    return s;
  }
  if (f.id == "P4") {
    for (const FvdCase c : {FvdCase::fc_off_step10, FvdCase::fc_off_blended10}) {
      if (const auto* k = fvd.find(c); k != nullptr) s += std::string(to_string(c)) + ": " + ratios(*k) + ". ";
    }
    s += "With FC off nothing compensates the friction in tau_cmd, and the DOB sees all of it.";
    return s;
  }
  return s;
}

}  // namespace

ExplainContext make_explain_context(const nlohmann::json& plant, const control::FingerControllerConfig& base,
                                    const control::BandwidthTuning& tuning, std::vector<RunResult> sweep) {
  ExplainContext c;
  auto value = [&](std::initializer_list<const char*> keys) {
    const nlohmann::json* j = &plant;
    for (const char* k : keys) {
      if (!j->is_object() || !j->contains(k)) return ExplainContext::kNaN;
      j = &(*j)[k];
    }
    if (j->is_object() && j->contains("value")) j = &(*j)["value"];
    return j->is_number() ? j->get<double>() : ExplainContext::kNaN;
  };
  auto motor = [&](const char* name) {
    ExplainContext::MotorFriction m;
    m.b = value({"friction", name, "b"});
    m.c = value({"friction", name, "c"});
    m.tau_s = value({"friction", name, "tau_s"});
    m.asym = value({"friction", name, "asym"});
    return m;
  };
  c.motor2 = motor("motor2");
  c.motor3 = motor("motor3");
  c.counts_per_rev = value({"sensors", "counts_per_rev"});
  c.drive_torque_nm = value({"actuator", "kt"}) * value({"actuator", "pwm_max"});
  c.nominal_inertia = static_cast<double>(base.frs_base.nominal_inertia_2);
  c.dob_ratio = static_cast<double>(tuning.dob_ratio);
  c.dob_max_rad_s = static_cast<double>(tuning.dob_max);
  c.fc_v_dead = static_cast<double>(base.friction[1].v_dead);
  c.fc_v_full = static_cast<double>(base.friction[1].v_full);
  c.fc_error_window = static_cast<double>(base.friction[1].error_window);
  c.pd_fc_v_dead = c.fc_v_dead;
  c.pd_fc_error_window = c.fc_error_window;
  c.sweep = std::move(sweep);
  return c;
}

std::vector<SweepFindingRow> evaluate_sweep_findings(const std::vector<RunResult>& sweep) {
  std::vector<SweepFindingRow> rows;
  const std::vector<double> bws = bandwidths_of(sweep);
  for (const std::string id : {"F1", "F2", "F3"}) {
    for (const Direction d : {Direction::a, Direction::c}) {
      SweepFindingRow row;
      row.id = id;
      row.direction = d;
      for (const double bw : bws) {
        Ctx x{sweep, Reference::step, bw};
        x.dirs = {d};
        Finding f = id == "F1" ? f1(x) : (id == "F2" ? f2(x) : f3(x));
        f.id = id;
        row.cells.push_back({bw, std::move(f)});
      }
      if (std::any_of(row.cells.begin(), row.cells.end(),
                      [](const SweepFindingCell& c) { return c.finding.evaluated; })) {
        rows.push_back(std::move(row));
      }
    }
  }
  return rows;
}

std::vector<std::string> sweep_analysis(const ExplainContext& ctx) {
  std::vector<std::string> out;
  const std::vector<double> bws = bandwidths_of(ctx.sweep);
  for (const Direction d : {Direction::a, Direction::c}) {
    for (const double bw : bws) {
      std::vector<const RunResult*> rs;
      for (const Controller c : kAllControllers) {
        if (const RunResult* r = in_sweep(ctx, c, d, bw); r != nullptr) rs.push_back(r);
      }
      if (rs.size() < 2) continue;
      auto winner = [&](double RunMetrics::*m, const char* what, int digits) {
        std::vector<const RunResult*> v = rs;
        std::sort(v.begin(), v.end(),
                  [&](const RunResult* a, const RunResult* b) { return a->metrics.*m < b->metrics.*m; });
        const double best = v[0]->metrics.*m;
        const double next = v[1]->metrics.*m;
        return std::string(what) + ": **" + std::string(to_string(v[0]->spec.controller)) + "** " + num(best, digits) +
               " deg, ahead of " + std::string(to_string(v[1]->spec.controller)) + " " + num(next, digits) + " by " +
               num(next - best, digits) + " deg (" + (next > 0 ? num(100.0 * (next - best) / next, 0) : "0") + " %)";
      };
      std::string s = "**" + std::string(to_string(d)) + ", " + num(bw, 0) +
                      " rad/s**: " + winner(&RunMetrics::rms_error_deg, "lowest RMS error", 3) + "; " +
                      winner(&RunMetrics::cross_axis_peak_deg, "lowest cross peak", 3) + ". Why: ";
      const RunResult* pd = in_sweep(ctx, Controller::pd, d, bw);
      const RunResult* frs = in_sweep(ctx, Controller::frs, d, bw);
      const RunResult* frs_fc = in_sweep(ctx, Controller::frs_fc, d, bw);
      const double amp = rs[0]->spec.amplitude_deg;
      s += stiffness_vs_stiction(ctx, d, amp, bw);
      if (pd != nullptr) {
        const std::string pse = pd_static_error(ctx, d, bw, pd->metrics.steady_state_error_deg, amp);
        if (!pse.empty()) s += "; " + pse;
        if (pd->metrics.cross_axis_peak_deg < 1e-3 && pd->metrics.steady_state_error_deg > 0.9 * amp) {
          s += "; PD's zero cross peak is no merit: nothing moved";
        }
      }
      if (frs != nullptr) s += "; " + frs_integral(ctx, bw, frs->metrics.steady_state_error_deg);
      if (frs != nullptr && frs_fc != nullptr) {
        s += "; FC changes FRS's RMS by " + rel_change(frs->metrics.rms_error_deg, frs_fc->metrics.rms_error_deg) +
             " and its cross peak by " +
             rel_change(frs->metrics.cross_axis_peak_deg, frs_fc->metrics.cross_axis_peak_deg) +
             " (the observer's integral action trades the static error against stick-slip hunting: FRS+FC "
             "steady-state " +
             num(frs_fc->metrics.steady_state_error_deg, 4) + " deg)";
      }
      s += ".";
      out.push_back(std::move(s));
    }
  }
  return out;
}

std::vector<Finding> evaluate_findings(const std::vector<RunResult>& runs, const FrictionVsDobResult& fvd,
                                       double bandwidth_rad_s, const ExplainContext& ctx) {
  std::vector<Finding> out = evaluate_tracking_findings(runs, Reference::step, bandwidth_rad_s);
  for (Finding& f : out) f.explanation = explain_tracking(f, runs, Reference::step, bandwidth_rad_s, ctx);
  std::vector<Finding> blended = evaluate_tracking_findings(runs, Reference::blended, bandwidth_rad_s);
  for (Finding& f : blended) f.explanation = explain_tracking(f, runs, Reference::blended, bandwidth_rad_s, ctx);
  {
    Checks ch;
    std::string why;
    for (const Finding& f : blended) {
      if (!f.evaluated) {
        ch.missing(f.id + ": " + f.evidence());
      } else {
        ch.check(f.reproduced, f.id + " (" + f.statement + "): " + f.evidence(),
                 {{"holding", static_cast<double>(f.holding())}, {"judged", static_cast<double>(f.judged())}});
        if (!f.reproduced) why += (why.empty() ? "" : " ") + f.id + ": " + f.explanation;
      }
    }
    Finding f6 = ch.finish("F6", "the same (F1-F5) holds for blended trajectories");
    f6.explanation = f6.reproduced
                         ? "Reproduced: F1b-F5b all hold."
                         : (f6.evaluated ? "Not reproduced because of the blended sub-findings that fail. " + why
                                         : "Not evaluated: runs missing.");
    out.push_back(std::move(f6));
  }
  for (Finding& f : evaluate_friction_vs_dob(fvd)) {
    f.explanation = explain_p(f, fvd, ctx);
    out.push_back(std::move(f));
  }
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
    out.push_back(
        ch.finish("R1", "FRS+FC, float, all 8 directions and both references: steady-state error <= 0.05 deg"));
  }
  {
    Checks ch;
    const Ctx x{runs, Reference::step, bw};
    for (const Direction d : {Direction::a, Direction::b, Direction::c, Direction::d}) {
      const RunResult* k = x.get(Controller::frs_fc, d, ch);
      if (k == nullptr) continue;
      const double bound = kCrossPeakBoundFraction * k->spec.amplitude_deg;
      ch.check(k->metrics.cross_axis_peak_deg <= bound, std::string(to_string(d)) + ": peak cross-axis " +
                                                            num(k->metrics.cross_axis_peak_deg) + " <= " + num(bound) +
                                                            " deg (5 % of the step)");
    }
    out.push_back(ch.finish("R2",
                            "FRS+FC, float, pure flexion/extension/abduction/adduction steps: peak cross-axis "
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
        const double a = f->metrics.rms_error_deg;
        const double b = p->metrics.rms_error_deg;
        const bool win = a < b;
        if (win) ++wins;
        ch.check(win, std::string(to_string(d)) + " " + std::string(to_string(r)) + ": frs_fc " + num(a) +
                          (win ? " < " : " >= ") + "pd_fc " + num(b) + " deg, ratio frs_fc/pd_fc " +
                          (b > 0 ? num(a / b, 3) : std::string("n/a")) + (win ? "" : " (FRS+FC does not win)"));
      }
    }
    ch.note("frs_fc lower RMS in " + std::to_string(wins) + " of " + std::to_string(total) + " runs");
    out.push_back(ch.finish("R3",
                            "at the default bandwidth, FRS+FC has a lower RMS tracking error than the fair PD+FC "
                            "(its compensator chosen by the search) on every direction and both references"));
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
            ch.check(false, run_name(fx.spec) + " " + t.name + ": fixed " + num(b, 4) + " vs float " + num(a, 4) + " " +
                                t.unit + " (tolerance " + num(tol, 4) + ")");
          }
        }
      }
    }
    if (compared == 0) ch.missing("no fixed-point runs");
    if (failures > 12) ch.check(false, std::to_string(failures - 12) + " more metric(s) outside tolerance");
    ch.note(std::to_string(compared) + " fixed/float pairs compared, " + std::to_string(failures) +
            " metric(s) outside max(5 %, 0.02 deg | 0.001 s | 0.4 %)");
    out.push_back(ch.finish("R4",
                            "the Q-format build gives metrics within 5 % (or 0.02 deg, whichever is larger) of "
                            "the float build on every run"));
  }
  return out;
}

}  // namespace phalanx::experiment
