#pragma once
/// The continual-learning figures of a trial (docs/continual.md): how well each day was learned when it
/// was new, how much of it the later days kept, and the error of each output on its own scale.
///
/// The retention matrix R[t][i] is the test RMSE on day i's test points after day t (after its night
/// for the methods that sleep): retention.csv's rows (trial, after_day t, region_day i, rmse). With T the
/// last day,
///   learning = mean over i ≤ T of R[i][i]
///   bwt      = mean over i < T of (R[T][i] − R[i][i])            (backward transfer, GEM, Lopez-Paz &
///   bwt_rel  = mean over i < T of (R[T][i] − R[i][i]) / R[i][i]   Ranzato 2017, written for an error)
/// so a positive bwt means earlier days got worse; lower is better. A term whose entries are missing (a day
/// with no test points in its region) is left out; bwt and bwt_rel of a one-day trial are undefined.
///
/// The normalised MSE of output m is mean_n (ŷ_nm − y_nm)² / Var_n(y_nm) (population variance of the
/// test targets): 1 is as good as predicting the test mean, so a large-torque joint does not hide a small
/// one. It is undefined for an output whose test targets do not vary.
#include <optional>
#include <vector>

#include "core/types.hpp"

namespace wsmoe {

/// A row of retention.csv: RMSE after day `after_day` on day `region_day`'s test points: those whose day
/// column value is that day's (split: column), else those in that day's range of the split column.
/// Both count the days as the model does, so a run from an init_model of day d0 has days d0+1, d0+2, ….
struct RetentionRow {
  int trial = 0;
  int after_day = 1;
  int region_day = 1;
  double rmse = 0.0;
};

/// A trial's continual-learning figures; std::nullopt where a figure is undefined (an empty CSV cell,
/// null in JSON).
struct ContinualFigures {
  std::optional<double> bwt;
  std::optional<double> bwt_rel;
  std::optional<double> learning;
  std::optional<double> nmse;      ///< mean over the outputs with a defined nMSE
  std::optional<double> nmse_max;  ///< the worst output's nMSE
  Vector output_nmse;              ///< per output; NaN where undefined
};

/// learning, bwt and bwt_rel from one trial's retention rows (any order).
ContinualFigures forgetting_figures(const std::vector<RetentionRow>& retention);

/// Each output's normalised MSE of `predictions` against `targets` (rows are points); NaN for an output
/// whose targets do not vary.
Vector normalised_mse(const Matrix& predictions, const Matrix& targets);

/// A trial's figures: forgetting_figures(retention) with the nMSE of `predictions` on `targets`.
ContinualFigures continual_figures(const std::vector<RetentionRow>& retention, const Matrix& predictions,
                                   const Matrix& targets);

}  // namespace wsmoe
