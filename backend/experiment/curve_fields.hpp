#pragma once
/// The fields a `validate` row of the curves appends: what the validation rule compared (core/validation.hpp)
/// and why it decided as it did, written once for curves.csv (columns after `accepted`, empty cells on the
/// other rows) and the REST curve points and SSE `curve` events (keys of the same names, null on the other
/// rows). The figures are on the validation points in the model's units (standardised when `standardize`
/// is on), unlike `ll` and `rmse`, which are the test set's in the data's units:
///   val_points          how many points validated (the test set, today's points or the holdout)
///   val_mean_ll_before  Σ_n log p(y_n | x_n) / val_points before the cycle
///   val_mean_ll_after   the same after the cycle (before any rollback)
///   val_rmse_before     the RMSE of the mean prediction Σ_j g_j ŷ_j before the cycle
///   val_rmse_after      the same after the cycle
///   reason              accepted, ll, rmse or ll_rmse
/// Per point, the LL is what `per_point` and `per_point_rmse` compare; `relative` compares the totals,
/// val_points times these.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/learner.hpp"

namespace wsmoe {

/// The appended columns' names, in order.
const std::vector<std::string>& validation_columns();
/// A curve point's cells of those columns: its figures on a validate row, empty cells on any other.
std::vector<std::string> validation_cells(const CurvePoint& point);
/// Adds those fields to a curve point's JSON object: numbers as number_to_json writes them, null off validate rows.
void add_validation_json(nlohmann::json& out, const CurvePoint& point);

}  // namespace wsmoe
