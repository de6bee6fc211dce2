// The row figures kept from one model to the next (core/row_figures_cache.hpp): after any change of any
// experts, every figure bitwise what a fresh pass gives, and only the rows the changed experts reach
// passed again.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core/linalg.hpp"
#include "core/random_mixture.hpp"
#include "core/rng.hpp"
#include "core/row_figures_cache.hpp"

using namespace wsmoe;

namespace {

using Problem = testing::RandomMixture;
constexpr auto problem = testing::random_mixture;

/// Whether the cache's figures are bitwise those of a fresh pass with `model`.
bool as_fresh(RowFiguresCache& cache, const Model& model) {
  const RowFigures& kept = cache.figures(model);
  const RowFigures fresh = row_figures(model, cache.data());
  return same_bits(kept.log_joint, fresh.log_joint) && same_bits(kept.log_gate, fresh.log_gate) &&
         same_bits(kept.predicted, fresh.predicted) && same_bits(kept.log_likelihood(), fresh.log_likelihood());
}

/// Moves expert j's gate mean by `step` along every input, keeping its covariance.
void move_gate(Model& model, int j, double step) {
  Gaussian& gate = model.expert(j).gate;
  gate = Gaussian(gate.mean().array() + step, gate.covariance());
}

}  // namespace

TEST_CASE("a model unchanged since the last call passes no row") {
  Problem p = problem(600, 3, 2, 200, 1e-4, 11);
  RowFiguresCache cache(p.data);
  CHECK(as_fresh(cache, p.model));
  CHECK(cache.rows_passed() == 600);
  CHECK(as_fresh(cache, p.model));
  CHECK(cache.rows_passed() == 0);
}

TEST_CASE("a few experts that move pass again only the rows they reach, bitwise as a fresh pass") {
  Problem p = problem(600, 3, 2, 200, 1e-4, 12);
  RowFiguresCache cache(p.data);
  CHECK(as_fresh(cache, p.model));
  Rng rng(5);
  for (int step = 0; step < 20; ++step) {
    const int j = static_cast<int>(rng.below(200));
    switch (step % 4) {
      case 0: move_gate(p.model, j, 0.01); break;
      case 1: p.model.expert(j).beta(0, 0) += 0.5; break;
      case 2: p.model.expert(j).variance *= 2.0; break;
      case 3: p.model.expert(j).alpha *= 3.0; break;
    }
    CAPTURE(step);
    CHECK(as_fresh(cache, p.model));
    CHECK(cache.rows_passed() > 0);
    CHECK(cache.rows_passed() < 100);  // one narrow expert reaches a few of the 600 rows
  }
}

TEST_CASE("an expert that moves onto other rows changes them, and those it left") {
  Problem p = problem(400, 2, 1, 100, 1e-4, 13);
  RowFiguresCache cache(p.data);
  CHECK(as_fresh(cache, p.model));
  // Expert 0 jumps to where row 7 is, far from where it was: both neighbourhoods are passed again.
  Gaussian& gate = p.model.expert(0).gate;
  const Vector was = gate.mean();
  gate = Gaussian(p.data.inputs.row(7).transpose(), gate.covariance());
  CHECK(as_fresh(cache, p.model));
  const Eigen::Index moved = cache.rows_passed();
  CHECK(moved >= 2);
  // Widening it until it dominates every row passes them all again.
  p.model.expert(0).alpha = 1e6;
  p.model.expert(0).gate = Gaussian(was, 10.0 * Matrix::Identity(2, 2));
  CHECK(as_fresh(cache, p.model));
  CHECK(cache.rows_passed() == 400);
}

TEST_CASE("wide gates, a NaN expert and a change of size are passed as a fresh pass would") {
  SUBCASE("every expert reaches every row") {
    Problem p = problem(300, 2, 1, 40, 10.0, 14);
    RowFiguresCache cache(p.data);
    CHECK(as_fresh(cache, p.model));
    move_gate(p.model, 3, 0.1);
    CHECK(as_fresh(cache, p.model));
    CHECK(cache.rows_passed() == 300);
  }
  SUBCASE("a NaN in one expert") {
    Problem p = problem(300, 2, 1, 100, 1e-4, 15);
    RowFiguresCache cache(p.data);
    CHECK(as_fresh(cache, p.model));
    p.model.expert(5).beta(0, 0) = std::numeric_limits<double>::quiet_NaN();
    CHECK(as_fresh(cache, p.model));
    CHECK(cache.rows_passed() == 300);  // a NaN term is never negligible: every row is passed again
    p.model.expert(5).beta(0, 0) = 0.25;
    CHECK(as_fresh(cache, p.model));
  }
  SUBCASE("an expert added, then removed") {
    Problem p = problem(300, 2, 1, 100, 1e-4, 16);
    RowFiguresCache cache(p.data);
    CHECK(as_fresh(cache, p.model));
    Model grown = p.model;
    grown.add_expert(p.model.expert(0));
    CHECK(as_fresh(cache, grown));
    CHECK(cache.rows_passed() == 300);
    CHECK(as_fresh(cache, p.model));
    CHECK(cache.rows_passed() == 300);
  }
  SUBCASE("a −0 that was a +0 counts as a change") {
    Problem p = problem(200, 2, 1, 50, 1e-4, 17);
    p.model.expert(2).beta(1, 0) = 0.0;
    RowFiguresCache cache(p.data);
    CHECK(as_fresh(cache, p.model));
    p.model.expert(2).beta(1, 0) = -0.0;
    CHECK(as_fresh(cache, p.model));
    CHECK(cache.rows_passed() > 0);
  }
}

TEST_CASE("same_bits tells −0 from +0 and a NaN from a number") {
  CHECK(same_bits(1.5, 1.5));
  CHECK_FALSE(same_bits(0.0, -0.0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(same_bits(nan, nan));
  CHECK_FALSE(same_bits(nan, 1.0));
  CHECK(same_bits(Matrix::Ones(2, 3), Matrix::Ones(2, 3)));
  CHECK_FALSE(same_bits(Matrix::Ones(2, 3), Matrix::Ones(3, 2)));
}
