#pragma once
// One sample of a one-dimensional reference trajectory.
namespace phalanx::control {

template <typename T>
struct TrajectorySample {
  T position = T(0);      // rad
  T velocity = T(0);      // rad/s
  T acceleration = T(0);  // rad/s^2
};

}  // namespace phalanx::control
