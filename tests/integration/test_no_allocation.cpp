// 100 000 finger-controller steps (FRS + FC, admittance on, limits) against
// the simulated thumb, with every heap allocation counted: operator new and
// malloc are hooked (tests/support/allocation_counter), and Eigen's runtime
// no-malloc switch is off for the loop, so an Eigen temporary on the heap
// would assert. Both scalars.
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "board/sim/finger_plant_host.hpp"
#include "control/finger/bandwidth_tuning.hpp"
#include "control/finger/finger_controller.hpp"
#include "host_tools/experiment/closed_loop.hpp"
#include "tests/support/allocation_counter.hpp"

namespace {

using phalanx::fixed::Q16;
namespace control = phalanx::control;

template <typename T>
control::Vec3<T> to_t(const Eigen::Vector3d& v) {
  return control::Vec3<T>(T(v(0)), T(v(1)), T(v(2)));
}

template <typename T>
std::size_t allocations_in_steps(int steps) {
  control::FingerControllerConfig cfg = phalanx::experiment::thumb_controller_defaults();
  cfg = control::tune_for_bandwidth(cfg, control::BandwidthTuning{});
  cfg.kind = control::ControllerKind::frs;
  cfg.admittance.enabled = true;
  control::FingerController<T> controller;
  EXPECT_TRUE(controller.configure(cfg).ok());

  phalanx::sim::FingerPlant plant = phalanx::sim::make_plant(phalanx::sim::default_plant_params());
  plant.reset(Eigen::Vector3d(0.35, 0.0, 0.5));
  control::FingerMeasurement<T> m;
  control::FingerReference<T> ref;
  const double dt = static_cast<double>(cfg.sample_period);
  controller.reset(m);

  const std::size_t before = phalanx::test::allocation_count();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < steps; ++k) {
    // A reference that keeps every branch busy: moving, reversing, at rest.
    const double phase = static_cast<double>(k % 2000) / 2000.0;
    ref.theta = to_t<T>(Eigen::Vector3d(0.35 + 0.05 * phase, 0.05 * (phase - 0.5), 0.5 + 0.1 * phase));
    ref.theta_dot = to_t<T>(Eigen::Vector3d(0.05, 0.05, 0.1));
    const phalanx::sim::Sensors s = plant.sense();
    m.q = to_t<T>(s.q);
    m.qdot = to_t<T>(s.qdot);
    m.tau_joint = to_t<T>(s.tau_joint);
    const control::FingerCommand<T> cmd = controller.step(ref, m);
    plant.step(Eigen::Vector3d(static_cast<double>(cmd.pwm(0)), static_cast<double>(cmd.pwm(1)),
                               static_cast<double>(cmd.pwm(2))),
               dt);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  return phalanx::test::allocation_count() - before;
}

/// Keeps the compiler from eliding a new/delete or malloc/free pair.
void escape(void* p) { asm volatile("" : : "g"(p) : "memory"); }

TEST(NoAllocation, CounterSeesAnAllocation) {
  // The counter must be able to fail: one new is one allocation.
  const std::size_t before = phalanx::test::allocation_count();
  auto* p = new int(3);
  escape(p);
  delete p;
  EXPECT_GE(phalanx::test::allocation_count() - before, 1U);
}

TEST(NoAllocation, HundredThousandStepsFloat) { EXPECT_EQ(allocations_in_steps<float>(100000), 0U); }

TEST(NoAllocation, HundredThousandStepsQ16) { EXPECT_EQ(allocations_in_steps<Q16>(100000), 0U); }

TEST(NoAllocation, MallocIsCountedOutsideSanitizers) {
  if (!phalanx::test::counts_malloc()) GTEST_SKIP() << "a sanitizer owns malloc here; operator new is counted";
  const std::size_t before = phalanx::test::allocation_count();
  void* p = std::malloc(16);  // NOLINT: the point of the test
  escape(p);
  std::free(p);
  EXPECT_EQ(phalanx::test::allocation_count() - before, 1U);
}

}  // namespace
