#pragma once
// The application's Io (firmware/app/io.hpp) over the simulated finger: the
// plant (phalanx::sim::FingerPlant) stands in for motors and sensors. One
// class for every board that runs the plant in the loop: host_sim on Linux
// and the emulated boards, where it is compiled into the image (no heap, no
// exceptions).
//
//   sample()            the plant's sensors as sampled at the end of its last
//                       step, through the fault injection below
//   write_pwm(duty)     latches the duties, bridges on
//   disable_outputs()   duties 0, bridges off (the plant sees pwm = 0)
//   now_us()            simulated time: one loop period per advance()
//   set_loop_period_us  the period the plant is stepped by; also passed to
//                       the board's loop clock through the optional listener,
//                       so both follow the application's LoopConfig
//   advance()           (board side, once per cycle after on_control) one
//                       loop period of the plant with what was latched
//
// Fault injection (tests): freeze a position reading, offset positions,
// torques or temperatures as the firmware sees them (the plant's truth is
// unaffected).
#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "board/sim/finger_plant.hpp"
#include "control/finger/finger_types.hpp"
#include "firmware/app/io.hpp"

namespace phalanx::sim {

struct InjectedFaults {
  std::array<bool, 3> freeze_position{};                         // hold motor j's position reading
  Eigen::Vector3d position_offset = Eigen::Vector3d::Zero();     // rad, motor positions
  Eigen::Vector3d torque_offset = Eigen::Vector3d::Zero();       // N m, joint torque readings
  Eigen::Vector3d temperature_offset = Eigen::Vector3d::Zero();  // K, temperature readings
};

template <typename Scalar>
class PlantIo {
 public:
  using Vec3 = control::Vec3<Scalar>;
  using PeriodListener = void (*)(std::uint32_t period_us);

  PlantIo(FingerPlant& plant, std::uint32_t period_us, PeriodListener listener = nullptr)
      : plant_(plant), period_us_(period_us), listener_(listener) {}
  PlantIo(const PlantIo&) = delete;
  PlantIo& operator=(const PlantIo&) = delete;

  // ---- Io (called by the application) ---------------------------------------
  firmware::RawSensors<Scalar> sample() {
    const Sensors& s = plant_.sense();
    Eigen::Vector3d q = s.q + faults_.position_offset;
    for (int j = 0; j < 3; ++j) {
      if (faults_.freeze_position[static_cast<std::size_t>(j)]) q(j) = last_q_(j);
    }
    last_q_ = q;
    firmware::RawSensors<Scalar> r;
    r.m.q = to_scalar(q);
    r.m.qdot = to_scalar(s.qdot);
    r.m.tau_joint = to_scalar(s.tau_joint + faults_.torque_offset);
    r.temperature = to_scalar(s.temperature + faults_.temperature_offset);
    ++samples_;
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

  // ---- board side -------------------------------------------------------------
  void advance() {
    plant_.step(enabled_ ? duty_ : Eigen::Vector3d::Zero(), static_cast<double>(period_us_) * 1.0e-6);
    time_us_ += period_us_;
    ++cycles_;
  }

  [[nodiscard]] InjectedFaults& faults() { return faults_; }
  [[nodiscard]] bool outputs_enabled() const { return enabled_; }
  [[nodiscard]] const Eigen::Vector3d& duty() const { return duty_; }
  [[nodiscard]] std::uint32_t period_us() const { return period_us_; }
  [[nodiscard]] std::uint64_t time_us() const { return time_us_; }
  [[nodiscard]] std::uint64_t cycles() const { return cycles_; }
  [[nodiscard]] std::uint64_t samples() const { return samples_; }

 private:
  static Vec3 to_scalar(const Eigen::Vector3d& v) { return Vec3(Scalar(v(0)), Scalar(v(1)), Scalar(v(2))); }

  FingerPlant& plant_;
  std::uint32_t period_us_;
  PeriodListener listener_;
  std::uint64_t time_us_ = 0;
  std::uint64_t cycles_ = 0;
  std::uint64_t samples_ = 0;
  Eigen::Vector3d duty_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_q_ = Eigen::Vector3d::Zero();
  bool enabled_ = false;
  InjectedFaults faults_{};
};

}  // namespace phalanx::sim
