#pragma once
/// `standardize`: z-scores of inputs and outputs from the training data. The
/// model learns in z units; the Standardizer maps data in and predictions
/// back, so every metric and file is in the original units.
#include <optional>

#include "core/model.hpp"
#include "core/types.hpp"

namespace wsmoe {

struct Standardizer {
  Vector input_mean, input_std, output_mean, output_std;  ///< a std of 0 is stored as 1

  static Standardizer fit(const Data& train);
  [[nodiscard]] Data apply(const Data& data) const;
  [[nodiscard]] Matrix inputs(const Eigen::Ref<const Matrix>& raw) const;
  [[nodiscard]] Matrix outputs_back(const Matrix& standardized) const;
  /// log p(y|x) in original units = log p(y_z|x_z) − Σ_m log output_std_m (per point).
  [[nodiscard]] double log_jacobian() const;
};

/// Model and optional standardizer together: predictions and metrics in original units.
/// `inputs` is read in place (a Matrix, or a column-major view of another's memory such as a numpy array's).
Matrix predict_original(const Model& model, const Standardizer* standardizer, const Eigen::Ref<const Matrix>& inputs);
Evaluation evaluate_original(const Model& model, const Standardizer* standardizer, const Data& data);
/// The same from the figures of data's rows in the model's units (`standardizer` applied to `data`).
Evaluation evaluate_original(const RowFigures& figures, const Standardizer* standardizer, const Data& data);

/// The first row of `values` that holds a NaN or an infinity (a prediction that overflowed for an
/// input far outside the data), if any; callers refuse such a row rather than write it.
std::optional<Eigen::Index> first_non_finite_row(const Matrix& values);

}  // namespace wsmoe
