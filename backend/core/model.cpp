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

Matrix Model::predict_rows(const Matrix& inputs) const {
  Matrix out(inputs.rows(), output_dim_);
  for (Eigen::Index n = 0; n < inputs.rows(); ++n) out.row(n) = predict(inputs.row(n).transpose()).transpose();
  return out;
}

double Model::log_likelihood(const Data& data) const {
  double total = 0.0;
  for (Eigen::Index n = 0; n < data.size(); ++n)
    total += log_conditional(data.inputs.row(n).transpose(), data.targets.row(n).transpose());
  return total;
}

double Model::joint_log_likelihood(const Data& data) const {
  double total = 0.0;
  Vector terms;
  for (Eigen::Index n = 0; n < data.size(); ++n)
    total += log_responsibilities(data.inputs.row(n).transpose(), data.targets.row(n).transpose(), terms);
  return total;
}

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
