#include "core/batch.hpp"

#include "core/log_space.hpp"

#include <cmath>
#include <limits>
#include <new>
#include <type_traits>

namespace wsmoe {
namespace {

constexpr double kLog2Pi = 1.8378770664093454835606594728112;  // log(2π)
constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// The kernels work on GCC vector types of the target's native width (-march decides).
#if defined(__AVX512F__)
constexpr Eigen::Index kLanes = 8;
#elif defined(__AVX__)
constexpr Eigen::Index kLanes = 4;
#else
constexpr Eigen::Index kLanes = 2;
#endif
using Lanes = double __attribute__((vector_size(kLanes * sizeof(double))));
static_assert(kBlockRows % kLanes == 0);

// Unaligned access through a vector of doubles (which may alias doubles, and nothing else).
using UnalignedLanes = double __attribute__((vector_size(kLanes * sizeof(double)), aligned(sizeof(double))));
inline Lanes load(const double* p) { return *reinterpret_cast<const UnalignedLanes*>(p); }
inline void store(double* p, Lanes v) { *reinterpret_cast<UnalignedLanes*>(p) = v; }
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
constexpr int kMaxFixedFeatures = 12;

}  // namespace

BlockBuffer::BlockBuffer(std::size_t size) : size_(size) {
  auto& pool = buffer_pool();
  if (pool.empty()) {
    storage_ = std::make_unique<AlignedDoubles>(size, 0.0);
    return;
  }
  storage_ = std::move(pool.back());
  pool.pop_back();
  if (storage_->size() < size) storage_->resize(size);
  std::fill_n(storage_->data(), size, 0.0);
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
  }
}

void PackedModel::gate_terms(const Block& block, double* out) const {
  const Eigen::Index padded = block.padded();
  with_dimension<kMaxFixedDim>(d_, [&]<int kD>(int dim) {
    const int d = kD > 0 ? kD : dim;
    Lanes fixed_z[kD > 0 ? kD : 1];
    Lanes* z = kD > 0 ? fixed_z : lane_scratch(static_cast<std::size_t>(d));
    const double* const* x = block.columns();
    for (Eigen::Index p = 0; p < padded; p += kLanes) {
      Lanes xv[kD > 0 ? kD : 1];  // the block's coordinates, loaded once for every expert (fixed D)
      if constexpr (kD > 0)
        for (int i = 0; i < kD; ++i) xv[i] = load(x[i] + p);
      for (int k = 0; k < k_; ++k) {
        const double* mu = means_.col(k).data();
        const double* low = lower_.col(k).data();
        const double* inv = inv_diag_.col(k).data();
        Lanes q = {};
#pragma GCC unroll 8
        for (int i = 0; i < d; ++i) {  // forward substitution: z_i = (x_i − μ_i − Σ_{j<i} L_ij z_j) / L_ii
          Lanes acc = (kD > 0 ? xv[i] : load(x[i] + p)) - mu[i];
#pragma GCC unroll 8
          for (int j = 0; j < i; ++j) acc -= low[j] * z[j];
          low += i;
          acc *= inv[i];
          z[i] = acc;
          q += acc * acc;
        }
        store(out + k * padded + p, gate_const_(k) - 0.5 * q);
      }
    }
  });
}

void PackedModel::predictions(const Block& block, double* out) const {
  const Eigen::Index padded = block.padded();
  with_dimension<kMaxFixedDim>(d_, [&]<int kD>(int dim) {
    const int d = kD > 0 ? kD : dim;
    const double* const* x = block.columns();
    for (Eigen::Index p = 0; p < padded; p += kLanes) {
      Lanes xv[kD > 0 ? kD : 1];
      if constexpr (kD > 0)
        for (int i = 0; i < kD; ++i) xv[i] = load(x[i] + p);
      for (Eigen::Index col = 0; col < beta_.cols(); ++col) {
        const double* b = beta_.col(col).data();
        Lanes y = Lanes{} + b[d];
#pragma GCC unroll 8
        for (int i = 0; i < d; ++i) y += b[i] * (kD > 0 ? xv[i] : load(x[i] + p));
        store(out + col * padded + p, y);
      }
    }
  });
}

void PackedModel::add_expert_terms(const Block& block, const double* predicted, double* terms) const {
  const Eigen::Index padded = block.padded();
  for (int k = 0; k < k_; ++k) {
    double* t = terms + k * padded;
    const double c = expert_const_(k);
    const double half_inv = 0.5 * inv_var_(k);
    for (Eigen::Index p = 0; p < padded; p += kLanes) {
      Lanes squared = {};
      for (int m = 0; m < m_; ++m) {
        const Lanes r = load(block.target(m) + p) - load(predicted + (static_cast<Eigen::Index>(k) * m_ + m) * padded + p);
        squared += r * r;
      }
      store(t + p, load(t + p) + (c - half_inv * squared));
    }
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

void add_weighted_moments(const Block& block, const double* centre, const double* h, Eigen::Index outputs,
                          double* sums) {
  const Eigen::Index padded = block.padded();
  bool any = false;
  for (Eigen::Index p = 0; p < padded; ++p) any |= h[p] != 0.0;
  if (!any) return;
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
  constexpr int kGroup = 12;  // accumulators held in registers at a time
  with_dimension<kMaxFixedFeatures>(features, [&]<int kF>(int count) {
    const int f = kF > 0 ? kF : count;
    double* out = sums;
#pragma GCC unroll 12
    for (int i = 0; i < f; ++i) {
      for (int j0 = i; j0 < f; j0 += kGroup) {
        const int group = std::min(kGroup, f - j0);
        Lanes acc[kGroup] = {};
        for (Eigen::Index p = 0; p < padded; p += kLanes) {
          const Lanes hf = load(h + p) * (load(column[i] + p) - offset[i]);
#pragma GCC unroll 12
          for (int t = 0; t < group; ++t) acc[t] += hf * (load(column[j0 + t] + p) - offset[j0 + t]);
        }
        for (int t = 0; t < group; ++t) *out++ += lane_sum(acc[t]);
      }
    }
  });
}

}  // namespace wsmoe
