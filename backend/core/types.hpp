#pragma once
/// Eigen aliases shared by the core. A data set is a pair of matrices with one
/// sample per row: inputs X (N×D) and targets Y (N×M).
#include <Eigen/Dense>

namespace wsmoe {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

/// Samples in rows: `inputs` is N×D, `targets` is N×M.
struct Data {
  Matrix inputs;
  Matrix targets;

  [[nodiscard]] Eigen::Index size() const { return inputs.rows(); }
  [[nodiscard]] Eigen::Index input_dim() const { return inputs.cols(); }
  [[nodiscard]] Eigen::Index output_dim() const { return targets.cols(); }
};

/// Appends a constant 1 to x: x̃ = [x; 1] (§2).
inline Vector augment(const Eigen::Ref<const Vector>& x) {
  Vector xt(x.size() + 1);
  xt.head(x.size()) = x;
  xt(x.size()) = 1.0;
  return xt;
}

}  // namespace wsmoe
