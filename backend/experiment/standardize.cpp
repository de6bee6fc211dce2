#include "experiment/standardize.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace wsmoe {
namespace {

/// Column means and population standard deviations of `values`; a constant column gets std 1.
void column_statistics(const Matrix& values, Vector& mean, Vector& std) {
  const auto n = static_cast<double>(values.rows());
  mean = values.colwise().mean().transpose();
  std = ((values.rowwise() - mean.transpose()).colwise().squaredNorm() / n).cwiseSqrt().transpose();
  for (Eigen::Index c = 0; c < values.cols(); ++c)
    if (values.col(c).minCoeff() == values.col(c).maxCoeff()) std(c) = 1.0;  // exactly zero spread
}

void check_columns(const Eigen::Ref<const Matrix>& values, const Vector& mean, const char* what) {
  if (values.cols() != mean.size())
    throw std::invalid_argument(std::string("Standardizer: ") + what + " have " + std::to_string(values.cols()) +
                                " columns, the statistics " + std::to_string(mean.size()));
}

/// (values − mean) / std, column by column.
Matrix scale(const Eigen::Ref<const Matrix>& values, const Vector& mean, const Vector& std, const char* what) {
  check_columns(values, mean, what);
  return ((values.rowwise() - mean.transpose()).array().rowwise() / std.transpose().array()).matrix();
}

/// values · std + mean, column by column.
Matrix unscale(const Matrix& values, const Vector& mean, const Vector& std, const char* what) {
  check_columns(values, mean, what);
  return ((values.array().rowwise() * std.transpose().array()).rowwise() + mean.transpose().array()).matrix();
}

}  // namespace

Standardizer Standardizer::fit(const Data& train) {
  if (train.size() == 0) throw std::invalid_argument("Standardizer::fit: no training data");
  Standardizer s;
  column_statistics(train.inputs, s.input_mean, s.input_std);
  column_statistics(train.targets, s.output_mean, s.output_std);
  return s;
}

Data Standardizer::apply(const Data& data) const {
  return {inputs(data.inputs), scale(data.targets, output_mean, output_std, "targets")};
}

Matrix Standardizer::inputs(const Eigen::Ref<const Matrix>& raw) const { return scale(raw, input_mean, input_std, "inputs"); }

Matrix Standardizer::outputs_back(const Matrix& standardized) const {
  return unscale(standardized, output_mean, output_std, "outputs");
}

double Standardizer::log_jacobian() const { return -output_std.array().log().sum(); }

Matrix predict_original(const Model& model, const Standardizer* standardizer, const Eigen::Ref<const Matrix>& inputs) {
  if (standardizer == nullptr) return model.predict_rows(inputs);
  return standardizer->outputs_back(model.predict_rows(standardizer->inputs(inputs)));
}

Evaluation evaluate_original(const RowFigures& figures, const Standardizer* standardizer, const Data& data) {
  if (standardizer == nullptr) return evaluate(figures, data.targets);
  Evaluation result;
  // y = μ + s·y_z, so p(y|x) = p(y_z|x_z) / Π_m s_m for every point.
  result.log_likelihood =
      figures.log_likelihood() + static_cast<double>(data.size()) * standardizer->log_jacobian();
  result.mse = mean_squared_error(standardizer->outputs_back(figures.predicted), data.targets);
  result.rmse = std::sqrt(result.mse);
  return result;
}

Evaluation evaluate_original(const Model& model, const Standardizer* standardizer, const Data& data) {
  return evaluate_original(row_figures(model, standardizer != nullptr ? standardizer->apply(data) : data),
                           standardizer, data);
}

std::optional<Eigen::Index> first_non_finite_row(const Matrix& values) {
  for (Eigen::Index n = 0; n < values.rows(); ++n)
    if (!values.row(n).allFinite()) return n;
  return std::nullopt;
}

}  // namespace wsmoe
