#include "core/em.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "core/batch.hpp"
#include "core/evidence.hpp"
#include "core/linalg.hpp"
#include "core/rls.hpp"

namespace wsmoe {
namespace {

/// Every expert's weighted moments over a pass (add_weighted_moments of batch.hpp), one record of
/// F(F+1)/2 values per expert and chunk, F = D + 1 + M; chunks are combined in chunk order.
class StatisticsAccumulator {
 public:
  /// One record per column of `centres` (D×K), the c_k of z = [x − c_k; 1].
  StatisticsAccumulator(const Data& data, Matrix centres)
      : k_(static_cast<int>(centres.cols())),
        d_(data.input_dim()),
        m_(data.output_dim()),
        f_(d_ + 1 + m_),
        record_(f_ * (f_ + 1) / 2),
        chunks_(chunk_count(data.size())),
        centres_(std::move(centres)),
        sums_(static_cast<std::size_t>(chunks_ * k_ * record_), 0.0) {}

  /// Adds a block of chunk `chunk` with weights h (block.padded() values, 0 past its rows) for expert k.
  void add(Eigen::Index chunk, int k, const Block& block, const double* h) {
    add_weighted_moments(block, centres_.col(k).data(), h, m_, record(chunk, k));
  }
  /// The same with h exactly 0 outside the lane groups starting at `lanes`.
  void add(Eigen::Index chunk, int k, const Block& block, const double* h, std::span<const Eigen::Index> lanes) {
    add_weighted_moments(block, centres_.col(k).data(), h, m_, record(chunk, k), lanes);
  }

  /// The chunks combined in order, as ExpertStatistics.
  [[nodiscard]] std::vector<ExpertStatistics> finish() const {
    std::vector<double> combined(static_cast<std::size_t>(k_ * record_), 0.0);
    for (Eigen::Index c = 0; c < chunks_; ++c)
      for (std::size_t i = 0; i < combined.size(); ++i)
        combined[i] += sums_[static_cast<std::size_t>(c * k_ * record_) + i];
    std::vector<ExpertStatistics> stats(static_cast<std::size_t>(k_));
    for (int k = 0; k < k_; ++k) {
      const double* record = combined.data() + k * record_;
      auto at = [&](Eigen::Index i, Eigen::Index j) { return record[i * f_ - i * (i - 1) / 2 + (j - i)]; };  // i ≤ j
      ExpertStatistics& s = stats[static_cast<std::size_t>(k)];
      s.centre = centres_.col(k);
      s.gram.resize(d_ + 1, d_ + 1);
      s.cross.resize(d_ + 1, m_);
      s.target_energy = 0.0;
      for (Eigen::Index i = 0; i <= d_; ++i) {
        for (Eigen::Index j = i; j <= d_; ++j) s.gram(i, j) = s.gram(j, i) = at(i, j);
        for (Eigen::Index m = 0; m < m_; ++m) s.cross(i, m) = at(i, d_ + 1 + m);
      }
      for (Eigen::Index m = 0; m < m_; ++m) s.target_energy += at(d_ + 1 + m, d_ + 1 + m);
      s.weight = s.gram(d_, d_);
    }
    return stats;
  }

 private:
  double* record(Eigen::Index chunk, int k) { return sums_.data() + (chunk * k_ + k) * record_; }

  int k_;
  Eigen::Index d_, m_, f_, record_, chunks_;
  Matrix centres_;
  std::vector<double> sums_;
};

/// The experts' gate means, the centres of their statistics.
Matrix gate_means(const Model& model) {
  Matrix centres(model.input_dim(), model.size());
  for (int k = 0; k < model.size(); ++k) centres.col(k) = model.expert(k).gate.mean();
  return centres;
}

/// The weights of `weights` for one block (K × padded, zero past the block's rows); returns the
/// block's Σ log p(x, y) (joint) or Σ log p(x) (gating). With PairSkipping::allowed a weight is
/// valid only where active(k) and lanes_of(k) say (exactly 0 elsewhere, BlockTerms).
class BlockWeights {
 public:
  BlockWeights(const PackedModel& packed, Weights weights, PairSkipping skipping)
      : terms_(packed, weights == Weights::joint ? TermsNeeded::joint : TermsNeeded::gate, skipping),
        lse_(static_cast<std::size_t>(kBlockRows)) {}

  double compute(const Block& block) {
    terms_.compute(block);  // (2.12) or (2.6), unnormalised, in log space
    terms_.normalise(terms_.terms(), lse_.data());
    double sum = 0.0;
    for (Eigen::Index p = 0; p < block.rows(); ++p) sum += lse_[static_cast<std::size_t>(p)];
    terms_.zero_tail(terms_.terms(), block.rows());
    return sum;
  }
  /// h_nk (or g_k(x_n)) of the last block, for expert k.
  [[nodiscard]] const double* of(int k, Eigen::Index padded) { return terms_.terms() + k * padded; }
  /// Adds expert k's weighted moments of the last block to `acc`'s record of `chunk`.
  void add_moments(StatisticsAccumulator& acc, Eigen::Index chunk, int k, const Block& block) {
    if (terms_.all_active()) acc.add(chunk, k, block, of(k, block.padded()));
    else if (terms_.active(k)) acc.add(chunk, k, block, of(k, block.padded()), terms_.lanes_of(k));
  }

 private:
  BlockTerms terms_;
  BlockBuffer lse_;
};

/// Fills responsibilities (N×K) with the weights of `weights`; returns the pass' log likelihood.
double responsibilities_pass(const Model& model, const Data& data, Weights weights, Matrix& responsibilities) {
  const Eigen::Index n = data.size();
  const int k = model.size();
  responsibilities.resize(n, k);
  const PackedModel packed(model);
  std::vector<double> ll(static_cast<std::size_t>(chunk_count(n)), 0.0);
  for_each_chunk(n, k, [&](Eigen::Index chunk, Eigen::Index first, Eigen::Index rows) {
    BlockWeights block_weights(packed, weights, PairSkipping::never);  // every h_nk is copied out
    for_each_block(first, rows, [&](Eigen::Index start, Eigen::Index count) {
      const Block block(data.inputs, &data.targets, start, count);
      ll[static_cast<std::size_t>(chunk)] += block_weights.compute(block);
      for (int j = 0; j < k; ++j) {
        const double* h = block_weights.of(j, block.padded());
        std::copy(h, h + count, responsibilities.col(j).data() + start);
      }
    });
  });
  return ordered_sum(ll);
}

}  // namespace

double e_step(const Model& model, const Data& data, Matrix& responsibilities) {
  return responsibilities_pass(model, data, Weights::joint, responsibilities);
}

void gating_responsibilities(const Model& model, const Data& data, Matrix& responsibilities) {
  responsibilities_pass(model, data, Weights::gating, responsibilities);
}

std::vector<ExpertStatistics> expert_statistics(const Model& model, const Data& data, const Matrix& responsibilities) {
  StatisticsAccumulator acc(data, gate_means(model));
  for_each_chunk(data.size(), model.size(), [&](Eigen::Index chunk, Eigen::Index first, Eigen::Index rows) {
    BlockBuffer h(static_cast<std::size_t>(kBlockRows));
    for_each_block(first, rows, [&](Eigen::Index start, Eigen::Index count) {
      const Block block(data.inputs, &data.targets, start, count);
      for (int k = 0; k < model.size(); ++k) {
        std::copy_n(responsibilities.col(k).data() + start, count, h.begin());
        std::fill(h.begin() + count, h.begin() + block.padded(), 0.0);
        acc.add(chunk, k, block, h.data());
      }
    });
  });
  return acc.finish();
}

std::vector<ExpertStatistics> streamed_statistics(const Model& model, const Data& data, Weights weights,
                                                  double* log_likelihood) {
  const PackedModel packed(model);
  StatisticsAccumulator acc(data, gate_means(model));
  std::vector<double> ll(static_cast<std::size_t>(chunk_count(data.size())), 0.0);
  const PairSkipping skipping = probe_pair_skipping(
      packed, weights == Weights::joint ? TermsNeeded::joint : TermsNeeded::gate, data.inputs, &data.targets);
  for_each_chunk(data.size(), model.size(), [&](Eigen::Index chunk, Eigen::Index first, Eigen::Index rows) {
    BlockWeights block_weights(packed, weights, skipping);
    for_each_block(first, rows, [&](Eigen::Index start, Eigen::Index count) {
      const Block block(data.inputs, &data.targets, start, count);
      ll[static_cast<std::size_t>(chunk)] += block_weights.compute(block);
      for (int k = 0; k < model.size(); ++k) block_weights.add_moments(acc, chunk, k, block);
    });
  });
  if (log_likelihood != nullptr) *log_likelihood = ordered_sum(ll);
  return acc.finish();
}

Matrix input_gram(const Data& data, const Vector& centre) {
  StatisticsAccumulator acc(data, centre);  // one record with every weight 1
  for_each_chunk(data.size(), 1, [&](Eigen::Index chunk, Eigen::Index first, Eigen::Index rows) {
    for_each_block(first, rows, [&](Eigen::Index start, Eigen::Index count) {
      const Block block(data.inputs, &data.targets, start, count);
      BlockBuffer h(static_cast<std::size_t>(block.padded()));
      std::fill_n(h.begin(), count, 1.0);
      acc.add(chunk, 0, block, h.data());
    });
  });
  return acc.finish().front().gram;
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

Matrix determined_line(const ExpertStatistics& stats, const Matrix& old_beta, const Matrix& gate_cholesky) {
  const auto d = stats.centre.size();
  // T⁻¹ applied to the rows of a (D+1)-row matrix: the input rows through L⁻¹, the bias row unchanged.
  const auto whiten = [&](Matrix m) {
    gate_cholesky.triangularView<Eigen::Lower>().solveInPlace(m.topRows(d));
    return m;
  };
  const Matrix gram_u = whiten(whiten(stats.gram).transpose());  // T⁻¹ G T⁻ᵀ (G symmetric)
  const Matrix cross_u = whiten(stats.cross);
  Matrix gamma = beta_to_centred(old_beta, stats.centre);
  gamma.topRows(d) = gate_cholesky.transpose() * gamma.topRows(d);  // γ = Tᵀβ'
  const Eigen::SelfAdjointEigenSolver<Matrix> eigen(gram_u);
  const Matrix gradient = cross_u - gram_u * gamma;
  for (Eigen::Index i = 0; i < eigen.eigenvalues().size(); ++i) {
    const double lambda = eigen.eigenvalues()(i);
    if (!(lambda >= 1.0)) continue;
    const auto v = eigen.eigenvectors().col(i);
    gamma += v * (v.transpose() * gradient) / lambda;
  }
  gate_cholesky.transpose().triangularView<Eigen::Upper>().solveInPlace(gamma.topRows(d));  // β' = T⁻ᵀγ
  return beta_from_centred(gamma, stats.centre);
}

Matrix floored_covariance(const Matrix& covariance, double floor) {
  const Eigen::SelfAdjointEigenSolver<Matrix> eigen(0.5 * (covariance + covariance.transpose()));
  const Vector raised = eigen.eigenvalues().cwiseMax(floor);
  const Matrix& v = eigen.eigenvectors();
  const Matrix out = v * raised.asDiagonal() * v.transpose();
  return 0.5 * (out + out.transpose());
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

void m_step(Model& model, const std::vector<ExpertStatistics>& stats, const MStepOptions& options,
            const std::vector<bool>* refit) {
  update_priors(model, stats, options.min_weight);
  for (int j = 0; j < model.size(); ++j) {
    const ExpertStatistics& s = stats[static_cast<std::size_t>(j)];
    if (s.weight < options.min_weight || (refit != nullptr && !(*refit)[static_cast<std::size_t>(j)])) continue;
    Expert& e = model.expert(j);
    const Vector old_mean = e.gate.mean();
    e.gate.set_mean(weighted_mean(s));  // (2.16)
    follow_gate_mean(model, e, old_mean);
    // (2.17); a covariance collapsed onto fewer than D+1 points does not factorise: the gate then keeps
    // its Σ (μ still moves). That is a generalised EM step, so the likelihood still cannot fall.
    const Matrix covariance = weighted_scatter(s) / s.weight;
    e.gate.try_set_covariance(options.min_gate_eigenvalue > 0.0
                                  ? floored_covariance(covariance, options.min_gate_eigenvalue)
                                  : covariance);
    if (options.keep_underdetermined && s.weight < static_cast<double>(s.gram.rows())) continue;
    e.beta = options.keep_undetermined_directions
                 ? determined_line(s, e.beta, e.gate.cholesky())
                 : beta_from_centred(solve_spd(s.gram, s.cross), s.centre);  // weighted least squares
    if (options.learn_expert_variance) {
      const double m = static_cast<double>(s.cross.cols());
      e.variance = std::max(weighted_residual(s, e.beta) / (m * s.weight), options.min_expert_variance);
    }
  }
}

double em_iteration(Model& model, const Data& data, const MStepOptions& options) {
  double before = 0.0;
  std::vector<ExpertStatistics> stats = streamed_statistics(model, data, Weights::joint, &before);
  if (options.remembered_evidence) {
    const std::vector<bool> reached = add_remembered_evidence(model, stats, options.min_weight);
    m_step(model, stats, options, &reached);
  } else {
    m_step(model, stats, options);
  }
  return before;
}

}  // namespace wsmoe
