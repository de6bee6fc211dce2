#include "experiment/continual_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

namespace wsmoe {
namespace {

/// The mean of `values`; nullopt for none.
std::optional<double> mean_of(const std::vector<double>& values) {
  if (values.empty()) return std::nullopt;
  double sum = 0.0;
  for (const double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

}  // namespace

ContinualFigures forgetting_figures(const std::vector<RetentionRow>& retention) {
  ContinualFigures figures;
  if (retention.empty()) return figures;
  std::map<std::pair<int, int>, double> r;  // (after_day, region_day) → RMSE
  std::set<int> regions;
  int last = retention.front().after_day;
  for (const RetentionRow& row : retention) {
    r[{row.after_day, row.region_day}] = row.rmse;
    regions.insert(row.region_day);
    last = std::max(last, row.after_day);
  }
  const auto entry = [&](int t, int i) -> std::optional<double> {
    const auto found = r.find({t, i});
    return found == r.end() ? std::nullopt : std::optional<double>(found->second);
  };
  std::vector<double> learned, change, relative;
  for (const int i : regions) {
    const std::optional<double> when_new = entry(i, i);
    if (!when_new) continue;
    learned.push_back(*when_new);
    if (i >= last) continue;
    const std::optional<double> at_end = entry(last, i);
    if (!at_end) continue;
    change.push_back(*at_end - *when_new);
    if (*when_new > 0.0) relative.push_back((*at_end - *when_new) / *when_new);
  }
  figures.learning = mean_of(learned);
  figures.bwt = mean_of(change);
  figures.bwt_rel = mean_of(relative);
  return figures;
}

Vector normalised_mse(const Matrix& predictions, const Matrix& targets) {
  Vector nmse(targets.cols());
  const auto n = static_cast<double>(targets.rows());
  for (Eigen::Index m = 0; m < targets.cols(); ++m) {
    const auto y = targets.col(m).array();
    const double variance = (y - y.mean()).square().sum() / n;
    const double mse = (predictions.col(m).array() - y).square().sum() / n;
    nmse(m) = variance > 0.0 ? mse / variance : std::numeric_limits<double>::quiet_NaN();
  }
  return nmse;
}

ContinualFigures continual_figures(const std::vector<RetentionRow>& retention, const Matrix& predictions,
                                   const Matrix& targets) {
  ContinualFigures figures = forgetting_figures(retention);
  figures.output_nmse = normalised_mse(predictions, targets);
  std::vector<double> defined;
  for (const double v : figures.output_nmse)
    if (std::isfinite(v)) defined.push_back(v);
  figures.nmse = mean_of(defined);
  if (!defined.empty()) figures.nmse_max = *std::max_element(defined.begin(), defined.end());
  return figures;
}

}  // namespace wsmoe
