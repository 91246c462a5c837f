// The calibration's "what it must show" (issue 11) on simulated people with
// ground truth: held-out accuracy against the three-pose baseline over 30
// people, and convergence from 200 random starts for the three methods.
// The figures are printed (and recorded as test properties) for the notes.
#include <cstdio>

#include <gtest/gtest.h>

#include "host_tools/glove/calibration_study.hpp"

namespace phalanx::glove {
namespace {

constexpr std::size_t kPeople = 30;

/// People hold five within +-10 deg of 15 deg abduction: as little as 5 deg,
/// a handful of counts, so the baseline takes any visible change.
CalibrationConfig study_config() {
  CalibrationConfig c;
  c.min_change_counts = 1.0F;
  return c;
}

TEST(CalibrationStudy, HeldOutOpeningsBeatTheBaselineThreefoldWithin2mm) {
  const FixedPlacementKinematics kin = FixedPlacementKinematics::urdf_default();
  const AccuracyStudy s = run_accuracy_study(kPeople, 1, SyntheticConfig{}, study_config(), SolverConfig{}, kin);
  ASSERT_EQ(s.people.size(), kPeople);
  std::printf(
      "held-out over %zu people: calibrated RMS %.3f mm (max %.3f, worst person %.3f), "
      "baseline RMS %.3f mm (max %.3f), ratio %.3f\n",
      s.people.size(), s.calibrated_rms_mm, s.calibrated_max_mm, s.worst_person_rms_mm, s.baseline_rms_mm,
      s.baseline_max_mm, s.calibrated_rms_mm / s.baseline_rms_mm);
  for (const PersonResult& p : s.people) {
    std::printf("  seed %2llu scale %.3f: calibrated %.3f (max %.3f), baseline %.3f (max %.3f), %zu it, %s\n",
                static_cast<unsigned long long>(p.seed), p.scale, p.held_out.calibrated.rms_mm,
                p.held_out.calibrated.max_mm, p.held_out.baseline.rms_mm, p.held_out.baseline.max_mm,
                p.solve.iterations, p.solve.stop.c_str());
  }
  RecordProperty("calibrated_rms_um", static_cast<int>(s.calibrated_rms_mm * 1000.0));
  RecordProperty("baseline_rms_um", static_cast<int>(s.baseline_rms_mm * 1000.0));
  EXPECT_LE(s.calibrated_rms_mm, 2.0);
  EXPECT_LE(s.calibrated_rms_mm, s.baseline_rms_mm / 3.0);
}

// From 200 random starts (gains +-30 %, offsets +-15 deg around the
// baseline, 20 people): every FR run stops on step or error within 50
// iterations at the best minimum any method found for its person, never
// raises the merit and ends inside the joint ranges. About 9 s on one loaded
// core (three methods). With quartic wells of 0.5 mm (flat inside the widths)
// 11 of 200 ended in a worse local minimum; quadratic wells of 2 mm give the
// fit one basin around the baseline at 0.06 mm more held-out RMS.
TEST(CalibrationStudy, FletcherReevesConvergesFrom200RandomStarts) {
  const FixedPlacementKinematics kin = FixedPlacementKinematics::urdf_default();
  const ConvergenceStudy s =
      run_convergence_study(ConvergenceOptions{}, SyntheticConfig{}, study_config(), SolverConfig{}, kin);
  ASSERT_EQ(s.methods.size(), 3U);
  for (const MethodConvergence& m : s.methods) {
    std::printf(
        "%-20s %zu/%zu converged (%zu stopped, %zu reached the best minimum), %zu oscillating, %zu infeasible, "
        "iterations mean %.1f max %zu\n",
        method_name(m.method), m.converged, m.runs, m.stopped, m.reached_best, m.oscillating, m.infeasible,
        m.mean_iterations, m.max_iterations);
  }
  const MethodConvergence& fr = s.methods[0];
  RecordProperty("fr_converged", static_cast<int>(fr.converged));
  EXPECT_EQ(fr.runs, 200U);
  EXPECT_EQ(fr.converged, fr.runs);
  EXPECT_EQ(fr.oscillating, 0U);
  EXPECT_EQ(fr.infeasible, 0U);
  EXPECT_LE(fr.max_iterations, 50U);
}

}  // namespace
}  // namespace phalanx::glove
