#pragma once
// Configure-time helper (private to control/'s algorithm units): does a float
// coefficient survive the conversion to the scalar T closely enough?
//
// For float the answer is always yes. For Q15.16 a coefficient must lie
// within +-32768 and have enough raw steps to be resolved: a relative
// tolerance of 2e-3 means a magnitude of at least 250 * 2^-16 = 0.0038.
// Units call this in configure() and refuse a Config whose coefficients would
// silently degrade in a fixed-point build (the float build accepts it).
#include <type_traits>

#include "control/scalar/math.hpp"

namespace phalanx::control::detail {

inline constexpr float coefficient_rel_tol = 2.0e-3F;

/// True if T holds value within rel_tol whatever the rounding: for a
/// fixed-point T the worst case (half a raw step) must meet the tolerance, not
/// just the lucky rounding of this particular value; and no saturation.
/// Zero is always representable.
template <typename T>
[[nodiscard]] inline bool representable(float value, float rel_tol = coefficient_rel_tol) {
  if constexpr (std::is_floating_point_v<T>) {
    return true;
  } else {
    if (value == 0.0F) return true;
    const float half_step = 0.5F * static_cast<float>(T::epsilon());
    const float allowed = rel_tol * math::abs(value);
    const float back = static_cast<float>(T(value));
    return half_step <= allowed && math::abs(back - value) <= allowed;
  }
}

}  // namespace phalanx::control::detail
