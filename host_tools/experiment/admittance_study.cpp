#include "host_tools/experiment/admittance_study.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "host_tools/experiment/metrics.hpp"
#include "host_tools/experiment/number_text.hpp"

namespace phalanx::experiment {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr double kPercent = 100.0;

std::string num(double v, int digits) { return fixed_text(v, digits); }

std::string gnum(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

RunSpec admittance_push_spec(const AdmittanceStudyOptions& o, double k, Scalar scalar) {
  RunSpec s;
  s.controller = Controller::frs_fc;
  s.direction = o.direction;
  s.reference = Reference::step;
  s.scalar = scalar;
  s.bandwidth_rad_s = o.bandwidth_rad_s;
  s.amplitude_deg = 0;  // the reference stays at the start
  s.duration_s = o.duration_s;
  s.move_start_s = o.move_start_s;
  s.scenario = Scenario::external_torque;
  s.hand_motion = HandMotion::push;
  s.hand_stiffness_nm_per_rad = o.hand_stiffness_nm_per_rad;
  s.hand_damping_nms_per_rad = o.hand_damping_nms_per_rad;
  s.hand_amplitude_deg = o.hand_amplitude_deg;
  s.hand_ramp_s = o.hand_ramp_s;
  s.hand_hold_s = o.hand_hold_s;
  s.admittance_stiffness_nm_per_rad = k;
  return s;
}

AdmittancePoint admittance_point(const AdmittanceStudyOptions& o, const RunSpec& spec, const RunTrace& tr) {
  if (const std::string why = check_trace(tr); !why.empty()) throw std::invalid_argument("malformed trace: " + why);
  if (tr.size() < 2) throw std::invalid_argument("trace too short");
  AdmittancePoint p;
  p.stiffness_nm_per_rad = spec.admittance_stiffness_nm_per_rad;
  p.scalar = spec.scalar;
  p.ran = true;
  const Eigen::Vector2d u = direction_unit(spec.direction);
  const double dt = tr.dt;
  const double hold_end = spec.move_start_s + spec.hand_ramp_s + spec.hand_hold_s;
  const double window_start = hold_end - o.hold_window_s;
  std::vector<double> x(tr.size());
  for (std::size_t k = 0; k < tr.size(); ++k) x[k] = u.dot(tr.theta[k] - tr.start);
  double w = 0;
  double sum_tau = 0;
  double sum_x = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    const double xdot = k > 0 ? (x[k] - x[k - 1]) / dt : 0.0;
    const double tau = hand_torque_nm(spec, tr.t[k], x[k], xdot);
    // The torque of sample k acts until sample k + 1 (the runner applies it
    // before the plant's step): its work is tau_k (x_{k+1} - x_k).
    if (k + 1 < tr.size()) w += tau * (x[k + 1] - x[k]);
    p.min_energy_j = std::min(p.min_energy_j, w);
    p.max_energy_j = std::max(p.max_energy_j, w);
    if (tr.t[k] >= window_start && tr.t[k] < hold_end) {
      sum_tau += tau;
      sum_x += x[k];
      ++n;
      p.saturated = p.saturated || tr.saturated[k] != 0;
    }
  }
  p.final_energy_j = w;
  if (n == 0) throw std::invalid_argument("the run ends before the hold window");
  const double x_mean = sum_x / static_cast<double>(n);
  p.hand_torque_nm = sum_tau / static_cast<double>(n);
  p.deflection_deg = x_mean * kRadToDeg;
  const double k = p.stiffness_nm_per_rad;
  p.ideal_deflection_deg = o.hand_stiffness_nm_per_rad / (o.hand_stiffness_nm_per_rad + k) * o.hand_amplitude_deg;
  p.realised_stiffness_nm_per_rad = x_mean != 0 ? p.hand_torque_nm / x_mean : std::nan("");
  p.stiffness_error_pct = (p.realised_stiffness_nm_per_rad / k - 1.0) * kPercent;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    if (tr.t[i] >= window_start && tr.t[i] < hold_end) {
      p.hold_ripple_deg = std::max(p.hold_ripple_deg, std::abs(x[i] - x_mean) * kRadToDeg);
    }
  }
  p.final_deflection_deg = std::abs(x.back()) * kRadToDeg;
  const double ripple_bound = std::max(o.ripple_fraction * std::abs(p.deflection_deg), o.ripple_floor_deg);
  p.stable = std::isfinite(p.deflection_deg) && p.hold_ripple_deg <= ripple_bound &&
             p.final_deflection_deg <= o.return_tolerance_deg;
  p.passive = p.min_energy_j >= -o.passivity_fraction * p.max_energy_j;
  return p;
}

void find_admittance_range(AdmittanceStudy& s) {
  s.range_found = false;
  const auto good = [](const AdmittancePoint& p) { return p.ran && p.stable && p.passive && !p.saturated; };
  std::size_t centre = s.sweep.size();
  double best = 0;
  for (std::size_t i = 0; i < s.sweep.size(); ++i) {
    const double d = std::abs(std::log(s.sweep[i].stiffness_nm_per_rad / s.options.default_stiffness_nm_per_rad));
    if (centre == s.sweep.size() || d < best) {
      centre = i;
      best = d;
    }
  }
  if (centre == s.sweep.size() || !good(s.sweep[centre])) return;
  std::size_t lo = centre;
  std::size_t hi = centre;
  while (lo > 0 && good(s.sweep[lo - 1])) --lo;
  while (hi + 1 < s.sweep.size() && good(s.sweep[hi + 1])) ++hi;
  s.range_found = true;
  s.range_min_nm_per_rad = s.sweep[lo].stiffness_nm_per_rad;
  s.range_max_nm_per_rad = s.sweep[hi].stiffness_nm_per_rad;
  s.worst_error_in_range_pct = 0;
  for (std::size_t i = lo; i <= hi; ++i) {
    s.worst_error_in_range_pct = std::max(s.worst_error_in_range_pct, std::abs(s.sweep[i].stiffness_error_pct));
  }
}

AdmittanceStudy run_admittance_study(const AdmittanceStudyOptions& o,
                                     const std::function<RunTrace(const RunSpec&)>& runner, unsigned threads,
                                     double torque_noise_std_nm) {
  AdmittanceStudy s;
  s.options = o;
  s.torque_noise_std_nm = torque_noise_std_nm;
  std::vector<double> ks = o.stiffness_nm_per_rad;
  std::sort(ks.begin(), ks.end());
  std::vector<RunSpec> specs;
  for (const double k : ks) {
    if (!(k > 0)) throw std::invalid_argument("admittance study: every stiffness must be positive");
    specs.push_back(admittance_push_spec(o, k, Scalar::float32));
  }
  specs.push_back(admittance_push_spec(o, o.default_stiffness_nm_per_rad, Scalar::fixed));
  std::vector<AdmittancePoint> points(specs.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= specs.size()) return;
      try {
        points[i] = admittance_point(o, specs[i], runner(specs[i]));
      } catch (const std::exception& e) {
        points[i].stiffness_nm_per_rad = specs[i].admittance_stiffness_nm_per_rad;
        points[i].scalar = specs[i].scalar;
        points[i].error = e.what();
      }
    }
  };
  std::vector<std::thread> pool;
  const unsigned n = std::max(1U, std::min<unsigned>(threads, static_cast<unsigned>(specs.size())));
  pool.reserve(n);
  for (unsigned k = 0; k < n; ++k) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  s.push_fixed = points.back();
  points.pop_back();
  s.sweep = std::move(points);
  find_admittance_range(s);
  return s;
}

nlohmann::ordered_json to_json(const AdmittanceStudy& s) {
  const auto point = [](const AdmittancePoint& p) {
    nlohmann::ordered_json j;
    j["stiffness_nm_per_rad"] = p.stiffness_nm_per_rad;
    j["scalar"] = std::string(to_string(p.scalar));
    j["ran"] = p.ran;
    if (!p.error.empty()) j["error"] = p.error;
    const auto v = [](double x) { return std::isnan(x) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(x); };
    j["deflection_deg"] = v(p.deflection_deg);
    j["ideal_deflection_deg"] = v(p.ideal_deflection_deg);
    j["hand_torque_nm"] = v(p.hand_torque_nm);
    j["realised_stiffness_nm_per_rad"] = v(p.realised_stiffness_nm_per_rad);
    j["stiffness_error_pct"] = v(p.stiffness_error_pct);
    j["hold_ripple_deg"] = v(p.hold_ripple_deg);
    j["final_deflection_deg"] = v(p.final_deflection_deg);
    j["min_energy_j"] = p.min_energy_j;
    j["max_energy_j"] = p.max_energy_j;
    j["final_energy_j"] = p.final_energy_j;
    j["saturated"] = p.saturated;
    j["stable"] = p.stable;
    j["passive"] = p.passive;
    return j;
  };
  nlohmann::ordered_json j;
  const AdmittanceStudyOptions& o = s.options;
  j["criteria"] = {{"hand_stiffness_nm_per_rad", o.hand_stiffness_nm_per_rad},
                   {"hand_damping_nms_per_rad", o.hand_damping_nms_per_rad},
                   {"hand_amplitude_deg", o.hand_amplitude_deg},
                   {"hand_ramp_s", o.hand_ramp_s},
                   {"hand_hold_s", o.hand_hold_s},
                   {"hold_window_s", o.hold_window_s},
                   {"ripple_fraction", o.ripple_fraction},
                   {"ripple_floor_deg", o.ripple_floor_deg},
                   {"return_tolerance_deg", o.return_tolerance_deg},
                   {"passivity_fraction", o.passivity_fraction},
                   {"torque_noise_std_nm", s.torque_noise_std_nm}};
  j["range_found"] = s.range_found;
  j["range_min_nm_per_rad"] = s.range_min_nm_per_rad;
  j["range_max_nm_per_rad"] = s.range_max_nm_per_rad;
  j["worst_error_in_range_pct"] = s.worst_error_in_range_pct;
  nlohmann::ordered_json sw = nlohmann::ordered_json::array();
  for (const AdmittancePoint& p : s.sweep) sw.push_back(point(p));
  j["sweep"] = sw;
  j["push_fixed"] = point(s.push_fixed);
  return j;
}

std::string admittance_markdown(const AdmittanceStudy& s) {
  const AdmittanceStudyOptions& o = s.options;
  std::string m = "## Admittance in closed loop (SPEC §4, issue 9)\n\n";
  m += "FRS+FC with the admittance on at stiffness k on every joint, the joint torque sensor noise on (" +
       num(s.torque_noise_std_nm, 4) + " N m std). A hand grips the finger along direction " +
       std::string(to_string(o.direction)) + " (spring " + gnum(o.hand_stiffness_nm_per_rad) + " N m/rad, damper " +
       gnum(o.hand_damping_nms_per_rad) + " N m s/rad) and pushes it " + gnum(o.hand_amplitude_deg) + " deg (" +
       gnum(o.hand_ramp_s) + " s raised-cosine ramp), holds " + gnum(o.hand_hold_s) +
       " s and releases. Realised stiffness = mean hand torque / mean deflection over the last " +
       gnum(o.hold_window_s) + " s of the hold. Stable: the deflection stays within max(" +
       gnum(o.ripple_fraction * kPercent) + " % of itself, " + gnum(o.ripple_floor_deg) +
       " deg) of its mean in that window and returns within " + gnum(o.return_tolerance_deg) +
       " deg of the start after the release. Passive: the hand's work on the finger W(t) never falls below -" +
       gnum(o.passivity_fraction * kPercent) +
       " % of its largest value (a passive port from rest cannot return "
       "more energy than it took). Criteria and sweep: `host_tools/experiment/admittance_study.hpp`.\n\n";
  if (s.range_found) {
    m += "**Stable, passive and unsaturated for k = " + gnum(s.range_min_nm_per_rad) + " .. " +
         gnum(s.range_max_nm_per_rad) + " N m/rad** (the sweep's contiguous range around the default " +
         gnum(o.default_stiffness_nm_per_rad) + " N m/rad); largest |realised - set| inside it " +
         num(s.worst_error_in_range_pct, 1) + " %.\n\n";
  } else {
    m += "**No stable, passive range** around the default stiffness " + gnum(o.default_stiffness_nm_per_rad) +
         " N m/rad on this sweep.\n\n";
  }
  m += "| k (N m/rad) | deflection (deg) | ideal (deg) | hand torque (N m) | realised k | error (%) | ripple (deg) | "
       "back to (deg) | min W (mJ) | max W (mJ) | W end (mJ) | saturated | stable | passive |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  constexpr double kMilli = 1000.0;
  const auto row = [&](const AdmittancePoint& p, const std::string& label) {
    if (!p.ran) return "| " + label + " | failed: " + p.error + " |||||||||||||\n";
    return "| " + label + " | " + num(p.deflection_deg, 3) + " | " + num(p.ideal_deflection_deg, 3) + " | " +
           num(p.hand_torque_nm, 4) + " | " + num(p.realised_stiffness_nm_per_rad, 3) + " | " +
           num(p.stiffness_error_pct, 1) + " | " + num(p.hold_ripple_deg, 3) + " | " + num(p.final_deflection_deg, 3) +
           " | " + num(p.min_energy_j * kMilli, 3) + " | " + num(p.max_energy_j * kMilli, 3) + " | " +
           num(p.final_energy_j * kMilli, 3) + " | " + (p.saturated ? "yes" : "no") + " | " +
           (p.stable ? "yes" : "**no**") + " | " + (p.passive ? "yes" : "**no**") + " |\n";
  };
  for (const AdmittancePoint& p : s.sweep) m += row(p, gnum(p.stiffness_nm_per_rad));
  m += row(s.push_fixed, gnum(s.push_fixed.stiffness_nm_per_rad) + " (Q16)");
  m += "\nThe external push at the default stiffness is the row k = " + gnum(o.default_stiffness_nm_per_rad) +
       " (float) and its Q16 twin.\n";
  return m;
}

}  // namespace phalanx::experiment
