#include "core/row_figures_cache.hpp"

#include <cmath>
#include <limits>

#include "core/batch.hpp"

namespace wsmoe {
namespace {

/// With more than K / kWholePassShare changed experts every row is passed again: the changed experts'
/// terms on every row would cost about as much as the pass.
constexpr int kWholePassShare = 8;

/// The parameters of `e` that the terms of a pass read.
Expert term_parameters(const Expert& e) {
  Expert kept;
  kept.alpha = e.alpha;
  kept.gate = e.gate;
  kept.beta = e.beta;
  kept.variance = e.variance;
  return kept;
}

/// The least value the largest term of a row whose (finite) log-sum-exp over K experts is `lse` can
/// have, less kSkipBelow: a term below it adds an exact 0 to the row's figures.
double negligible_below(double lse, double log_k) {
  const double largest = lse - log_k;
  return largest - kSkipBelow - kSlack * std::abs(largest);
}

bool negligible(double term, double limit) {
  return term == -std::numeric_limits<double>::infinity() || term + kSlack * std::abs(term) < limit;
}

}  // namespace

void RowFiguresCache::pass_all(const Model& model) {
  figures_ = row_figures(model, data_);
  rows_passed_ = data_.size();
  seen_.clear();
  seen_.reserve(static_cast<std::size_t>(model.size()));
  for (const Expert& e : model.experts()) seen_.push_back(term_parameters(e));
  input_dim_ = model.input_dim();
  output_dim_ = model.output_dim();
  remembered_ = true;
}

const RowFigures& RowFiguresCache::figures(const Model& model) {
  const int k = model.size();
  if (!remembered_ || k == 0 || k != static_cast<int>(seen_.size()) || model.input_dim() != input_dim_ ||
      model.output_dim() != output_dim_) {
    pass_all(model);
    return figures_;
  }
  std::vector<int> changed;
  for (int j = 0; j < k; ++j)
    if (!same_terms(model.expert(j), seen_[static_cast<std::size_t>(j)])) changed.push_back(j);
  rows_passed_ = 0;
  if (changed.empty()) return figures_;
  if (static_cast<int>(changed.size()) * kWholePassShare > k) {
    figures_ = row_figures(model, data_);
    rows_passed_ = data_.size();
  } else {
    pass_reached(model, changed);
  }
  for (const int j : changed) seen_[static_cast<std::size_t>(j)] = term_parameters(model.expert(j));
  return figures_;
}

void RowFiguresCache::pass_reached(const Model& model, const std::vector<int>& changed) {
  // The changed experts' gate and joint terms on every row, as they were and as they are.
  Model before(input_dim_, output_dim_), after(input_dim_, output_dim_);
  for (const int j : changed) {
    before.add_expert(seen_[static_cast<std::size_t>(j)]);
    after.add_expert(term_parameters(model.expert(j)));
  }
  const Matrix gate_before = before.log_gate_terms(data_.inputs), gate_after = after.log_gate_terms(data_.inputs);
  const Matrix joint_before = before.log_joint_terms(data_), joint_after = after.log_joint_terms(data_);
  const double log_k = std::log(static_cast<double>(model.size()));
  std::vector<Eigen::Index> reached;
  for (Eigen::Index n = 0; n < data_.size(); ++n) {
    if (!std::isfinite(figures_.log_gate(n)) || !std::isfinite(figures_.log_joint(n))) {
      reached.push_back(n);  // no largest term to compare with
      continue;
    }
    const double gate_limit = negligible_below(figures_.log_gate(n), log_k);
    const double joint_limit = negligible_below(figures_.log_joint(n), log_k);
    for (Eigen::Index c = 0; c < gate_after.cols(); ++c) {
      if (!negligible(gate_before(n, c), gate_limit) || !negligible(gate_after(n, c), gate_limit) ||
          !negligible(joint_before(n, c), joint_limit) || !negligible(joint_after(n, c), joint_limit)) {
        reached.push_back(n);
        break;
      }
    }
  }
  rows_passed_ = static_cast<Eigen::Index>(reached.size());
  if (reached.empty()) return;
  const Data rows{data_.inputs(reached, Eigen::all), data_.targets(reached, Eigen::all)};
  const RowFigures passed = row_figures(model, rows);
  for (std::size_t i = 0; i < reached.size(); ++i) {
    const Eigen::Index n = reached[i];
    const auto r = static_cast<Eigen::Index>(i);
    figures_.log_joint(n) = passed.log_joint(r);
    figures_.log_gate(n) = passed.log_gate(r);
    figures_.predicted.row(n) = passed.predicted.row(r);
  }
}

}  // namespace wsmoe
