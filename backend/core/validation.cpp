#include "core/validation.hpp"

#include <cmath>

namespace wsmoe {

bool cycle_accepted(double ll_before, double ll_after, Eigen::Index n_points, const ValidationOptions& options) {
  if (!std::isfinite(ll_after)) return false;
  if (!std::isfinite(ll_before)) return true;
  if (options.rule == ValidationRule::relative)
    return !(ll_after < ll_before - options.tolerance * std::abs(ll_before));
  const double n = static_cast<double>(std::max<Eigen::Index>(n_points, 1));
  return !((ll_before - ll_after) / n > options.tolerance);
}

}  // namespace wsmoe
