// EM streamed in blocks (core/batch.hpp): the same sums as the direct formulas, and bitwise the same
// result on any number of threads.
#include <doctest/doctest.h>

#include "core/batch.hpp"
#include "core/em.hpp"
#include "core/rng.hpp"
#include "core/trust_region.hpp"

#ifdef WSMOE_HAVE_OPENMP
#include <omp.h>
#endif

using namespace wsmoe;

namespace {

/// n points in D dimensions with M outputs, and a model of k experts on random points.
struct Problem {
  Data data;
  Model model;
};

Problem problem(Eigen::Index n, int d, int m, int k, std::uint64_t seed) {
  Rng rng(seed);
  Problem p{{Matrix(n, d), Matrix(n, m)}, Model(d, m)};
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int j = 0; j < d; ++j) p.data.inputs(i, j) = 10.0 + rng.uniform(-1.0, 1.0);  // off the origin
    for (int o = 0; o < m; ++o) p.data.targets(i, o) = std::sin(3.0 * p.data.inputs(i, 0)) + 0.1 * rng.normal();
  }
  for (int j = 0; j < k; ++j) {
    Expert e;
    e.alpha = 1.0 / k;
    Matrix a = Matrix::Identity(d, d) * 0.05;
    a(d - 1, 0) = 0.01;  // a correlated gate: every Cholesky entry is used
    e.gate = Gaussian(p.data.inputs.row(rng.below(static_cast<std::uint64_t>(n))).transpose(), a * a.transpose());
    e.beta = Matrix(d + 1, m);
    for (Eigen::Index i = 0; i < e.beta.size(); ++i) e.beta.data()[i] = rng.uniform(-1.0, 1.0);
    e.variance = 0.2;
    e.rls_p = Matrix::Identity(d + 1, d + 1);
    p.model.add_expert(e);
  }
  return p;
}

}  // namespace

TEST_CASE("streamed statistics are the direct weighted sums, for fixed-size and run-time-size kernels") {
  // D = 3 (kernels specialised on D and F), D = 11 (both at run time); 1000 points: a ragged last block.
  for (const int d : {3, 11}) {
    CAPTURE(d);
    const Problem p = problem(1000, d, 2, 5, 7);
    Matrix h;
    double ll = 0.0;
    const double e_ll = e_step(p.model, p.data, h);
    const auto streamed = streamed_statistics(p.model, p.data, Weights::joint, &ll);
    const auto from_matrix = expert_statistics(p.model, p.data, h);
    CHECK(ll == doctest::Approx(e_ll).epsilon(1e-12));
    Vector log_h;
    for (Eigen::Index i = 0; i < p.data.size(); i += 97) {
      p.model.log_responsibilities(p.data.inputs.row(i).transpose(), p.data.targets.row(i).transpose(), log_h);
      CHECK((h.row(i).transpose() - log_h.array().exp().matrix()).cwiseAbs().maxCoeff() < 1e-12);
    }
    for (int j = 0; j < p.model.size(); ++j) {
      CAPTURE(j);
      Matrix z(p.data.size(), d + 1);
      z << p.data.inputs.rowwise() - p.model.expert(j).gate.mean().transpose(), Vector::Ones(p.data.size());
      const Matrix hz = z.array().colwise() * h.col(j).array();
      const Matrix gram = z.transpose() * hz;
      const Matrix cross = hz.transpose() * p.data.targets;
      const double energy = (p.data.targets.rowwise().squaredNorm().array() * h.col(j).array()).sum();
      const ExpertStatistics& s = streamed[static_cast<std::size_t>(j)];
      CHECK((s.gram - gram).norm() <= 1e-11 * gram.norm());
      CHECK((s.cross - cross).norm() <= 1e-11 * cross.norm());
      CHECK(s.target_energy == doctest::Approx(energy).epsilon(1e-12));
      CHECK(s.weight == doctest::Approx(h.col(j).sum()).epsilon(1e-12));
      CHECK((from_matrix[static_cast<std::size_t>(j)].gram - gram).norm() <= 1e-11 * gram.norm());
    }
  }
}

#ifdef WSMOE_HAVE_OPENMP
namespace {

bool same_model(const Model& a, const Model& b) {
  if (a.size() != b.size()) return false;
  for (int j = 0; j < a.size(); ++j) {
    const Expert& x = a.expert(j);
    const Expert& y = b.expert(j);
    if (x.alpha != y.alpha || x.gate.mean() != y.gate.mean() || x.gate.covariance() != y.gate.covariance() ||
        x.beta != y.beta || x.variance != y.variance)
      return false;
  }
  return true;
}

}  // namespace

TEST_CASE("EM gives bitwise the same model and likelihood on 1, 2 and 3 threads where the passes run in parallel") {
  // 3 chunks and a ragged one, K = 12: N·K ≈ 1.5e5 point-expert pairs, above the parallel threshold.
  const Eigen::Index n = 3 * kChunkRows + 123;
  const Problem p = problem(n, 3, 2, 12, 11);
  const int saved = omp_get_max_threads();
  struct Outcome {
    Model plain, bounded;
    double ll_plain = 0.0, ll_bounded = 0.0, ll_test = 0.0;
    Matrix h, predicted;
  };
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    if (threads > 1) CHECK(runs_parallel(n, p.model.size()));
    Outcome o;
    o.plain = o.bounded = p.model;
    for (int i = 0; i < 3; ++i) o.ll_plain = em_iteration(o.plain, p.data, MStepOptions{});
    const TrustRegion region{p.model, Vector::Constant(p.model.size(), 0.05)};
    for (int i = 0; i < 3; ++i) o.ll_bounded = bounded_em_iteration(o.bounded, p.data, region, 1e-8);
    e_step(o.plain, p.data, o.h);
    o.ll_test = o.plain.log_likelihood(p.data);
    o.predicted = o.plain.predict_rows(p.data.inputs);
    return o;
  };
  const Outcome one = run(1);
  for (const int threads : {2, 3}) {
    CAPTURE(threads);
    const Outcome many = run(threads);
    CHECK(same_model(one.plain, many.plain));
    CHECK(same_model(one.bounded, many.bounded));
    CHECK(one.ll_plain == many.ll_plain);
    CHECK(one.ll_bounded == many.ll_bounded);
    CHECK(one.ll_test == many.ll_test);
    CHECK(one.h == many.h);
    CHECK(one.predicted == many.predicted);
  }
  omp_set_num_threads(saved);
  CHECK_FALSE(same_model(one.plain, p.model));  // the iterations did move the model
}
#endif
