#pragma once
// The emulated boards' Io (firmware/app/io.hpp) with the simulated finger
// (phalanx::sim::FingerPlant, board/sim) compiled into the image in place of
// the motors: the target counterpart of board/host_sim/host_sim_io.hpp
// (without its fault injection), so that the same application runs
// against the same plant on the host and on the emulated boards.
//
//   sample()            the plant's sensors as sampled at the end of its last
//                       step (SysTick handler context)
//   write_pwm(duty)     latches the duties, bridges on (PendSV context)
//   disable_outputs()   duties 0, bridges off
//   now_us()            simulated time (one loop period per advance())
//   set_loop_period_us  the period the plant is stepped by; also passed to
//                       the loop clock (AppLoop::set_period_us), so both
//                       follow the application's LoopConfig
//   advance()           (board side, thread mode, after each control step)
//                       one loop period of the plant with what was latched
#include <cstdint>

#include <Eigen/Core>

#include "board/sim/finger_plant.hpp"
#include "control/finger/finger_types.hpp"
#include "firmware/app/io.hpp"

namespace phalanx::board {

template <typename Scalar>
class PlantIo {
 public:
  using Vec3 = control::Vec3<Scalar>;
  using PeriodListener = void (*)(std::uint32_t period_us);

  PlantIo(sim::FingerPlant& plant, std::uint32_t period_us, PeriodListener listener = nullptr)
      : plant_(plant), period_us_(period_us), listener_(listener) {}
  PlantIo(const PlantIo&) = delete;
  PlantIo& operator=(const PlantIo&) = delete;

  firmware::RawSensors<Scalar> sample() {
    const sim::Sensors& s = plant_.sense();
    firmware::RawSensors<Scalar> r;
    r.m.q = to_scalar(s.q);
    r.m.qdot = to_scalar(s.qdot);
    r.m.tau_joint = to_scalar(s.tau_joint);
    r.temperature = to_scalar(s.temperature);
    return r;
  }
  void write_pwm(const Vec3& duty) {
    for (int j = 0; j < 3; ++j) duty_(j) = static_cast<double>(duty(j));
    enabled_ = true;
  }
  void disable_outputs() {
    duty_.setZero();
    enabled_ = false;
  }
  [[nodiscard]] std::uint32_t now_us() const { return static_cast<std::uint32_t>(time_us_); }
  void set_loop_period_us(std::uint32_t us) {
    period_us_ = us;
    if (listener_ != nullptr) listener_(us);
  }

  // ---- board side ------------------------------------------------------------
  void advance() {
    plant_.step(enabled_ ? duty_ : Eigen::Vector3d::Zero(), static_cast<double>(period_us_) * 1.0e-6);
    time_us_ += period_us_;
  }
  [[nodiscard]] std::uint32_t period_us() const { return period_us_; }
  [[nodiscard]] std::uint64_t time_us() const { return time_us_; }
  [[nodiscard]] bool outputs_enabled() const { return enabled_; }

 private:
  static Vec3 to_scalar(const Eigen::Vector3d& v) { return Vec3(Scalar(v(0)), Scalar(v(1)), Scalar(v(2))); }

  sim::FingerPlant& plant_;
  std::uint32_t period_us_;
  PeriodListener listener_;
  std::uint64_t time_us_ = 0;
  Eigen::Vector3d duty_ = Eigen::Vector3d::Zero();
  bool enabled_ = false;
};

}  // namespace phalanx::board
