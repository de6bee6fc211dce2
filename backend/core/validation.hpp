#pragma once
/// REM: validation of a night's cycle (docs/design.md §4 step 3). The log likelihood
/// Σ log p(y|x) on the validation data before and after the cycle decides:
///  - `relative` (the thesis' "95%"): reject when LL_after < LL_before − tolerance·|LL_before|;
///  - `per_point`: reject when the mean LL per point fell by more than tolerance.
#include <Eigen/Core>

#include "core/options.hpp"

namespace wsmoe {

bool cycle_accepted(double ll_before, double ll_after, Eigen::Index n_points, const ValidationOptions& options);

}  // namespace wsmoe
