#pragma once
/// The figures of one data set under a sequence of models that differ in a few experts, passing again
/// only the rows those experts reach.
///
/// The curves evaluate the test set after every EM iteration of a night, and an iteration moves only
/// the experts that night's data reaches: with an expert per point and days in different regions,
/// about 5 % of them, and none at all once the trust regions are used up.
///
/// Why it is exact. Row n's figures (RowFigures: log p(x_n, y_n), log Σ_j α_j p_j(x_n), ŷ(x_n)) are
/// sums over the experts of terms normalised by the row's largest term, and a term more than kSkipBelow
/// below the largest adds an exact 0 to each of them (batch.hpp). The largest term of row n is at least
///   t̲_n = lse_n − log K,
/// lse_n being the row's log-sum-exp. So if every expert that changed since the last call has, before
/// and after the change, its gate term log α_k p_k(x_n) below the gate's t̲_n − kSkipBelow and its joint
/// term (2.12) below the joint's (each with kSlack of slack), then the row's largest term is an
/// unchanged expert's on both sides and the changed experts add exact zeros on both sides: the row's
/// figures are bitwise what they were. Every other row (and every row whose figures are not finite) is
/// passed again with the whole model, and the figures are bitwise those of row_figures(model, data).
#include <vector>

#include "core/model.hpp"

namespace wsmoe {

class RowFiguresCache {
 public:
  explicit RowFiguresCache(Data data) : data_(std::move(data)) {}

  /// The figures of every row under `model`, bitwise row_figures(model, data()).
  const RowFigures& figures(const Model& model);

  [[nodiscard]] const Data& data() const { return data_; }
  /// How many rows the last call passed again (all of them, some, or none when no expert changed).
  [[nodiscard]] Eigen::Index rows_passed() const { return rows_passed_; }

 private:
  /// All rows passed with `model`, which becomes the one remembered.
  void pass_all(const Model& model);
  /// The rows the `changed` experts reach, before or after their change, passed with `model` (whose other
  /// experts are the remembered ones).
  void pass_reached(const Model& model, const std::vector<int>& changed);

  Data data_;
  RowFigures figures_;
  bool remembered_ = false;  ///< figures_ and seen_ are a model's
  /// Of each expert of that model, the parameters its terms read (α, the gate, β, σ²).
  std::vector<Expert> seen_;
  int input_dim_ = 0, output_dim_ = 0;
  Eigen::Index rows_passed_ = 0;
};

}  // namespace wsmoe
