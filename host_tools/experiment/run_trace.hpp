#pragma once
// What one closed-loop run records, sample by sample, at the control period.
// All vectors have the same length as t. Joint vectors are (abd, flex), motor
// vectors are (q1, q2, q3), on the output side of the gears.
#include <vector>

#include <Eigen/Core>

namespace phalanx::experiment {

struct RunTrace {
  double dt = 0;                                    // sample period (s)
  std::vector<double> t;                            // time of each sample (s)
  std::vector<Eigen::Vector2d> theta_ref;           // joint reference (abd, flex) (rad)
  std::vector<Eigen::Vector2d> theta;               // true joint angles (abd, flex) (rad)
  std::vector<Eigen::Vector3d> q;                   // motor positions (rad)
  std::vector<Eigen::Vector3d> tau_cmd;             // commanded motor torque after saturation (N m)
  std::vector<Eigen::Vector3d> tau_friction;        // friction-compensation module output (N m)
  std::vector<Eigen::Vector3d> tau_dob;             // torque-level DOB output (N m)
  std::vector<unsigned char> saturated;             // 1 if any output was limited at that sample
  Eigen::Vector2d start = Eigen::Vector2d::Zero();  // initial joint position (abd, flex) (rad)

  [[nodiscard]] std::size_t size() const { return t.size(); }
};

}  // namespace phalanx::experiment
