#pragma once
/// Streamed passes over the rows of a data set: the batched densities of §2 and the E- and M-step
/// sums of §4 computed block by block, with no N×K×D temporaries.
///
/// The rows are cut into blocks of kBlockRows points and the blocks into chunks of kChunkBlocks
/// blocks. A chunk is the unit of parallel work and of every reduction: each chunk sums its blocks in
/// order, and the chunks' partial sums are combined in chunk order. The cut depends on N only, so a
/// pass gives bitwise the same result on any number of threads.
///
/// Per block and expert k the kernels compute, vectorised over the block's points,
///   z = L_k⁻¹ (x − μ_k)   by forward substitution with the Cholesky factor of Σ_k = L_k L_kᵀ,
///   log α_k + log p_k(x) = log α_k − ½ (D log 2π + log det Σ_k + ‖z‖²)           (2.5)
///   log N(y; β_kᵀx̃, σ_k² I) = −½ M (log 2π + log σ_k²) − ‖y − β_kᵀx̃‖² / (2σ_k²)
/// from factors packed once per pass (PackedModel): the Cholesky factors are not recomputed.
#include <algorithm>
#include <memory>
#include <span>
#include <vector>

#include "core/log_space.hpp"
#include "core/model.hpp"

#ifdef WSMOE_HAVE_OPENMP
#include <omp.h>
#endif

namespace wsmoe {

/// The kernels' vector width in doubles (the target's native one: -march decides); a lane group is
/// this many consecutive rows of a block.
#if defined(__AVX512F__)
inline constexpr Eigen::Index kLanes = 8;
#elif defined(__AVX__)
inline constexpr Eigen::Index kLanes = 4;
#else
inline constexpr Eigen::Index kLanes = 2;
#endif

inline constexpr Eigen::Index kBlockRows = 512;
inline constexpr Eigen::Index kChunkBlocks = 8;
inline constexpr Eigen::Index kChunkRows = kBlockRows * kChunkBlocks;

/// Passes with at least this many point-expert pairs (and two chunks) run on every OpenMP thread.
inline constexpr double kParallelPairs = 1 << 17;

/// Number of chunks of a pass over n rows.
inline Eigen::Index chunk_count(Eigen::Index n) { return (n + kChunkRows - 1) / kChunkRows; }

/// Whether a pass over n rows with k experts runs its chunks on several threads: when it is large
/// enough and not inside a parallel region already (a trial of a run that is parallel across trials).
bool runs_parallel(Eigen::Index n, int k);

/// Calls body(chunk, first_row, rows) for every chunk of n rows, on several threads when
/// runs_parallel(n, k). `body` must write only to its chunk's slots.
template <class Body>
void for_each_chunk(Eigen::Index n, [[maybe_unused]] int k, Body&& body) {
  const Eigen::Index chunks = chunk_count(n);
  auto one = [&](Eigen::Index c) {
    const Eigen::Index first = c * kChunkRows;
    body(c, first, std::min(kChunkRows, n - first));
  };
#ifdef WSMOE_HAVE_OPENMP
  if (runs_parallel(n, k)) {
#pragma omp parallel for schedule(dynamic, 1)
    for (Eigen::Index c = 0; c < chunks; ++c) one(c);
    return;
  }
#endif
  for (Eigen::Index c = 0; c < chunks; ++c) one(c);
}

/// Calls body(first_row, rows) for every block of the chunk rows first … first+rows−1, in order.
template <class Body>
void for_each_block(Eigen::Index first, Eigen::Index rows, Body&& body) {
  for (Eigen::Index start = first; start < first + rows; start += kBlockRows)
    body(start, std::min(kBlockRows, first + rows - start));
}

/// Aligned storage of doubles, as BlockBuffer keeps it.
using AlignedDoubles = std::vector<double, Eigen::aligned_allocator<double>>;

/// A buffer of the kernels and of Eigen's vectorised exp, `size` doubles (set to 0), borrowed from the
/// calling thread's pool and given back to it when destroyed.
///
/// Aligned to the SIMD width (and every row of a block is a multiple of it long), so that no value
/// goes through a scalar path that depends on where the allocator put the buffer: results must not
/// depend on the thread. Pooled, so that a pass allocates nothing once its thread is warm: freeing
/// buffers of a pass' size (a few hundred KiB) hands them back to the system, and faulting them in
/// again on the next pass cost four times the arithmetic of the thesis' small passes
/// (`wsmoe reproduce`: 3.7 s wall of which 2.1 s in the kernel, against 0.8 s pooled).
class BlockBuffer {
 public:
  /// Whether the values start at 0 or as a pooled buffer left them (for a buffer every reader of
  /// which reads only what it wrote).
  enum class Start { zeros, as_left };
  explicit BlockBuffer(std::size_t size, Start start = Start::zeros);
  ~BlockBuffer();
  BlockBuffer(const BlockBuffer&) = delete;
  BlockBuffer& operator=(const BlockBuffer&) = delete;

  [[nodiscard]] double* data() { return storage_->data(); }
  [[nodiscard]] const double* data() const { return storage_->data(); }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] double* begin() { return data(); }
  [[nodiscard]] double* end() { return data() + size_; }
  double& operator[](std::size_t i) { return data()[i]; }
  const double& operator[](std::size_t i) const { return data()[i]; }

 private:
  std::unique_ptr<AlignedDoubles> storage_;  ///< at least size_ values; back to the pool when destroyed
  std::size_t size_;
};

/// Sums per-chunk partial values in chunk order.
double ordered_sum(const std::vector<double>& partial);

/// Σ_n values_n as a pass sums per-row values: in row order within each chunk, then the chunks' sums
/// in chunk order (ordered_sum).
double chunk_ordered_sum(const Vector& values);

/// A block of rows as the kernels read it: every column as `padded()` contiguous values, padded()
/// the block's rows rounded up to the SIMD width. A whole block points into the matrices; a ragged
/// last block is a copy, padded with zeros. Column D of the inputs is the constant 1 of x̃.
class Block {
 public:
  Block(const Eigen::Ref<const Matrix>& inputs, const Matrix* targets, Eigen::Index first, Eigen::Index rows);

  [[nodiscard]] Eigen::Index rows() const { return rows_; }
  [[nodiscard]] Eigen::Index padded() const { return padded_; }
  [[nodiscard]] Eigen::Index input_dim() const { return d_; }
  /// Every column: the D inputs, the ones of x̃, then the targets.
  [[nodiscard]] const double* const* columns() const { return columns_.data(); }
  /// Input column i < D, or the ones of x̃ for i = D.
  [[nodiscard]] const double* input(Eigen::Index i) const { return columns_[static_cast<std::size_t>(i)]; }
  /// Target column m (only when the block was made with targets).
  [[nodiscard]] const double* target(Eigen::Index m) const {
    return columns_[static_cast<std::size_t>(d_ + 1 + m)];
  }

 private:
  Eigen::Index rows_, padded_, d_;
  std::vector<double> copy_;
  std::vector<const double*> columns_;
};

class BlockTerms;

/// The constants of every expert that a pass needs, packed once per pass.
class PackedModel {
 public:
  explicit PackedModel(const Model& model);

  [[nodiscard]] int size() const { return k_; }
  [[nodiscard]] int input_dim() const { return d_; }
  [[nodiscard]] int output_dim() const { return m_; }

  /// Row k of `out` (K × padded, row k at out + k·padded) gets log α_k + log p_k(x_n).
  void gate_terms(const Block& block, double* out) const;
  /// β_kᵀ x̃_n: output m of expert k in row k·M + m of `out` (K·M × padded).
  void predictions(const Block& block, double* out) const;
  /// Adds log N(y_n; β_kᵀx̃_n, σ_k² I) to row k of `terms` from the predictions of predictions().
  void add_expert_terms(const Block& block, const double* predicted, double* terms) const;

 private:
  friend class BlockTerms;
  int k_ = 0, d_ = 0, m_ = 0;
  Matrix means_;        ///< D×K
  Matrix lower_;        ///< D(D−1)/2 × K: L_k's strict lower triangle, row by row
  Matrix inv_diag_;     ///< D×K: 1 / L_k,ii
  Vector gate_const_;   ///< log α_k − ½ (D log 2π + log det Σ_k)
  Matrix beta_;         ///< (D+1) × K·M
  Vector expert_const_; ///< −½ M (log 2π + log σ_k²)
  Vector inv_var_;      ///< 1 / σ_k²
  Vector inv_spread_;   ///< 1 / λ̄_k, λ̄_k ≥ the largest eigenvalue of L_k L_kᵀ (BlockTerms' bound)
};

/// Which terms a BlockTerms pass needs: the gate terms log α_k p_k(x_n) (2.6), with the experts'
/// predictions β_kᵀx̃_n or not, the joint terms log α_k p_k(x_n) N(y_n; β_kᵀx̃_n, σ_k² I) (2.12)
/// (which need the predictions), or the gate and joint terms apart.
enum class TermsNeeded { gate, gate_predictions, joint, gate_joint };

/// A term this far below its column's largest contributes an exact 0 to every sum and normalisation
/// of a pass (the flush threshold of flushed_exp, log_space.hpp, and one more log unit).
inline constexpr double kSkipBelow = -kLogSmallestNormal + 1.0;

/// The relative slack on every bound and largest term compared with kSkipBelow: far above the
/// round-off of either.
inline constexpr double kSlack = 1e-6;

/// Whether a BlockTerms pass may leave out the point-expert pairs that cannot move its results.
enum class PairSkipping { allowed, never };

/// One block's log terms, computed only for the point-expert pairs that can move a figure of the
/// pass: with many narrow experts (the thesis' gates at K ≈ N) almost every point lies hundreds of
/// log units below all but a few of them.
///
/// The pairs left out are exact. For a lane group (kLanes points) and expert k,
///   u_k(x) = log α_k − ½ (D log 2π + log det Σ_k) − ½ ‖x − μ_k‖² / λ̄_k  ≥  log α_k + log p_k(x),
/// since ‖L_k⁻¹ v‖² ≥ ‖v‖² / λ_max(L_k L_kᵀ) (λ̄_k: ‖L_k‖_F² or a Gershgorin bound, the smaller),
/// and the expert term is at most c_k = −½ M (log 2π + log σ_k²). A pair is left out when, in every
/// lane, u_k + slack < t* − (708.4 + 1) for the gate terms and u_k + c_k + slack < t*_joint − (708.4 + 1)
/// for the joint ones, t* being the largest term computed (slack: 1e-6 of the magnitudes, far above
/// round-off). Its term would then be flushed to an exact 0 by flushed_exp in any normalisation
/// (log_space.hpp), it is never the column's maximum, and adding 0 to a sum of non-negative terms,
/// or 0·ŷ to a prediction, changes nothing: every result is bitwise the dense pass'. A group with a
/// NaN term, or whose largest term is not finite, is computed whole.
///
/// Pairs are left out only where that pays: never below kMinExpertsToSkip experts, not in a pass
/// where probe_pair_skipping finds it would not, and a chunk whose block left out under a quarter of
/// its pairs computes its next blocks whole.
class BlockTerms {
 public:
  /// Experts below which no pair is left out (the bound would cost more than it saves).
  static constexpr int kMinExpertsToSkip = 16;

  BlockTerms(const PackedModel& packed, TermsNeeded needed, PairSkipping skipping);

  /// The terms of `block` (which has targets when joint terms are needed).
  void compute(const Block& block);

  /// K × padded: the joint terms (joint), else the gate terms, valid at active pairs.
  [[nodiscard]] double* terms() { return terms_.data(); }
  /// K × padded: the joint terms (gate_joint), valid at active pairs.
  [[nodiscard]] double* joint() { return joint_.data(); }
  /// K·M × padded as PackedModel::predictions (all but gate), valid at active pairs.
  [[nodiscard]] const double* predicted() const { return predicted_.data(); }

  /// Whether every pair of the last block was computed.
  [[nodiscard]] bool all_active() const { return all_active_; }
  /// Whether expert k has an active pair in the last block.
  [[nodiscard]] bool active(int k) const;
  /// The first lanes (multiples of kLanes) of the groups where expert k is active, ascending (when
  /// not all_active()).
  [[nodiscard]] std::span<const Eigen::Index> lanes_of(int k) const;

  /// lse[n] = log Σ_k exp(t_kn) over `terms` (terms() or joint()), as column_log_sum_exp.
  void log_sum_exp(const double* terms, double* lse);
  /// t_kn ← exp(t_kn − lse_n) at the active pairs, lse written, as normalise_columns.
  void normalise(double* terms, double* lse);
  /// out[m][n] += Σ_k g_kn ŷ_knm for n < rows, over the active pairs in ascending k (the order
  /// of the dense sum), with g = normalised terms().
  void add_mixture(Eigen::Index rows, double* const* out) const;
  /// Sets the lanes at and past `rows` of every active pair of `terms` to 0.
  void zero_tail(double* terms, Eigen::Index rows);

 private:
  void compute_sparse(const Block& block);
  /// log_sum_exp, or normalise into `normalised`, group by group over the active pairs.
  void group_log_sum_exp(const double* terms, double* lse, double* normalised);
  /// The active experts of lane group g (the one starting at lane g·kLanes), ascending.
  [[nodiscard]] std::span<const int> experts_of_group(std::size_t g) const {
    return {group_experts_.data() + group_start_[g], group_start_[g + 1] - group_start_[g]};
  }
  [[nodiscard]] std::size_t groups() const { return group_start_.size() - 1; }

  const PackedModel& packed_;
  TermsNeeded needed_;
  bool skipping_;
  Eigen::Index padded_ = 0;
  bool all_active_ = true;
  BlockBuffer terms_, joint_, predicted_;
  BlockBuffer bounds_;                 ///< K × kLanes: the slackened u_k of the group at hand
  BlockBuffer shifted_;                ///< K × kLanes: a group's active terms less their maximum, then exp
  std::vector<unsigned char> chosen_;  ///< K: computed in the group at hand
  std::vector<int> group_experts_;                ///< every lane group's active experts (ascending), in turn
  std::vector<std::size_t> group_start_;          ///< per lane group, its slice of group_experts_
  std::vector<std::size_t> expert_start_;         ///< per expert, its slice of expert_lanes_
  std::vector<Eigen::Index> expert_lanes_;
};

/// Whether a pass over `inputs` (with `targets` when the terms need them) should leave pairs out:
/// BlockTerms' own choice on four lane groups spread over the rows, allowed when it leaves out at
/// least half of their pairs. (Either answer gives the same results; this one is about speed.)
PairSkipping probe_pair_skipping(const PackedModel& packed, TermsNeeded needed, const Eigen::Ref<const Matrix>& inputs,
                                 const Matrix* targets);

/// In place over k rows of `padded` values (row j at terms + j·padded): t_jn ← exp(t_jn − lse_n) with
/// lse_n = log Σ_j exp(t_jn), written to lse[n] (an all −∞ column gives −∞, as log_sum_exp does).
void normalise_columns(double* terms, Eigen::Index padded, int k, double* lse);

/// lse[n] = log Σ_j exp(t_jn) over k rows of `padded` values, leaving them as they are.
void column_log_sum_exp(const double* terms, Eigen::Index padded, int k, double* lse);

/// Adds to `sums` the upper triangle, row by row, of Σ_n h_n f_n f_nᵀ over the block's rows, with
/// f = [x − centre; 1; y] of length F = D + 1 + M ((F(F+1)/2 values): the weighted moments of one
/// expert centred on its c_k. h holds padded() weights, 0 past rows(). A block whose weights are
/// all 0 adds exactly nothing and is skipped.
void add_weighted_moments(const Block& block, const double* centre, const double* h, Eigen::Index outputs,
                          double* sums);
/// The same over the lane groups starting at `lanes` only, h being exactly 0 in every other one (the
/// groups left out add exact zeros: the sums are bitwise those of the whole block).
void add_weighted_moments(const Block& block, const double* centre, const double* h, Eigen::Index outputs,
                          double* sums, std::span<const Eigen::Index> lanes);

}  // namespace wsmoe
