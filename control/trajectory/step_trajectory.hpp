#pragma once
// Step reference: p0 before t0, p1 from t0 on (t >= t0); velocity and
// acceleration reported as 0 (the step's impulse is not fed forward).
// Times in s on the caller's clock; with Q15.16 keep that clock relative
// (it covers +-32768 s at 15 us resolution).
#include "control/trajectory/trajectory_sample.hpp"

namespace phalanx::control {

template <typename T>
class StepTrajectory {
 public:
  void start(T p0, T p1, T t0) {
    p0_ = p0;
    p1_ = p1;
    t0_ = t0;
  }

  [[nodiscard]] TrajectorySample<T> sample(T t) const { return TrajectorySample<T>{t0_ <= t ? p1_ : p0_, T(0), T(0)}; }

 private:
  T p0_ = T(0);
  T p1_ = T(0);
  T t0_ = T(0);
};

}  // namespace phalanx::control
