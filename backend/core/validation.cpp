#include "core/validation.hpp"

#include <algorithm>
#include <cmath>

namespace wsmoe {

namespace {

bool ll_fell_too_far(double before, double after, Eigen::Index n_points, const ValidationOptions& options) {
  if (!std::isfinite(after)) return true;
  if (!std::isfinite(before)) return false;
  if (options.rule == ValidationRule::relative) return after < before - options.tolerance * std::abs(before);
  const double n = static_cast<double>(std::max<Eigen::Index>(n_points, 1));
  return (before - after) / n > options.tolerance;
}

bool rmse_rose_too_far(double before, double after, const ValidationOptions& options) {
  if (!std::isfinite(after)) return true;
  if (!std::isfinite(before)) return false;
  return after > (1.0 + options.rmse_tolerance) * before;
}

}  // namespace

ValidationVerdict judge_cycle(const Evaluation& before, const Evaluation& after, Eigen::Index n_points,
                              const ValidationOptions& options) {
  const bool ll = ll_fell_too_far(before.log_likelihood, after.log_likelihood, n_points, options);
  const bool rmse = options.rule == ValidationRule::per_point_rmse && rmse_rose_too_far(before.rmse, after.rmse, options);
  if (ll && rmse) return {ValidationReason::ll_rmse};
  if (ll) return {ValidationReason::ll};
  if (rmse) return {ValidationReason::rmse};
  return {ValidationReason::accepted};
}

Eigen::Index holdout_count(Eigen::Index n, double fraction) {
  if (n < 2) return 0;
  const auto wanted = static_cast<Eigen::Index>(std::llround(fraction * static_cast<double>(n)));
  return std::clamp<Eigen::Index>(wanted, 1, n - 1);
}

}  // namespace wsmoe
