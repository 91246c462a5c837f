#pragma once
// Elementary functions of Fixed<F> (placeholder: being replaced by integer-only versions).
#include <cmath>

#include "control/fixed/fixed.hpp"

namespace phalanx::math {

template <int F>
constexpr fixed::Fixed<F> abs(fixed::Fixed<F> x) { return x.raw() < 0 ? -x : x; }
template <int F>
fixed::Fixed<F> sqrt(fixed::Fixed<F> x) { return fixed::Fixed<F>(std::sqrt(x.to_double())); }
template <int F>
fixed::Fixed<F> exp(fixed::Fixed<F> x) { return fixed::Fixed<F>(std::exp(x.to_double())); }
template <int F>
fixed::Fixed<F> tanh(fixed::Fixed<F> x) { return fixed::Fixed<F>(std::tanh(x.to_double())); }

}  // namespace phalanx::math
