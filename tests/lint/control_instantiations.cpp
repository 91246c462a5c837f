// One translation unit that instantiates every control/ template with both
// scalars, so that clang-tidy (tests/lint) sees all of control/ at once.
#include "control/admittance/admittance.hpp"
#include "control/finger/bandwidth_tuning.hpp"
#include "control/finger/finger_controller.hpp"
#include "control/fixed/eigen_support.hpp"
#include "control/friction/friction_models.hpp"
#include "control/kinematics/finger_kinematics.hpp"
#include "control/trajectory/blended_trajectory.hpp"
#include "control/trajectory/step_trajectory.hpp"

template class phalanx::control::FingerController<float>;
template class phalanx::control::FingerController<phalanx::fixed::Q16>;
template class phalanx::control::BlendedTrajectory<float>;
template class phalanx::control::BlendedTrajectory<phalanx::fixed::Q16>;
template class phalanx::control::StepTrajectory<float>;
template class phalanx::control::StepTrajectory<phalanx::fixed::Q16>;
template class phalanx::control::FingerKinematics<float>;
template class phalanx::control::FingerKinematics<phalanx::fixed::Q16>;

namespace phalanx::lint {

float friction_models(float v) {
  using fixed::Q16;
  const Q16 s = control::stribeck(Q16(v), Q16(0.4F), Q16(0.3F), Q16(0.4F), Q16(10.0F));
  return control::stribeck_gaussian(v, 0.4F, 0.3F, 0.4F, 0.05F) + s.to_float();
}

}  // namespace phalanx::lint
