#include "core/model.hpp"

#include <cmath>
#include <limits>

namespace wsmoe {

double safe_log(double value) { return std::log(std::max(value, std::numeric_limits<double>::min())); }

Vector Expert::predict(const Eigen::Ref<const Vector>& x) const {
  const auto d = x.size();
  return beta.topRows(d).transpose() * x + beta.row(d).transpose();
}

void Model::remove_experts(const std::vector<bool>& remove) {
  std::vector<Expert> kept;
  kept.reserve(experts_.size());
  for (std::size_t j = 0; j < experts_.size(); ++j)
    if (!remove[j]) kept.push_back(std::move(experts_[j]));
  experts_ = std::move(kept);
  normalise_priors();
}

void Model::normalise_priors() {
  double total = 0.0;
  for (const auto& e : experts_) total += e.alpha;
  if (total > 0.0 && std::isfinite(total)) {
    for (auto& e : experts_) e.alpha /= total;
  } else {
    for (auto& e : experts_) e.alpha = 1.0 / static_cast<double>(experts_.size());
  }
}

double Model::log_gate_terms(const Eigen::Ref<const Vector>& x, Vector& out) const {
  out.resize(size());
  for (int j = 0; j < size(); ++j) out(j) = safe_log(expert(j).alpha) + expert(j).gate.log_density(x);
  return log_sum_exp(out);
}

Vector Model::gating(const Eigen::Ref<const Vector>& x) const {
  Vector terms;
  const double total = log_gate_terms(x, terms);
  return (terms.array() - total).exp().matrix();
}

Vector Model::predict(const Eigen::Ref<const Vector>& x) const {
  const Vector g = gating(x);
  Vector y = Vector::Zero(output_dim_);
  for (int j = 0; j < size(); ++j) y += g(j) * expert(j).predict(x);
  return y;
}

double Model::log_conditional(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y) const {
  Vector terms;
  const double gate_total = log_gate_terms(x, terms);
  for (int j = 0; j < size(); ++j)
    terms(j) += log_isotropic_normal(y, expert(j).predict(x), expert(j).variance);
  return log_sum_exp(terms) - gate_total;
}

double Model::log_responsibilities(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& y,
                                   Vector& out) const {
  log_gate_terms(x, out);
  for (int j = 0; j < size(); ++j)
    out(j) += log_isotropic_normal(y, expert(j).predict(x), expert(j).variance);
  const double joint = log_sum_exp(out);
  out.array() -= joint;
  return joint;
}

Matrix Model::log_gate_terms(const Matrix& inputs) const {
  Matrix terms(inputs.rows(), size());
  for (int k = 0; k < size(); ++k)
    terms.col(k) = safe_log(expert(k).alpha) + expert(k).gate.log_density_rows(inputs).array();
  return terms;
}

Matrix Model::expert_predictions(int k, const Matrix& inputs) const {
  const Matrix& beta = expert(k).beta;
  return (inputs * beta.topRows(inputs.cols())).rowwise() + beta.row(inputs.cols());
}

Matrix Model::log_joint_terms(const Data& data) const {
  constexpr double log_2pi = 1.8378770664093454835606594728112;
  Matrix terms = log_gate_terms(data.inputs);
  const auto m = static_cast<double>(output_dim_);
  for (int k = 0; k < size(); ++k) {
    const double variance = expert(k).variance;
    const Vector squared_error = (data.targets - expert_predictions(k, data.inputs)).rowwise().squaredNorm();
    terms.col(k).array() += -0.5 * m * (log_2pi + std::log(variance)) - (0.5 / variance) * squared_error.array();
  }
  return terms;
}

Matrix Model::predict_rows(const Matrix& inputs) const {
  const Matrix log_gates = log_gate_terms(inputs);
  const Vector totals = row_log_sum_exp(log_gates);
  Matrix out = Matrix::Zero(inputs.rows(), output_dim_);
  for (int k = 0; k < size(); ++k) {
    const Vector g = (log_gates.col(k) - totals).array().exp();
    out += (expert_predictions(k, inputs).array().colwise() * g.array()).matrix();
  }
  return out;
}

double Model::log_likelihood(const Data& data) const {
  // log p(y|x) = log p(x, y) − log p(x)
  return row_log_sum_exp(log_joint_terms(data)).sum() - row_log_sum_exp(log_gate_terms(data.inputs)).sum();
}

double Model::joint_log_likelihood(const Data& data) const { return row_log_sum_exp(log_joint_terms(data)).sum(); }

double mean_squared_error(const Matrix& predicted, const Matrix& targets) {
  if (targets.size() == 0) return 0.0;
  return (predicted - targets).squaredNorm() / static_cast<double>(targets.size());
}

Evaluation evaluate(const Model& model, const Data& data) {
  Evaluation result;
  result.log_likelihood = model.log_likelihood(data);
  result.mse = mean_squared_error(model.predict_rows(data.inputs), data.targets);
  result.rmse = std::sqrt(result.mse);
  return result;
}

}  // namespace wsmoe
