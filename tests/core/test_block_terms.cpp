// The point-expert pairs a pass leaves out (core/batch.hpp, BlockTerms): every figure bitwise the
// dense pass', on problems where most pairs are left out and where none is.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core/batch.hpp"
#include "core/em.hpp"
#include "core/random_mixture.hpp"
#include "core/rng.hpp"

#ifdef WSMOE_HAVE_OPENMP
#include <omp.h>
#endif

using namespace wsmoe;

namespace {

using Problem = testing::RandomMixture;
constexpr auto problem = testing::random_mixture;

/// Bitwise equality of `count` doubles (an empty array has no data pointer to compare).
bool same_bits(const double* a, const double* b, std::size_t count) {
  return count == 0 || std::memcmp(a, b, count * sizeof(double)) == 0;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && same_bits(a.data(), b.data(), a.size());
}

bool same_bits(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && same_bits(a.data(), b.data(), static_cast<std::size_t>(a.size()));
}

bool same_statistics(const std::vector<ExpertStatistics>& a, const std::vector<ExpertStatistics>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t j = 0; j < a.size(); ++j) {
    if (!same_bits(a[j].gram, b[j].gram) || !same_bits(a[j].cross, b[j].cross)) return false;
    if (std::memcmp(&a[j].target_energy, &b[j].target_energy, sizeof(double)) != 0) return false;
    if (std::memcmp(&a[j].weight, &b[j].weight, sizeof(double)) != 0) return false;
  }
  return true;
}

/// One block's figures from BlockTerms: the normalised terms as a dense K × padded array (0 at the
/// pairs left out), their lse, the joint terms' lse and the mixture of the predictions.
struct BlockFigures {
  std::vector<double> normalised, lse, joint_lse;
  Matrix mixture;
  Eigen::Index active_pairs = 0;
};

BlockFigures block_figures(const PackedModel& packed, const Block& block, TermsNeeded needed, PairSkipping skipping) {
  BlockTerms terms(packed, needed, skipping);
  terms.compute(block);
  const Eigen::Index padded = block.padded();
  const int k = packed.size();
  BlockFigures f;
  f.lse.assign(static_cast<std::size_t>(padded), 0.0);
  f.joint_lse = f.lse;
  if (needed == TermsNeeded::gate_joint) terms.log_sum_exp(terms.joint(), f.joint_lse.data());
  terms.normalise(terms.terms(), f.lse.data());
  f.normalised.assign(static_cast<std::size_t>(k * padded), 0.0);
  for (int j = 0; j < k; ++j) {
    std::vector<Eigen::Index> lanes;
    if (terms.all_active())
      for (Eigen::Index q = 0; q < padded; q += kLanes) lanes.push_back(q);
    else
      lanes.assign(terms.lanes_of(j).begin(), terms.lanes_of(j).end());
    f.active_pairs += static_cast<Eigen::Index>(lanes.size());
    for (const Eigen::Index q : lanes)
      std::copy_n(terms.terms() + j * padded + q, kLanes, f.normalised.data() + j * padded + q);
  }
  if (needed == TermsNeeded::gate_predictions || needed == TermsNeeded::gate_joint) {
    f.mixture = Matrix::Zero(block.rows(), packed.output_dim());
    std::vector<double*> out;
    for (int m = 0; m < packed.output_dim(); ++m) out.push_back(f.mixture.col(m).data());
    terms.add_mixture(block.rows(), out.data());
  }
  return f;
}

}  // namespace

TEST_CASE("a block with pairs left out gives bitwise the dense block's weights, lse and predictions") {
  // D = 3 and 8 (fixed-size kernels), 9 (run-time size); 300 rows: a ragged block (padded lanes).
  for (const int d : {3, 8, 9}) {
    for (const double spread : {1e-5, 10.0}) {
      CAPTURE(d);
      CAPTURE(spread);
      Problem p = problem(300, d, 2, 120, spread, 5);
      p.data.inputs(7, 1) = std::numeric_limits<double>::quiet_NaN();  // its lane group is computed whole
      const PackedModel packed(p.model);
      const Block block(p.data.inputs, &p.data.targets, 0, p.data.size());
      const Eigen::Index pairs = block.padded() / kLanes * p.model.size();
      for (const TermsNeeded needed :
           {TermsNeeded::gate, TermsNeeded::gate_predictions, TermsNeeded::joint, TermsNeeded::gate_joint}) {
        CAPTURE(static_cast<int>(needed));
        const BlockFigures sparse = block_figures(packed, block, needed, PairSkipping::allowed);
        const BlockFigures dense = block_figures(packed, block, needed, PairSkipping::never);
        CHECK(dense.active_pairs == pairs);
        CHECK(same_bits(sparse.lse, dense.lse));
        CHECK(same_bits(sparse.joint_lse, dense.joint_lse));
        CHECK(same_bits(sparse.normalised, dense.normalised));  // the pairs left out are exact zeros there
        CHECK(same_bits(sparse.mixture, dense.mixture));
        if (spread < 1.0) CHECK(sparse.active_pairs < pairs / 4);  // the narrow gates: most pairs left out
        else CHECK(sparse.active_pairs == pairs);
      }
    }
  }
}

TEST_CASE("the E-step with pairs left out gives bitwise the statistics of the dense responsibilities") {
  // 1000 points: two blocks, the second ragged; K = 200 narrow experts.
  for (const int d : {2, 9}) {
    CAPTURE(d);
    const Problem p = problem(1000, d, 3, 200, 1e-5, 9);
    for (const Weights weights : {Weights::joint, Weights::gating}) {
      double streamed_ll = 0.0;
      const auto streamed = streamed_statistics(p.model, p.data, weights, &streamed_ll);
      Matrix h;
      double dense_ll = 0.0;
      if (weights == Weights::joint) dense_ll = e_step(p.model, p.data, h);
      else gating_responsibilities(p.model, p.data, h);
      CHECK(same_statistics(streamed, expert_statistics(p.model, p.data, h)));
      if (weights == Weights::joint) CHECK(std::memcmp(&streamed_ll, &dense_ll, sizeof(double)) == 0);
      CHECK((h.array() == 0.0).count() > h.size() / 2);  // most weights are exact zeros
    }
  }
}

TEST_CASE("the passes with pairs left out agree with the per-point formulas") {
  const Problem p = problem(700, 4, 2, 150, 1e-5, 13);
  const Matrix predicted = p.model.predict_rows(p.data.inputs);
  const double ll = p.model.log_likelihood(p.data);
  double per_point = 0.0;
  for (Eigen::Index i = 0; i < p.data.size(); ++i) {
    const Vector x = p.data.inputs.row(i).transpose();
    CHECK((predicted.row(i).transpose() - p.model.predict(x)).cwiseAbs().maxCoeff() < 1e-10);  // round-off of a sum of K terms
    per_point += p.model.log_conditional(x, p.data.targets.row(i).transpose());
  }
  CHECK(ll == doctest::Approx(per_point).epsilon(1e-12));
}

#ifdef WSMOE_HAVE_OPENMP
TEST_CASE("pairs left out: bitwise the same statistics and predictions on 1 and 2 threads") {
  const Eigen::Index n = 3 * kChunkRows + 123;
  const Problem p = problem(n, 5, 2, 64, 1e-5, 17);
  const int saved = omp_get_max_threads();
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    double ll = 0.0;
    auto stats = streamed_statistics(p.model, p.data, Weights::joint, &ll);
    return std::make_tuple(stats, ll, p.model.predict_rows(p.data.inputs));
  };
  const auto [stats_one, ll_one, predicted_one] = run(1);
  const auto [stats_two, ll_two, predicted_two] = run(2);
  omp_set_num_threads(saved);
  CHECK(runs_parallel(n, p.model.size()));
  CHECK(same_statistics(stats_one, stats_two));
  CHECK(ll_one == ll_two);
  CHECK(same_bits(predicted_one, predicted_two));
}
#endif

TEST_CASE("a pass leaves pairs out where most of them are negligible, and computes wide gates whole") {
  for (const double spread : {1e-5, 10.0}) {
    CAPTURE(spread);
    const Problem p = problem(5000, 4, 2, 40, spread, 21);
    const PackedModel packed(p.model);
    const PairSkipping expected = spread < 1.0 ? PairSkipping::allowed : PairSkipping::never;
    CHECK(probe_pair_skipping(packed, TermsNeeded::joint, p.data.inputs, &p.data.targets) == expected);
    CHECK(probe_pair_skipping(packed, TermsNeeded::gate_predictions, p.data.inputs, nullptr) == expected);
  }
  // Too few experts for the bound to pay.
  const Problem few = problem(5000, 4, 2, BlockTerms::kMinExpertsToSkip - 1, 1e-5, 23);
  CHECK(probe_pair_skipping(PackedModel(few.model), TermsNeeded::joint, few.data.inputs, &few.data.targets) ==
        PairSkipping::never);
}
