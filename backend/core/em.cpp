#include "core/em.hpp"

#include <cmath>
#include <limits>

#include "core/linalg.hpp"

namespace wsmoe {
namespace {

/// Rows x − centre, and a trailing column of ones.
Matrix centred_design(const Matrix& inputs, const Vector& centre) {
  Matrix z(inputs.rows(), inputs.cols() + 1);
  z.leftCols(inputs.cols()) = inputs.rowwise() - centre.transpose();
  z.col(inputs.cols()).setOnes();
  return z;
}

/// [[I, from − to], [0, 1]]: maps z = [x − from; 1] to z' = [x − to; 1].
Matrix shift_matrix(const Vector& from, const Vector& to) {
  const auto d = from.size();
  Matrix t = Matrix::Identity(d + 1, d + 1);
  t.topRightCorner(d, 1) = from - to;
  return t;
}

}  // namespace

double e_step(const Model& model, const Data& data, Matrix& responsibilities) {
  responsibilities = model.log_joint_terms(data);  // (2.12), unnormalised, in log space
  const Vector joint = row_log_sum_exp(responsibilities);
  responsibilities = (responsibilities.colwise() - joint).array().exp();
  return joint.sum();
}

void gating_responsibilities(const Model& model, const Data& data, Matrix& responsibilities) {
  responsibilities = model.log_gate_terms(data.inputs);  // (2.6) in log space
  const Vector totals = row_log_sum_exp(responsibilities);
  responsibilities = (responsibilities.colwise() - totals).array().exp();
}

std::vector<ExpertStatistics> expert_statistics(const Model& model, const Data& data, const Matrix& responsibilities) {
  std::vector<ExpertStatistics> stats(static_cast<std::size_t>(model.size()));
  for (int j = 0; j < model.size(); ++j) {
    ExpertStatistics& s = stats[static_cast<std::size_t>(j)];
    s.centre = model.expert(j).gate.mean();
    const Matrix z = centred_design(data.inputs, s.centre);
    const Vector h = responsibilities.col(j);
    const Matrix hz = z.array().colwise() * h.array();
    s.gram = z.transpose() * hz;
    s.cross = hz.transpose() * data.targets;
    s.weight = h.sum();
    s.target_energy = (data.targets.rowwise().squaredNorm().array() * h.array()).sum();
  }
  return stats;
}

Matrix input_gram(const Data& data, const Vector& centre) {
  const Matrix z = centred_design(data.inputs, centre);
  return z.transpose() * z;
}

Matrix recentre_gram(const Matrix& gram, const Vector& from, const Vector& to) {
  const Matrix t = shift_matrix(from, to);
  return t * gram * t.transpose();
}

Matrix beta_to_centred(const Matrix& beta, const Vector& centre) {
  Matrix out = beta;
  const auto d = centre.size();
  out.row(d) += centre.transpose() * beta.topRows(d);  // b0' = b0 + bᵀc
  return out;
}

Matrix beta_from_centred(const Matrix& beta_centred, const Vector& centre) {
  Matrix out = beta_centred;
  const auto d = centre.size();
  out.row(d) -= centre.transpose() * beta_centred.topRows(d);
  return out;
}

Vector weighted_mean(const ExpertStatistics& stats) {
  const auto d = stats.centre.size();
  return stats.centre + stats.gram.topRightCorner(d, 1) / stats.weight;
}

Matrix weighted_scatter(const ExpertStatistics& stats) {
  const auto d = stats.centre.size();
  const Vector first = stats.gram.topRightCorner(d, 1);
  return stats.gram.topLeftCorner(d, d) - first * first.transpose() / stats.weight;
}

double weighted_residual(const ExpertStatistics& stats, const Matrix& beta) {
  const Matrix b = beta_to_centred(beta, stats.centre);
  const double value = stats.target_energy - 2.0 * (b.transpose() * stats.cross).trace() +
                       (b.transpose() * stats.gram * b).trace();
  return std::max(value, 0.0);
}

void update_priors(Model& model, const std::vector<ExpertStatistics>& stats, double min_weight) {
  double kept_mass = 0.0;
  double active_weight = 0.0;
  for (int j = 0; j < model.size(); ++j) {
    const double w = stats[static_cast<std::size_t>(j)].weight;
    if (w < min_weight) kept_mass += model.expert(j).alpha;
    else active_weight += w;
  }
  if (active_weight <= 0.0) return;
  for (int j = 0; j < model.size(); ++j) {
    const double w = stats[static_cast<std::size_t>(j)].weight;
    if (w >= min_weight) model.expert(j).alpha = (1.0 - kept_mass) * w / active_weight;  // (2.14)
  }
}

void m_step(Model& model, const std::vector<ExpertStatistics>& stats, const MStepOptions& options) {
  update_priors(model, stats, options.min_weight);
  for (int j = 0; j < model.size(); ++j) {
    const ExpertStatistics& s = stats[static_cast<std::size_t>(j)];
    if (s.weight < options.min_weight) continue;
    Expert& e = model.expert(j);
    e.gate.set_mean(weighted_mean(s));  // (2.16)
    // (2.17); a covariance collapsed onto fewer than D+1 points does not factorise: the gate then keeps
    // its Σ (μ still moves). That is a generalised EM step, so the likelihood still cannot fall.
    e.gate.try_set_covariance(weighted_scatter(s) / s.weight);
    e.beta = beta_from_centred(solve_spd(s.gram, s.cross), s.centre);  // weighted least squares
    if (options.learn_expert_variance) {
      const double m = static_cast<double>(s.cross.cols());
      e.variance = std::max(weighted_residual(s, e.beta) / (m * s.weight), options.min_expert_variance);
    }
  }
}

double em_iteration(Model& model, const Data& data, const MStepOptions& options, Matrix& responsibilities) {
  const double before = e_step(model, data, responsibilities);
  m_step(model, expert_statistics(model, data, responsibilities), options);
  return before;
}

}  // namespace wsmoe
