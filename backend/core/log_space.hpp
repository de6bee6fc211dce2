#pragma once
/// Leaving log space, vectorised: exp over arrays with the underflow made exact.
#include <algorithm>

#include "core/types.hpp"

namespace wsmoe {

/// log of the smallest normal double, DBL_MIN.
inline constexpr double kLogSmallestNormal = -708.3964185322641;

/// out[i] = exp(v[i]) for i < n, and exactly 0 where v[i] < log DBL_MIN (NaN stays NaN); `out` may
/// be `v`.
///
/// Eigen's vectorised exp returns about 5e-309 for any v under −709 where exp underflows, and a
/// weight that should be 0 (a collapsed gate's far points) must be 0, not a denormal that the
/// M-step would turn into a variance. So exp runs vectorised on max(v, log DBL_MIN) (Eigen's max
/// keeps a NaN of v), and the values below are set to 0 after. (Eigen's select() would do both in
/// one expression, but it has no vectorised path: every exp would be glibc's scalar one.) The exps
/// go through an aligned buffer, so that no value's rounding depends on where `v` lies in memory.
inline void flushed_exp(const double* v, double* out, Eigen::Index n) {
  constexpr Eigen::Index kChunk = 64;
  alignas(64) double clamped[kChunk];
  for (Eigen::Index start = 0; start < n; start += kChunk) {
    const Eigen::Index count = std::min(kChunk, n - start);
    Eigen::Map<Eigen::ArrayXd, Eigen::Aligned64>(clamped, count) =
        Eigen::Map<const Eigen::ArrayXd>(v + start, count).max(kLogSmallestNormal).exp();
    for (Eigen::Index i = 0; i < count; ++i) out[start + i] = v[start + i] < kLogSmallestNormal ? 0.0 : clamped[i];
  }
}

}  // namespace wsmoe
