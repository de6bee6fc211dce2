#pragma once
/// REM: validation of a night's cycle (docs/design.md §4 step 3). The figures of the model before and
/// after the cycle on the validation data (Σ_n log p(y|x), and the RMSE of the mean prediction
/// Σ_j g_j(x) ŷ_j(x)) decide:
///  - `relative` (the thesis' "95%"): reject when LL_after < LL_before − tolerance·|LL_before|;
///  - `per_point`: reject when the mean LL per point fell by more than tolerance;
///  - `per_point_rmse`: reject when the mean LL per point fell by more than tolerance, or when
///    RMSE_after > (1 + rmse_tolerance)·RMSE_before. The LL of a mixture stays high when one expert
///    predicts a point well while another's line far outside its data ruins the mean prediction;
///    the RMSE sees that.
/// A figure that is not finite after the cycle rejects it; one that was not finite before cannot.
///
/// Which points validate (validation.data): the test set, today's points, or a holdout of today's
/// points that neither the day's learning nor the night's EM sees (holdout_count).
#include <Eigen/Core>
#include <span>

#include "core/model.hpp"
#include "core/named_enum.hpp"
#include "core/options.hpp"

namespace wsmoe {

/// Why a cycle was kept or rolled back (the `reason` of a validate row).
enum class ValidationReason {
  accepted,  ///< kept
  ll,        ///< the log likelihood fell by more than the rule allows
  rmse,      ///< the RMSE rose by more than rmse_tolerance (per_point_rmse only)
  ll_rmse,   ///< both
};
inline constexpr EnumName<ValidationReason> kValidationReasonNames[] = {{ValidationReason::accepted, "accepted"},
                                                                        {ValidationReason::ll, "ll"},
                                                                        {ValidationReason::rmse, "rmse"},
                                                                        {ValidationReason::ll_rmse, "ll_rmse"}};
constexpr std::span<const EnumName<ValidationReason>> enum_names(ValidationReason) { return kValidationReasonNames; }

/// A cycle's verdict: accepted, or the reason it is rejected.
struct ValidationVerdict {
  ValidationReason reason = ValidationReason::accepted;
  [[nodiscard]] bool accepted() const { return reason == ValidationReason::accepted; }
};

/// What a cycle's validation compared, in the model's units: the figures on the `points` validation
/// points before and after the cycle, and the reason of the verdict they gave.
struct ValidationCheck {
  Eigen::Index points = 0;
  double ll_before = 0.0, ll_after = 0.0;      ///< Σ_n log p(y_n | x_n)
  double rmse_before = 0.0, rmse_after = 0.0;  ///< of the mean prediction Σ_j g_j ŷ_j
  ValidationReason reason = ValidationReason::accepted;
};

/// The verdict of `options.rule` on a cycle whose validation figures went from `before` to `after`
/// over `n_points` points.
ValidationVerdict judge_cycle(const Evaluation& before, const Evaluation& after, Eigen::Index n_points,
                              const ValidationOptions& options);

/// How many of a day's `n` points validation.data = holdout withholds: round(fraction·n), at least 1
/// and at most n − 1, so that one point is left to learn and one to validate; 0 for a day of one point.
Eigen::Index holdout_count(Eigen::Index n, double fraction);

}  // namespace wsmoe
