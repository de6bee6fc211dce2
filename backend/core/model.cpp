#include "core/model.hpp"

#include "core/batch.hpp"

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

namespace {

/// The sums and predictions a pass over the rows can give; a null pointer asks for nothing.
struct RowPass {
  const Matrix* targets = nullptr;  ///< needed for the two sums
  double* joint = nullptr;          ///< Σ_n log p(x_n, y_n)
  double* conditional = nullptr;    ///< Σ_n log p(y_n | x_n)
  Matrix* predicted = nullptr;      ///< ŷ(x_n), N×M
};

/// One pass over blocks of rows (batch.hpp) computing every figure `pass` asks for.
void row_pass(const Model& model, const Eigen::Ref<const Matrix>& inputs, const RowPass& pass) {
  const PackedModel packed(model);
  const Eigen::Index n = inputs.rows();
  const int k = model.size();
  const int m = model.output_dim();
  if (pass.predicted != nullptr) pass.predicted->setZero(n, m);
  std::vector<double> joint(static_cast<std::size_t>(chunk_count(n)), 0.0), conditional(joint);
  const TermsNeeded needed = pass.targets != nullptr ? TermsNeeded::gate_joint : TermsNeeded::gate_predictions;
  const PairSkipping skipping = probe_pair_skipping(packed, needed, inputs, pass.targets);
  for_each_chunk(n, k, [&](Eigen::Index chunk, Eigen::Index first, Eigen::Index rows) {
    BlockTerms terms(packed, needed, skipping);
    BlockBuffer lse_gate(kBlockRows), lse_joint(kBlockRows);
    std::vector<double*> out(static_cast<std::size_t>(m));
    for_each_block(first, rows, [&](Eigen::Index start, Eigen::Index count) {
      const Block block(inputs, pass.targets, start, count);
      terms.compute(block);
      if (pass.targets != nullptr) {
        terms.log_sum_exp(terms.joint(), lse_joint.data());
        for (Eigen::Index p = 0; p < count; ++p) joint[static_cast<std::size_t>(chunk)] += lse_joint[static_cast<std::size_t>(p)];
      }
      if (pass.conditional == nullptr && pass.predicted == nullptr) return;
      terms.normalise(terms.terms(), lse_gate.data());  // now g_k(x_n) (2.6)
      if (pass.conditional != nullptr)
        for (Eigen::Index p = 0; p < count; ++p)
          conditional[static_cast<std::size_t>(chunk)] +=
              lse_joint[static_cast<std::size_t>(p)] - lse_gate[static_cast<std::size_t>(p)];
      if (pass.predicted == nullptr) return;
      for (int out_m = 0; out_m < m; ++out_m) out[static_cast<std::size_t>(out_m)] = pass.predicted->col(out_m).data() + start;
      terms.add_mixture(count, out.data());
    });
  });
  if (pass.joint != nullptr) *pass.joint = ordered_sum(joint);
  if (pass.conditional != nullptr) *pass.conditional = ordered_sum(conditional);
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
  double conditional = 0.0;
  row_pass(*this, data.inputs, {&data.targets, nullptr, &conditional, nullptr});
  return conditional;
}

double Model::joint_log_likelihood(const Data& data) const {
  double joint = 0.0;
  row_pass(*this, data.inputs, {&data.targets, &joint, nullptr, nullptr});
  return joint;
}

double mean_squared_error(const Matrix& predicted, const Matrix& targets) {
  if (targets.size() == 0) return 0.0;
  return (predicted - targets).squaredNorm() / static_cast<double>(targets.size());
}

Evaluation evaluate(const Model& model, const Data& data) {
  Evaluation result;
  Matrix predicted;
  row_pass(model, data.inputs, {&data.targets, nullptr, &result.log_likelihood, &predicted});
  result.mse = mean_squared_error(predicted, data.targets);
  result.rmse = std::sqrt(result.mse);
  return result;
}

}  // namespace wsmoe
