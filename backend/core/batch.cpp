#include "core/batch.hpp"

#include "core/log_space.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <numeric>
#include <type_traits>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace wsmoe {
namespace {

constexpr double kLog2Pi = 1.8378770664093454835606594728112;  // log(2π)
constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// The kernels work on GCC vector types of kLanes doubles.
using Lanes = double __attribute__((vector_size(kLanes * sizeof(double))));
static_assert(kBlockRows % kLanes == 0);

// Unaligned access to kLanes doubles: a column of a matrix with an odd number of rows starts off the
// vector alignment. Through memcpy, which compilers turn into one unaligned vector move (a pointer cast to
// an under-aligned vector type is undefined behaviour, and clang keeps the vector's full alignment).
inline Lanes load(const double* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(double* p, Lanes v) { std::memcpy(p, &v, sizeof v); }
inline double lane_sum(Lanes v) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < kLanes; ++i) s += v[i];
  return s;
}

const double* ones() {
  static const std::vector<double> values(static_cast<std::size_t>(kBlockRows), 1.0);
  return values.data();
}

using ArrayMap = Eigen::Map<Eigen::ArrayXd, Eigen::AlignedMax>;
using ConstArrayMap = Eigen::Map<const Eigen::ArrayXd, Eigen::AlignedMax>;

/// The calling thread's free BlockBuffer storage.
std::vector<std::unique_ptr<AlignedDoubles>>& buffer_pool() {
  thread_local std::vector<std::unique_ptr<AlignedDoubles>> pool;
  return pool;
}

/// Per-thread scratch of at least `size` doubles (or vectors), kept between calls (no allocation once warm).
double* thread_scratch(std::size_t size) {
  thread_local AlignedDoubles scratch;
  if (scratch.size() < size) scratch.resize(size);
  return scratch.data();
}
Lanes* lane_scratch(std::size_t size) {
  thread_local std::vector<Lanes> scratch;
  if (scratch.size() < size) scratch.resize(size);
  return scratch.data();
}

/// The kernels below take the dimension as a template parameter for the common small sizes (so that
/// the compiler keeps every coordinate in registers) and as a run-time value otherwise (kFixed = 0).
template <int kFixed, class Run>
void with_dimension(int value, Run&& run) {
  if constexpr (kFixed == 0) {
    run.template operator()<0>(value);
  } else if (value == kFixed) {
    run.template operator()<kFixed>(value);
  } else {
    with_dimension<kFixed - 1>(value, run);
  }
}

constexpr int kMaxFixedDim = 8;
/// The same for BlockTerms' bounds, which loop over every expert at every lane group (a robot arm's
/// 9 inputs for 3 joints, 12 for 4). Fixed or not, a kernel does the same operations in the same order.
constexpr int kMaxFixedBoundDim = 12;
constexpr int kMaxFixedFeatures = 12;

/// The D coordinates of the lane group at p, held in registers when D is fixed (kD > 0).
template <int kD>
class GroupInputs {
 public:
  GroupInputs(const double* const* columns, Eigen::Index p) : columns_(columns), p_(p) {
    if constexpr (kD > 0)
      for (int i = 0; i < kD; ++i) fixed_[i] = load(columns[i] + p);
  }
  [[gnu::always_inline]] Lanes operator[](int i) const {
    if constexpr (kD > 0) return fixed_[i];
    else return load(columns_[i] + p_);
  }

 private:
  const double* const* columns_;
  Eigen::Index p_;
  Lanes fixed_[kD > 0 ? kD : 1];
};

/// log α_k + log p_k(x) of a lane group (2.5), by forward substitution z_i = (x_i − μ_i − Σ_{j<i} L_ij z_j)
/// / L_ii with the packed factor of expert k; z: d lanes of scratch.
template <int kD>
[[gnu::always_inline]] inline Lanes gate_term(const GroupInputs<kD>& x, int d, const double* mu, const double* low,
                                              const double* inv, double constant, Lanes* z) {
  Lanes q = {};
#pragma GCC unroll 8
  for (int i = 0; i < d; ++i) {
    Lanes acc = x[i] - mu[i];
#pragma GCC unroll 8
    for (int j = 0; j < i; ++j) acc -= low[j] * z[j];
    low += i;
    acc *= inv[i];
    z[i] = acc;
    q += acc * acc;
  }
  return constant - 0.5 * q;
}

/// b_dᵀ x̃ of a lane group: one output of one expert, b its column of β (the constant last).
template <int kD>
[[gnu::always_inline]] inline Lanes prediction(const GroupInputs<kD>& x, int d, const double* b) {
  Lanes y = Lanes{} + b[d];
#pragma GCC unroll 8
  for (int i = 0; i < d; ++i) y += b[i] * x[i];
  return y;
}

/// log N(y; ŷ_k, σ_k² I) of the lane group at p = constant − half_inv ‖y − ŷ_k‖², output m of ŷ_k
/// given by predicted(m).
template <class Predicted>
[[gnu::always_inline]] inline Lanes expert_term(const Block& block, int outputs, Eigen::Index p, double constant,
                                                double half_inv, Predicted&& predicted) {
  Lanes squared = {};
  for (int m = 0; m < outputs; ++m) {
    const Lanes r = load(block.target(m) + p) - predicted(m);
    squared += r * r;
  }
  return constant - half_inv * squared;
}

/// Whether a_i < b_i in every lane (false where either is NaN).
[[gnu::always_inline]] inline bool all_less(Lanes a, Lanes b) {
#if defined(__AVX512F__)
  return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ) == 0xFF;
#elif defined(__AVX__)
  return _mm256_movemask_pd(_mm256_cmp_pd(a, b, _CMP_LT_OQ)) == 0xF;
#elif defined(__SSE2__)
  return _mm_movemask_pd(_mm_cmplt_pd(a, b)) == 0x3;
#else
  bool all = true;
  for (Eigen::Index i = 0; i < kLanes; ++i) all &= a[i] < b[i];
  return all;
#endif
}

/// Whether no lane is NaN.
[[gnu::always_inline]] inline bool no_nan(Lanes a) {
#if defined(__AVX512F__)
  return _mm512_cmp_pd_mask(a, a, _CMP_ORD_Q) == 0xFF;
#elif defined(__AVX__)
  return _mm256_movemask_pd(_mm256_cmp_pd(a, a, _CMP_ORD_Q)) == 0xF;
#elif defined(__SSE2__)
  return _mm_movemask_pd(_mm_cmpord_pd(a, a)) == 0x3;
#else
  bool none = true;
  for (Eigen::Index i = 0; i < kLanes; ++i) none &= a[i] == a[i];
  return none;
#endif
}

[[gnu::always_inline]] inline Lanes lane_max(Lanes a, Lanes b) { return a > b ? a : b; }
[[gnu::always_inline]] inline Lanes lane_abs(Lanes a) { return a < 0.0 ? -a : a; }

/// An upper bound on the largest eigenvalue of S = L Lᵀ (L lower triangular): ‖L‖_F² = tr S, or
/// Gershgorin's max_i Σ_j |S_ij| bounded through |S_ij| ≤ Σ_k |L_ik| |L_jk|, i.e. max_i Σ_k |L_ik| c_k
/// with c_k = Σ_j |L_jk|, the smaller; with room for the round-off of forming them.
double largest_eigenvalue_bound(const Matrix& l) {
  const Eigen::Index d = l.rows();
  constexpr Eigen::Index kHeld = 64;  // column sums held on the stack up to this D
  double held[kHeld];
  std::vector<double> many(d > kHeld ? static_cast<std::size_t>(d) : 0);
  double* column = d > kHeld ? many.data() : held;
  double frobenius = 0.0;
  for (Eigen::Index k = 0; k < d; ++k) {
    column[k] = 0.0;
    for (Eigen::Index j = k; j < d; ++j) {
      column[k] += std::abs(l(j, k));
      frobenius += l(j, k) * l(j, k);
    }
  }
  double gershgorin = 0.0;
  for (Eigen::Index i = 0; i < d; ++i) {
    double row = 0.0;
    for (Eigen::Index k = 0; k <= i; ++k) row += std::abs(l(i, k)) * column[k];
    gershgorin = std::max(gershgorin, row);
  }
  return std::min(frobenius, gershgorin) * (1.0 + 1e-9);
}

}  // namespace

BlockBuffer::BlockBuffer(std::size_t size, Start start) : size_(size) {
  auto& pool = buffer_pool();
  if (pool.empty()) {
    storage_ = std::make_unique<AlignedDoubles>(size, 0.0);
    return;
  }
  storage_ = std::move(pool.back());
  pool.pop_back();
  if (storage_->size() < size) storage_->resize(size);
  if (start == Start::zeros) std::fill_n(storage_->data(), size, 0.0);
}

BlockBuffer::~BlockBuffer() {
  try {
    buffer_pool().push_back(std::move(storage_));
  } catch (const std::bad_alloc&) {  // the pool could not grow: the storage is freed instead
  }
}

bool runs_parallel(Eigen::Index n, int k) {
#ifdef WSMOE_HAVE_OPENMP
  return chunk_count(n) >= 2 && static_cast<double>(n) * k >= kParallelPairs && !omp_in_parallel() &&
         omp_get_max_threads() > 1;
#else
  (void)n;
  (void)k;
  return false;
#endif
}

double ordered_sum(const std::vector<double>& partial) {
  double total = 0.0;
  for (const double v : partial) total += v;
  return total;
}

double chunk_ordered_sum(const Vector& values) {
  const Eigen::Index n = values.size();
  std::vector<double> partial(static_cast<std::size_t>(chunk_count(n)), 0.0);
  for (Eigen::Index p = 0; p < n; ++p) partial[static_cast<std::size_t>(p / kChunkRows)] += values(p);
  return ordered_sum(partial);
}

Block::Block(const Eigen::Ref<const Matrix>& inputs, const Matrix* targets, Eigen::Index first, Eigen::Index rows)
    : rows_(rows), padded_((rows + kLanes - 1) / kLanes * kLanes), d_(inputs.cols()) {
  const Eigen::Index m = targets != nullptr ? targets->cols() : 0;
  columns_.reserve(static_cast<std::size_t>(d_ + 1 + m));
  const bool ragged = padded_ != rows_;
  if (ragged) copy_.assign(static_cast<std::size_t>((d_ + m) * padded_), 0.0);
  auto add = [&](const auto& source, Eigen::Index col, Eigen::Index slot) {
    const double* from = source.data() + col * source.outerStride() + first;
    if (!ragged) {
      columns_.push_back(from);
      return;
    }
    double* to = copy_.data() + slot * padded_;
    std::copy(from, from + rows_, to);
    columns_.push_back(to);
  };
  for (Eigen::Index i = 0; i < d_; ++i) add(inputs, i, i);
  columns_.push_back(ones());
  for (Eigen::Index j = 0; j < m; ++j) add(*targets, j, d_ + j);
}

PackedModel::PackedModel(const Model& model) : k_(model.size()), d_(model.input_dim()), m_(model.output_dim()) {
  const Eigen::Index d = d_;
  means_.resize(d, k_);
  lower_.resize(std::max<Eigen::Index>(d * (d - 1) / 2, 1), k_);
  inv_diag_.resize(d, k_);
  gate_const_.resize(k_);
  beta_.resize(d + 1, static_cast<Eigen::Index>(k_) * m_);
  expert_const_.resize(k_);
  inv_var_.resize(k_);
  inv_spread_.resize(k_);
  for (int k = 0; k < k_; ++k) {
    const Expert& e = model.expert(k);
    const Matrix& l = e.gate.cholesky();
    means_.col(k) = e.gate.mean();
    Eigen::Index at = 0;
    for (Eigen::Index i = 0; i < d; ++i) {
      for (Eigen::Index j = 0; j < i; ++j) lower_(at++, k) = l(i, j);
      inv_diag_(i, k) = 1.0 / l(i, i);
    }
    gate_const_(k) = safe_log(e.alpha) - 0.5 * (static_cast<double>(d) * kLog2Pi + e.gate.log_det());
    beta_.middleCols(static_cast<Eigen::Index>(k) * m_, m_) = e.beta;
    expert_const_(k) = -0.5 * m_ * (kLog2Pi + std::log(e.variance));
    inv_var_(k) = 1.0 / e.variance;
    inv_spread_(k) = k_ >= BlockTerms::kMinExpertsToSkip ? 1.0 / largest_eigenvalue_bound(l) : 0.0;
  }
}

void PackedModel::gate_terms(const Block& block, double* out) const {
  const Eigen::Index padded = block.padded();
  with_dimension<kMaxFixedDim>(d_, [&]<int kD>(int dim) {
    const int d = kD > 0 ? kD : dim;
    Lanes fixed_z[kD > 0 ? kD : 1];
    Lanes* z = kD > 0 ? fixed_z : lane_scratch(static_cast<std::size_t>(d));
    for (Eigen::Index p = 0; p < padded; p += kLanes) {
      const GroupInputs<kD> x(block.columns(), p);  // loaded once for every expert (fixed D)
      for (int k = 0; k < k_; ++k)
        store(out + k * padded + p, gate_term(x, d, means_.col(k).data(), lower_.col(k).data(),
                                              inv_diag_.col(k).data(), gate_const_(k), z));
    }
  });
}

void PackedModel::predictions(const Block& block, double* out) const {
  const Eigen::Index padded = block.padded();
  with_dimension<kMaxFixedDim>(d_, [&]<int kD>(int dim) {
    const int d = kD > 0 ? kD : dim;
    for (Eigen::Index p = 0; p < padded; p += kLanes) {
      const GroupInputs<kD> x(block.columns(), p);
      for (Eigen::Index col = 0; col < beta_.cols(); ++col)
        store(out + col * padded + p, prediction(x, d, beta_.col(col).data()));
    }
  });
}

void PackedModel::add_expert_terms(const Block& block, const double* predicted, double* terms) const {
  const Eigen::Index padded = block.padded();
  for (int k = 0; k < k_; ++k) {
    double* t = terms + k * padded;
    const double* y = predicted + static_cast<Eigen::Index>(k) * m_ * padded;
    const double c = expert_const_(k);
    const double half_inv = 0.5 * inv_var_(k);
    for (Eigen::Index p = 0; p < padded; p += kLanes)
      store(t + p, load(t + p) + expert_term(block, m_, p, c, half_inv,
                                             [&](int m) { return load(y + m * padded + p); }));
  }
}

namespace {

/// top[n] = max_j t_jn (k ≥ 1).
void column_max(const double* terms, Eigen::Index padded, int k, ArrayMap& top) {
  top = ConstArrayMap(terms, padded);
  for (int j = 1; j < k; ++j) top = top.max(ConstArrayMap(terms + j * padded, padded));
}

/// lse[n] = top[n] + log total[n], or top[n] itself when it is not finite (an all −∞ column stays −∞).
void finish_lse(const ArrayMap& top, const ArrayMap& total, Eigen::Index padded, double* lse) {
  for (Eigen::Index p = 0; p < padded; ++p) lse[p] = std::isfinite(top(p)) ? top(p) + std::log(total(p)) : top(p);
}

}  // namespace

namespace {

/// lse[n] = log Σ_j exp(t_jn) over k ≥ 1 rows; with kStore, t_jn ← exp(t_jn − max_j t_jn) on the way.
/// Returns the per-column sums Σ_j exp(t_jn − max_j t_jn), valid until the next use of the scratch.
template <bool kStore>
double* log_sum_exp_columns(std::conditional_t<kStore, double*, const double*> terms, Eigen::Index padded, int k,
                            double* lse) {
  double* scratch = thread_scratch(static_cast<std::size_t>(3 * padded));
  ArrayMap top(scratch, padded), total(scratch + padded, padded);
  column_max(terms, padded, k, top);
  total.setZero();
  for (int j = 0; j < k; ++j) {
    double* shifted = scratch + 2 * padded;  // t_jn − max_j t_jn, then its exp: in place with kStore
    if constexpr (kStore) shifted = terms + j * padded;
    ArrayMap t(shifted, padded);
    t = ConstArrayMap(terms + j * padded, padded) - top;
    flushed_exp(shifted, shifted, padded);
    total += t;
  }
  finish_lse(top, total, padded, lse);
  return total.data();
}

}  // namespace

void column_log_sum_exp(const double* terms, Eigen::Index padded, int k, double* lse) {
  if (k == 0) {
    std::fill(lse, lse + padded, kNegInf);
    return;
  }
  log_sum_exp_columns<false>(terms, padded, k, lse);
}

void normalise_columns(double* terms, Eigen::Index padded, int k, double* lse) {
  if (k == 0) {
    std::fill(lse, lse + padded, kNegInf);
    return;
  }
  ArrayMap total(log_sum_exp_columns<true>(terms, padded, k, lse), padded);
  total = total.inverse();
  for (int j = 0; j < k; ++j) ArrayMap(terms + j * padded, padded) *= total;
}

namespace {

/// The first lanes of every lane group of a block: 0, kLanes, … < padded.
class EveryGroup {
 public:
  class Iterator {
   public:
    explicit Iterator(Eigen::Index p) : p_(p) {}
    Eigen::Index operator*() const { return p_; }
    Iterator& operator++() {
      p_ += kLanes;
      return *this;
    }
    bool operator!=(const Iterator& end) const { return p_ < end.p_; }

   private:
    Eigen::Index p_;
  };
  explicit EveryGroup(Eigen::Index padded) : padded_(padded) {}
  [[nodiscard]] Iterator begin() const { return Iterator(0); }
  [[nodiscard]] Iterator end() const { return Iterator(padded_); }

 private:
  Eigen::Index padded_;
};

/// add_weighted_moments over the lane groups starting at `groups` (ascending).
template <class Groups>
void weighted_moments(const Block& block, const double* centre, const double* h, Eigen::Index outputs, double* sums,
                      const Groups& groups) {
  const Eigen::Index d = block.input_dim();
  const int features = static_cast<int>(d + 1 + outputs);
  // f_i = column_i − offset_i: the inputs less the centre, the ones of x̃, the targets.
  const double* columns[kMaxFixedFeatures];
  double offsets[kMaxFixedFeatures];
  std::vector<const double*> many_columns;
  std::vector<double> many_offsets;
  const double** column = columns;
  double* offset = offsets;
  if (features > kMaxFixedFeatures) {
    many_columns.resize(static_cast<std::size_t>(features));
    many_offsets.resize(static_cast<std::size_t>(features));
    column = many_columns.data();
    offset = many_offsets.data();
  }
  for (int i = 0; i < features; ++i) {
    column[i] = i < d ? block.input(i) : i == d ? ones() : block.target(i - d - 1);
    offset[i] = i < d ? centre[i] : 0.0;
  }
  // Entry (i, j ≥ i) of the row-major upper triangle of f × f in `sums`.
  const auto entry = [features](int i, int j) { return i * features - i * (i - 1) / 2 + (j - i); };
  with_dimension<kMaxFixedFeatures>(features, [&]<int kF>(int count) {
    const int f = kF > 0 ? kF : count;
    if constexpr (kLanes < 8 && kF > 0) {
      // AVX2 and SSE have 16 registers: with f known at compile time, one row of 12 accumulators at a time
      // is faster than the pairs below (measured); in the same order of summation.
      double* out = sums;
#pragma GCC unroll 12
      for (int i = 0; i < f; ++i) {
        for (int j0 = i; j0 < f; j0 += 12) {
          const int group = std::min(12, f - j0);
          Lanes acc[12] = {};
          for (const Eigen::Index p : groups) {
            const Lanes hf = load(h + p) * (load(column[i] + p) - offset[i]);
#pragma GCC unroll 12
            for (int t = 0; t < group; ++t) acc[t] += hf * (load(column[j0 + t] + p) - offset[j0 + t]);
          }
          for (int t = 0; t < group; ++t) *out++ += lane_sum(acc[t]);
        }
      }
      return;
    }
    // Otherwise two rows i, i + 1 of the triangle at a time share each f_j they load and centre; every sum
    // (i, j) still adds h f_i f_j over the points in the same order, so the result does not depend on it.
    constexpr int kGroup = kLanes >= 8 ? 12 : 4;  // 2·kGroup + 1 accumulators in registers (measured)
    int i = 0;
    for (; i + 1 < f; i += 2) {
      Lanes diagonal = {};  // (i, i), which only the first row has
      for (int j0 = i + 1; j0 < f; j0 += kGroup) {
        const int group = std::min(kGroup, f - j0);
        Lanes first[kGroup] = {}, second[kGroup] = {};
        for (const Eigen::Index p : groups) {
          const Lanes h_p = load(h + p);
          const Lanes f_i = load(column[i] + p) - offset[i];
          const Lanes hf_i = h_p * f_i;
          const Lanes hf_next = h_p * (load(column[i + 1] + p) - offset[i + 1]);
          if (j0 == i + 1) diagonal += hf_i * f_i;
#pragma GCC unroll 12
          for (int t = 0; t < group; ++t) {
            const Lanes f_j = load(column[j0 + t] + p) - offset[j0 + t];
            first[t] += hf_i * f_j;
            second[t] += hf_next * f_j;
          }
        }
        for (int t = 0; t < group; ++t) {
          sums[entry(i, j0 + t)] += lane_sum(first[t]);
          sums[entry(i + 1, j0 + t)] += lane_sum(second[t]);
        }
      }
      sums[entry(i, i)] += lane_sum(diagonal);
    }
    if (i < f) {  // the last row of an odd f: (f − 1, f − 1) alone
      Lanes last = {};
      for (const Eigen::Index p : groups) {
        const Lanes hf = load(h + p) * (load(column[i] + p) - offset[i]);
        last += hf * (load(column[i] + p) - offset[i]);
      }
      sums[entry(i, i)] += lane_sum(last);
    }
  });
}

}  // namespace

void add_weighted_moments(const Block& block, const double* centre, const double* h, Eigen::Index outputs,
                          double* sums) {
  const Eigen::Index padded = block.padded();
  bool any = false;
  for (Eigen::Index p = 0; p < padded; ++p) any |= h[p] != 0.0;
  if (!any) return;
  weighted_moments(block, centre, h, outputs, sums, EveryGroup(padded));
}

void add_weighted_moments(const Block& block, const double* centre, const double* h, Eigen::Index outputs,
                          double* sums, std::span<const Eigen::Index> lanes) {
  if (lanes.empty()) return;
  weighted_moments(block, centre, h, outputs, sums, lanes);
}

// ---- BlockTerms ----

namespace {

/// The limit below which, in every lane, a slackened bound (bound + kSlack |bound|) is negligible
/// against the largest term computed, `top`.
[[gnu::always_inline]] inline Lanes negligible_below(Lanes top) { return top - kSkipBelow - kSlack * lane_abs(top); }

}  // namespace

BlockTerms::BlockTerms(const PackedModel& packed, TermsNeeded needed, PairSkipping skipping)
    : packed_(packed),
      needed_(needed),
      skipping_(skipping == PairSkipping::allowed && packed.size() >= kMinExpertsToSkip),
      terms_(static_cast<std::size_t>(kBlockRows * packed.size()), BlockBuffer::Start::as_left),
      joint_(needed == TermsNeeded::gate_joint ? terms_.size() : 0, BlockBuffer::Start::as_left),
      predicted_(needed == TermsNeeded::gate ? 0 : terms_.size() * static_cast<std::size_t>(packed.output_dim()),
                 BlockBuffer::Start::as_left),
      bounds_(skipping_ ? static_cast<std::size_t>(packed.size() * kLanes) : 0, BlockBuffer::Start::as_left),
      shifted_(bounds_.size(), BlockBuffer::Start::as_left) {
  if (skipping_) chosen_.resize(static_cast<std::size_t>(packed.size()));
}

void BlockTerms::compute(const Block& block) {
  padded_ = block.padded();
  if (skipping_) {
    compute_sparse(block);
    // A block that left out under a quarter of its pairs: the chunk's next blocks are computed whole.
    const auto pairs = static_cast<std::size_t>(padded_ / kLanes) * static_cast<std::size_t>(packed_.size());
    if (4 * group_experts_.size() > 3 * pairs) skipping_ = false;
    return;
  }
  all_active_ = true;
  packed_.gate_terms(block, terms_.data());
  if (needed_ == TermsNeeded::gate) return;
  packed_.predictions(block, predicted_.data());
  if (needed_ == TermsNeeded::gate_predictions) return;
  double* joint = terms_.data();
  if (needed_ == TermsNeeded::gate_joint) {
    std::copy_n(terms_.data(), padded_ * packed_.size(), joint_.data());
    joint = joint_.data();
  }
  packed_.add_expert_terms(block, predicted_.data(), joint);
}

void BlockTerms::compute_sparse(const Block& block) {
  const PackedModel& pm = packed_;
  const int k_count = pm.k_;
  const int outputs = pm.m_;
  const Eigen::Index padded = padded_;
  const bool joint_needed = needed_ == TermsNeeded::joint || needed_ == TermsNeeded::gate_joint;
  double* gate_out = terms_.data();
  double* joint_out = needed_ == TermsNeeded::gate_joint ? joint_.data() : terms_.data();
  double* predicted = predicted_.data();
  all_active_ = false;
  group_start_.assign(1, 0);
  group_experts_.clear();
  with_dimension<kMaxFixedBoundDim>(pm.d_, [&]<int kD>(int dim) {
    const int d = kD > 0 ? kD : dim;
    Lanes fixed_z[kD > 0 ? kD : 1];
    Lanes* z = kD > 0 ? fixed_z : lane_scratch(static_cast<std::size_t>(d));
    for (Eigen::Index p = 0; p < padded; p += kLanes) {
      const GroupInputs<kD> x(block.columns(), p);
      const std::size_t first = group_experts_.size();
      // The slackened bounds u_k + kSlack |u_k|, and their largest.
      Lanes top_bound = Lanes{} + kNegInf;
      for (int k = 0; k < k_count; ++k) {
        const double* mu = pm.means_.col(k).data();
        Lanes r = {};
#pragma GCC unroll 8
        for (int i = 0; i < d; ++i) {
          const Lanes v = x[i] - mu[i];
          r += v * v;
        }
        const Lanes u = pm.gate_const_(k) - (0.5 * pm.inv_spread_(k)) * r;
        const Lanes slackened = u + kSlack * lane_abs(u);
        store(bounds_.data() + k * kLanes, slackened);
        top_bound = lane_max(top_bound, slackened);
      }
      auto bound = [&](int k) { return load(bounds_.data() + k * kLanes); };

      // The terms computed, each lane's largest, and whether one is NaN (the group is then computed whole).
      // The joint term is formed from registers: a value just stored to the large buffers is not loaded
      // back (that load waited for the store's cache line).
      Lanes top = Lanes{} + kNegInf, top_joint = Lanes{} + kNegInf;
      bool whole = false;
      const bool keep_predictions = needed_ == TermsNeeded::gate_predictions || needed_ == TermsNeeded::gate_joint;
      auto compute = [&](int k) {
        const Lanes t = gate_term(x, d, pm.means_.col(k).data(), pm.lower_.col(k).data(), pm.inv_diag_.col(k).data(),
                                  pm.gate_const_(k), z);
        if (gate_out != joint_out || !joint_needed) store(gate_out + k * padded + p, t);
        chosen_[static_cast<std::size_t>(k)] = 1;
        group_experts_.push_back(k);
        whole |= !no_nan(t);
        top = lane_max(top, t);
        if (!joint_needed && !keep_predictions) return;  // (no prediction buffer then)
        double* y = predicted + static_cast<Eigen::Index>(k) * outputs * padded;
        auto predict = [&](int m) {
          const Lanes value = prediction(x, d, pm.beta_.col(static_cast<Eigen::Index>(k) * outputs + m).data());
          if (keep_predictions) store(y + m * padded + p, value);
          return value;
        };
        if (!joint_needed) {
          for (int m = 0; m < outputs; ++m) predict(m);
          return;
        }
        const Lanes joint =
            t + expert_term(block, outputs, p, pm.expert_const_(k), 0.5 * pm.inv_var_(k), predict);
        store(joint_out + k * padded + p, joint);
        whole |= !no_nan(joint);
        top_joint = lane_max(top_joint, joint);
      };
      auto chosen = [&](int k) { return chosen_[static_cast<std::size_t>(k)] != 0; };
      // The candidates for each lane's largest term, then every pair not negligible against them.
      const Lanes candidates_from = top_bound - kSkipBelow;
      for (int k = 0; k < k_count; ++k)
        if (!all_less(bound(k), candidates_from)) compute(k);
      Lanes limit = negligible_below(top);
      for (int k = 0; k < k_count; ++k) {
        if (chosen(k) || all_less(bound(k), limit)) continue;
        compute(k);
        limit = negligible_below(top);
      }
      if (joint_needed) {
        Lanes joint_limit = negligible_below(top_joint);
        for (int k = 0; k < k_count; ++k) {
          if (chosen(k)) continue;
          const double c = pm.expert_const_(k);
          if (all_less(bound(k) + (c + kSlack * std::abs(c)), joint_limit)) continue;
          compute(k);
          joint_limit = negligible_below(top_joint);
        }
      }
      if (whole)
        for (int k = 0; k < k_count; ++k)
          if (!chosen(k)) compute(k);
      // The group's experts in ascending order (the order of every sum), and chosen_ cleared.
      std::sort(group_experts_.begin() + static_cast<std::ptrdiff_t>(first), group_experts_.end());
      for (std::size_t i = first; i < group_experts_.size(); ++i)
        chosen_[static_cast<std::size_t>(group_experts_[i])] = 0;
      group_start_.push_back(group_experts_.size());
    }
  });
  // Each expert's groups, ascending (the pairs sorted by expert, counting): the E-step's moments read only those.
  expert_start_.assign(static_cast<std::size_t>(k_count) + 1, 0);
  for (const int k : group_experts_) ++expert_start_[static_cast<std::size_t>(k) + 1];
  std::partial_sum(expert_start_.begin(), expert_start_.end(), expert_start_.begin());
  expert_lanes_.resize(group_experts_.size());
  std::vector<std::size_t> next(expert_start_.begin(), expert_start_.end() - 1);
  for (std::size_t g = 0; g < groups(); ++g)
    for (const int k : experts_of_group(g))
      expert_lanes_[next[static_cast<std::size_t>(k)]++] = static_cast<Eigen::Index>(g) * kLanes;
}

PairSkipping probe_pair_skipping(const PackedModel& packed, TermsNeeded needed, const Eigen::Ref<const Matrix>& inputs,
                                 const Matrix* targets) {
  if (packed.size() < BlockTerms::kMinExpertsToSkip) return PairSkipping::never;
  constexpr int kProbes = 4;
  const Eigen::Index n = inputs.rows();
  if (n < kProbes * kBlockRows) return PairSkipping::allowed;  // a probe would cost a fair part of the pass
  BlockTerms terms(packed, needed, PairSkipping::allowed);
  std::size_t active = 0;
  for (int probe = 0; probe < kProbes; ++probe) {
    terms.compute(Block(inputs, targets, n / kProbes * probe, kLanes));
    for (int k = 0; k < packed.size(); ++k) active += terms.active(k) ? 1 : 0;
  }
  return 2 * active <= static_cast<std::size_t>(kProbes * packed.size()) ? PairSkipping::allowed : PairSkipping::never;
}

bool BlockTerms::active(int k) const {
  return all_active_ || !lanes_of(k).empty();
}

std::span<const Eigen::Index> BlockTerms::lanes_of(int k) const {
  const auto first = expert_start_[static_cast<std::size_t>(k)];
  return {expert_lanes_.data() + first, expert_start_[static_cast<std::size_t>(k) + 1] - first};
}

void BlockTerms::log_sum_exp(const double* terms, double* lse) {
  if (all_active_) {
    column_log_sum_exp(terms, padded_, packed_.size(), lse);
    return;
  }
  group_log_sum_exp(terms, lse, nullptr);
}

void BlockTerms::normalise(double* terms, double* lse) {
  if (all_active_) {
    normalise_columns(terms, padded_, packed_.size(), lse);
    return;
  }
  group_log_sum_exp(terms, lse, terms);
}

void BlockTerms::group_log_sum_exp(const double* terms, double* lse, double* normalised) {
  // The dense functions' operations on each active pair, in the same order (ascending k).
  alignas(64) double top_values[kLanes], total_values[kLanes];
  ArrayMap top(top_values, kLanes), total(total_values, kLanes);
  for (std::size_t g = 0; g < groups(); ++g) {
    const Eigen::Index p = static_cast<Eigen::Index>(g) * kLanes;
    const std::span<const int> experts = experts_of_group(g);
    const auto count = static_cast<Eigen::Index>(experts.size());
    auto term = [&](Eigen::Index i) {
      return ConstArrayMap(terms + experts[static_cast<std::size_t>(i)] * padded_ + p, kLanes);
    };
    top = term(0);
    for (Eigen::Index i = 1; i < count; ++i) top = top.max(term(i));
    double* shifted = shifted_.data();
    for (Eigen::Index i = 0; i < count; ++i) ArrayMap(shifted + i * kLanes, kLanes) = term(i) - top;
    flushed_exp(shifted, shifted, count * kLanes);
    total.setZero();
    for (Eigen::Index i = 0; i < count; ++i) total += ArrayMap(shifted + i * kLanes, kLanes);
    finish_lse(top, total, kLanes, lse + p);
    if (normalised == nullptr) continue;
    total = total.inverse();
    for (Eigen::Index i = 0; i < count; ++i)
      ArrayMap(normalised + experts[static_cast<std::size_t>(i)] * padded_ + p, kLanes) =
          ArrayMap(shifted + i * kLanes, kLanes) * total;
  }
}

void BlockTerms::add_mixture(Eigen::Index rows, double* const* out) const {
  const int outputs = packed_.output_dim();
  const double* gates = terms_.data();
  const double* predicted = predicted_.data();
  auto add = [&](int k, int m, Eigen::Index from, Eigen::Index to) {
    const double* g = gates + k * padded_;
    const double* y = predicted + (static_cast<Eigen::Index>(k) * outputs + m) * padded_;
    double* o = out[m];
    for (Eigen::Index n = from; n < to; ++n) o[n] += g[n] * y[n];
  };
  if (all_active_) {
    for (int m = 0; m < outputs; ++m)
      for (int k = 0; k < packed_.size(); ++k) add(k, m, 0, rows);
    return;
  }
  for (std::size_t g = 0; g < groups(); ++g) {
    const Eigen::Index from = static_cast<Eigen::Index>(g) * kLanes;
    if (from >= rows) break;
    const Eigen::Index to = std::min(from + kLanes, rows);
    for (int m = 0; m < outputs; ++m)
      for (const int k : experts_of_group(g)) add(k, m, from, to);
  }
}

void BlockTerms::zero_tail(double* terms, Eigen::Index rows) {
  if (rows >= padded_) return;
  if (all_active_) {
    for (int k = 0; k < packed_.size(); ++k) std::fill(terms + k * padded_ + rows, terms + (k + 1) * padded_, 0.0);
    return;
  }
  for (const int k : experts_of_group(groups() - 1))  // the last group holds every padded lane
    std::fill(terms + k * padded_ + rows, terms + (k + 1) * padded_, 0.0);
}

}  // namespace wsmoe
