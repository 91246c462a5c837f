// The report's plots (gnuplot PNGs, see write_plots in id_report.hpp): the
// thesis's Fig 2.2/2.3 (torque against velocity with each model), Fig
// 5.3-5.6 (largest, smallest friction torque over the repetitions and
// their difference) and Fig 5.7/5.8 (commanded against estimated torque).
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "firmware/identify/identification.hpp"
#include "host_tools/identify/id_report.hpp"

namespace phalanx::host::identify {
namespace {

// Velocity range of the friction-spread plots, as in Fig 5.3-5.6 and the
// spread the report gives (friction_spread's default).
constexpr double kSpreadVelocity = 2.0;  // rad/s
constexpr int kSpreadSteps = 200;        // grid points per direction
// Gap between two runs on the time axis of the commanded/estimated plot:
// the runs are logged with repositioning between them, which is not logged.
constexpr double kRunGap = 0.05;  // s

bool write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  return static_cast<bool>(f);
}

bool gnuplot(const std::filesystem::path& script, const std::string& text) {
  if (!write_file(script, text)) return false;
  const std::string cmd = "gnuplot '" + script.string() + "' >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;  // NOLINT(concurrency-mt-unsafe,cert-env33-c)
}

std::string header(const std::filesystem::path& png, const char* xlabel, const char* ylabel) {
  std::ostringstream gp;
  gp << "set terminal pngcairo noenhanced size 900,600\nset output '" << png.string() << "'\nset xlabel '" << xlabel
     << "'\nset ylabel '" << ylabel << "'\nset key left top\nset grid\n";
  return gp.str();
}

/// The model written to the finger for this motor and repetition: thesis b
/// and c per direction, the inertia segment's I (the thesis's nominal I if
/// there is no inertia fit).
double estimate(const Fit& thesis, double inertia, double v, double a) {
  const double dry = v > 0.0 ? thesis.c_pos : (v < 0.0 ? -thesis.c_neg : 0.0);
  return inertia * a + thesis.b * v + dry;
}

bool torque_velocity(const std::filesystem::path& dir, const std::string& base, const MotorFit& m, const IdLog& log,
                     double kt) {
  const std::filesystem::path data = dir / (base + "_samples.dat");
  {
    std::ofstream f(data);
    for (std::size_t r = 0; r < log.runs.size() && r < firmware::kIdRuns; ++r) {
      const IdRun& run = log.runs[r];
      for (std::size_t i = 0; i < run.size; ++i) {
        f << log.velocity[run.begin + i] << " " << kt * log.duty[run.begin + i] << "\n";
      }
    }
  }
  std::ostringstream gp;
  gp << header(dir / (base + "_torque_velocity.png"), "velocity (rad/s)", "torque (N m)") << "set samples 1000\nplot '"
     << data.string() << "' using 1:2 with points pt 7 ps 0.3 title 'tau_est = kt u (measured)'";
  for (const Fit& f : m.fits) {
    if (f.routine == "inertia") continue;
    gp << ", " << f.b << "*x + " << f.c << "*sgn(x) with lines lw 2 title '" << f.routine << "'";
  }
  gp << "\n";
  return gnuplot(dir / (base + ".gp"), gp.str());
}

bool torque_time(const std::filesystem::path& dir, const std::string& base, const MotorFit& m, const IdLog& log,
                 double kt) {
  const Fit* thesis = m.find("thesis");
  if (thesis == nullptr) return true;
  const Fit* in = m.find("inertia");
  const double inertia = in != nullptr ? in->I : thesis->I;
  const std::filesystem::path data = dir / (base + "_torque_time.dat");
  {
    std::ofstream f(data);
    double t0 = 0.0;
    for (const IdRun& run : log.runs) {
      if (run.size == 0 || run.sample_period <= 0.0) continue;
      for (std::size_t i = 0; i < run.size; ++i) {
        // Central difference inside the run (one-sided at its ends), as the fits take it.
        const std::size_t lo = i == 0 ? 0 : i - 1;
        const std::size_t hi = i + 1 < run.size ? i + 1 : i;
        const double a = hi > lo ? (log.velocity[run.begin + hi] - log.velocity[run.begin + lo]) /
                                       (static_cast<double>(hi - lo) * run.sample_period)
                                 : 0.0;
        const double v = log.velocity[run.begin + i];
        f << t0 + static_cast<double>(i) * run.sample_period << " " << kt * log.duty[run.begin + i] << " "
          << estimate(*thesis, inertia, v, a) << "\n";
      }
      f << "\n";  // a break in the lines between runs
      t0 += static_cast<double>(run.size) * run.sample_period + kRunGap;
    }
  }
  std::ostringstream gp;
  gp << header(dir / (base + "_torque_time.png"), "logged time, runs end to end (s)", "torque (N m)") << "plot '"
     << data.string() << "' using 1:2 with lines lw 1 title 'commanded kt u', '' using 1:3 with lines lw 2 "
     << "title 'estimated I a + b v + c+/- sgn v'\n";
  return gnuplot(dir / (base + "_torque_time.gp"), gp.str());
}

bool friction_spread_plots(const std::filesystem::path& dir, const std::string& base, const IdentifyOutcome& o,
                           std::size_t k) {
  const std::filesystem::path data = dir / (base + "_friction_spread.dat");
  {
    std::ofstream f(data);
    for (int s = -kSpreadSteps; s <= kSpreadSteps; ++s) {
      if (s == 0) {
        f << "\n";  // the model jumps at v = 0
        continue;
      }
      const double v = kSpreadVelocity * static_cast<double>(s) / static_cast<double>(kSpreadSteps);
      double lo = std::numeric_limits<double>::infinity();
      double hi = -lo;
      for (const auto& rep : o.reps) {
        const Fit* t = rep[k].find("thesis");
        if (t == nullptr) continue;
        lo = std::min(lo, t->friction(v));
        hi = std::max(hi, t->friction(v));
      }
      if (hi >= lo) f << v << " " << hi << " " << lo << " " << hi - lo << "\n";
    }
  }
  const std::string reps = std::to_string(o.reps.size());
  std::ostringstream a;
  a << header(dir / (base + "_friction_minmax.png"), "velocity (rad/s)", "friction torque (N m)") << "plot '"
    << data.string() << "' using 1:2 with lines lw 2 title 'largest of " << reps
    << " repetitions', '' using 1:3 with lines lw 2 title 'smallest'\n";
  std::ostringstream b;
  b << header(dir / (base + "_friction_spread.png"), "velocity (rad/s)", "largest - smallest (N m)") << "plot '"
    << data.string() << "' using 1:4 with lines lw 2 title 'difference over " << reps << " repetitions'\n";
  return gnuplot(dir / (base + "_friction_minmax.gp"), a.str()) &&
         gnuplot(dir / (base + "_friction_spread.gp"), b.str());
}

}  // namespace

bool write_plots(const std::filesystem::path& dir, IdentifyOutcome& o, const std::vector<std::vector<IdLog>>& logs) {
  o.plots.clear();
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) return false;  // NOLINT(concurrency-mt-unsafe)
  if (o.reps.empty() || logs.empty()) return false;
  const std::vector<MotorFit>& last = o.reps.back();
  const std::vector<IdLog>& last_logs = logs.back();
  for (std::size_t k = 0; k < last.size() && k < last_logs.size(); ++k) {
    const std::string base = "motor" + std::to_string(last[k].motor);
    if (!torque_velocity(dir, base, last[k], last_logs[k], o.kt)) return false;
    o.plots.push_back(base + "_torque_velocity.png");
    if (!torque_time(dir, base, last[k], last_logs[k], o.kt)) return false;
    o.plots.push_back(base + "_torque_time.png");
    if (o.reps.size() > 1) {
      if (!friction_spread_plots(dir, base, o, k)) return false;
      o.plots.push_back(base + "_friction_minmax.png");
      o.plots.push_back(base + "_friction_spread.png");
    }
  }
  return true;
}

}  // namespace phalanx::host::identify
