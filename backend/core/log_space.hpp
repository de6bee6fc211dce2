#pragma once
/// Leaving log space, vectorised: exp over Eigen arrays with the underflow made exact.
#include "core/types.hpp"

namespace wsmoe {

/// log of the smallest normal double, DBL_MIN.
inline constexpr double kLogSmallestNormal = -708.3964185322641;

/// exp(v), and exactly 0 where it would be below the smallest normal double (NaN stays NaN).
///
/// Eigen's vectorised exp returns about 5e-309 for any v under −709 where exp underflows, and a
/// weight that should be 0 (a collapsed gate's far points) must be 0, not a denormal that the
/// M-step would turn into a variance. The argument is clamped before exp as well: the scalar exp
/// Eigen uses for the last values of an array takes glibc's slow underflow path otherwise.
template <class Expression>
auto flushed_exp(const Expression& v) {
  const auto under = v < kLogSmallestNormal;
  return under.select(0.0, under.select(kLogSmallestNormal, v).exp());
}

}  // namespace wsmoe
