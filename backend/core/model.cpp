#include "core/model.hpp"

#include "core/batch.hpp"
#include "core/linalg.hpp"

#include <cmath>
#include <limits>

namespace wsmoe {

double safe_log(double value) { return std::log(std::max(value, std::numeric_limits<double>::min())); }

bool same_terms(const Expert& a, const Expert& b) {
  return same_bits(a.alpha, b.alpha) && same_bits(a.variance, b.variance) &&
         same_bits(a.gate.log_det(), b.gate.log_det()) && same_bits(a.gate.mean(), b.gate.mean()) &&
         same_bits(a.gate.cholesky(), b.gate.cholesky()) && same_bits(a.beta, b.beta);
}

namespace {

bool same_statistics(const ExpertStatistics& a, const ExpertStatistics& b) {
  return same_bits(a.centre, b.centre) && same_bits(a.weight, b.weight) && same_bits(a.gram, b.gram) &&
         same_bits(a.cross, b.cross) && same_bits(a.target_energy, b.target_energy);
}

}  // namespace

bool same_parameters(const Expert& a, const Expert& b) {
  return same_terms(a, b) && same_bits(a.gate.covariance(), b.gate.covariance()) && same_bits(a.rls_p, b.rls_p) &&
         same_bits(a.rls_denominator, b.rls_denominator) && same_bits(a.age, b.age) && same_bits(a.swa, b.swa) &&
         same_statistics(a.evidence, b.evidence);
}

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

namespace {

/// The per-row figures a pass over the rows can give; a null pointer asks for nothing.
struct RowPass {
  const Matrix* targets = nullptr;  ///< needed for the two log densities
  Vector* log_joint = nullptr;      ///< log p(x_n, y_n)
  Vector* log_gate = nullptr;       ///< log Σ_j α_j p_j(x_n)
  Matrix* predicted = nullptr;      ///< ŷ(x_n), N×M
};

/// One pass over blocks of rows (batch.hpp) computing every figure `pass` asks for.
void row_pass(const Model& model, const Eigen::Ref<const Matrix>& inputs, const RowPass& pass) {
  const PackedModel packed(model);
  const Eigen::Index n = inputs.rows();
  const int k = model.size();
  const int m = model.output_dim();
  if (pass.predicted != nullptr) pass.predicted->setZero(n, m);
  if (pass.log_joint != nullptr) pass.log_joint->resize(n);
  if (pass.log_gate != nullptr) pass.log_gate->resize(n);
  const TermsNeeded needed = pass.targets != nullptr ? TermsNeeded::gate_joint : TermsNeeded::gate_predictions;
  const PairSkipping skipping = probe_pair_skipping(packed, needed, inputs, pass.targets);
  for_each_chunk(n, k, [&](Eigen::Index, Eigen::Index first, Eigen::Index rows) {
    BlockTerms terms(packed, needed, skipping);
    BlockBuffer lse(kBlockRows);
    std::vector<double*> out(static_cast<std::size_t>(m));
    for_each_block(first, rows, [&](Eigen::Index start, Eigen::Index count) {
      const Block block(inputs, pass.targets, start, count);
      terms.compute(block);
      if (pass.log_joint != nullptr) {
        terms.log_sum_exp(terms.joint(), lse.data());
        std::copy_n(lse.data(), count, pass.log_joint->data() + start);
      }
      if (pass.log_gate == nullptr && pass.predicted == nullptr) return;
      terms.normalise(terms.terms(), lse.data());  // now g_k(x_n) (2.6)
      if (pass.log_gate != nullptr) std::copy_n(lse.data(), count, pass.log_gate->data() + start);
      if (pass.predicted == nullptr) return;
      for (int out_m = 0; out_m < m; ++out_m) out[static_cast<std::size_t>(out_m)] = pass.predicted->col(out_m).data() + start;
      terms.add_mixture(count, out.data());
    });
  });
}

/// Copies rows 0 … count−1 of a K × padded block into rows start … of the N×K matrix `out`.
void copy_block(const double* block, Eigen::Index padded, Eigen::Index start, Eigen::Index count, Matrix& out) {
  for (Eigen::Index j = 0; j < out.cols(); ++j) std::copy_n(block + j * padded, count, out.col(j).data() + start);
}

/// The N×K log gate terms, with the expert terms added when `data` has targets to use.
Matrix log_terms(const Model& model, const Matrix& inputs, const Matrix* targets) {
  const PackedModel packed(model);
  const Eigen::Index n = inputs.rows();
  const int k = model.size();
  Matrix terms(n, k);
  for_each_chunk(n, k, [&](Eigen::Index, Eigen::Index first, Eigen::Index rows) {
    BlockBuffer block_terms(static_cast<std::size_t>(kBlockRows * k)),
        predicted(static_cast<std::size_t>(kBlockRows * k * model.output_dim()));
    for_each_block(first, rows, [&](Eigen::Index start, Eigen::Index count) {
      const Block block(inputs, targets, start, count);
      packed.gate_terms(block, block_terms.data());
      if (targets != nullptr) {
        packed.predictions(block, predicted.data());
        packed.add_expert_terms(block, predicted.data(), block_terms.data());
      }
      copy_block(block_terms.data(), block.padded(), start, count, terms);
    });
  });
  return terms;
}

}  // namespace

Matrix Model::log_gate_terms(const Matrix& inputs) const { return log_terms(*this, inputs, nullptr); }

Matrix Model::expert_predictions(int k, const Matrix& inputs) const {
  const Matrix& beta = expert(k).beta;
  return (inputs * beta.topRows(inputs.cols())).rowwise() + beta.row(inputs.cols());
}

Matrix Model::log_joint_terms(const Data& data) const { return log_terms(*this, data.inputs, &data.targets); }

Matrix Model::predict_rows(const Eigen::Ref<const Matrix>& inputs) const {
  Matrix out;
  row_pass(*this, inputs, {nullptr, nullptr, nullptr, &out});
  return out;
}

double Model::log_likelihood(const Data& data) const {
  RowFigures figures;
  row_pass(*this, data.inputs, {&data.targets, &figures.log_joint, &figures.log_gate, nullptr});
  return figures.log_likelihood();
}

double Model::joint_log_likelihood(const Data& data) const {
  Vector joint;
  row_pass(*this, data.inputs, {&data.targets, &joint, nullptr, nullptr});
  return chunk_ordered_sum(joint);
}

double mean_squared_error(const Matrix& predicted, const Matrix& targets) {
  if (targets.size() == 0) return 0.0;
  return (predicted - targets).squaredNorm() / static_cast<double>(targets.size());
}

double RowFigures::log_likelihood() const { return chunk_ordered_sum(log_joint - log_gate); }

RowFigures row_figures(const Model& model, const Data& data) {
  RowFigures figures;
  row_pass(model, data.inputs, {&data.targets, &figures.log_joint, &figures.log_gate, &figures.predicted});
  return figures;
}

Evaluation evaluate(const RowFigures& figures, const Matrix& targets) {
  Evaluation result;
  result.log_likelihood = figures.log_likelihood();
  result.mse = mean_squared_error(figures.predicted, targets);
  result.rmse = std::sqrt(result.mse);
  return result;
}

Evaluation evaluate(const Model& model, const Data& data) { return evaluate(row_figures(model, data), data.targets); }

}  // namespace wsmoe
