// Recursive least squares (3.7)–(3.8) of one linear expert, against the closed
// forms it must reproduce.
#include <doctest/doctest.h>

#include <cmath>

#include "core/rls.hpp"
#include "core/rng.hpp"
#include "core/types.hpp"

using namespace wsmoe;

namespace {

Matrix random_matrix(Rng& rng, Eigen::Index rows, Eigen::Index cols, double scale = 1.0) {
  Matrix a(rows, cols);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = scale * rng.normal();
  return a;
}

/// X̃ = [X, 1].
Matrix augmented(const Matrix& x) {
  Matrix xt(x.rows(), x.cols() + 1);
  xt.leftCols(x.cols()) = x;
  xt.col(x.cols()).setOnes();
  return xt;
}

double relative_error(const Matrix& a, const Matrix& b) { return (a - b).norm() / std::max(b.norm(), 1e-300); }

/// Runs RLS over every row with per-row weight and constant forgetting; returns β (P in `p`).
Matrix run_rls(const Matrix& xt, const Matrix& y, const Matrix& beta0, double p0, const Vector& weights,
               double forgetting, Matrix& p) {
  Matrix beta = beta0;
  p = p0 * Matrix::Identity(xt.cols(), xt.cols());
  for (Eigen::Index n = 0; n < xt.rows(); ++n)
    rls_update(beta, p, xt.row(n).transpose(), y.row(n).transpose(), weights(n), forgetting);
  return beta;
}

void check_ridge(int outputs, std::uint64_t seed) {
  Rng rng(seed);
  const int n = 60;
  const int d = 3;
  const double p0 = 200.0;
  const Matrix x = random_matrix(rng, n, d, 2.0);
  const Matrix xt = augmented(x);
  const Matrix true_beta = random_matrix(rng, d + 1, outputs);
  const Matrix y = xt * true_beta + random_matrix(rng, n, outputs, 0.3);
  const Matrix beta0 = random_matrix(rng, d + 1, outputs);

  Matrix p;
  const Matrix beta = run_rls(xt, y, beta0, p0, Vector::Ones(n), 1.0, p);

  const Matrix a = xt.transpose() * xt + Matrix::Identity(d + 1, d + 1) / p0;
  const Matrix ridge = a.ldlt().solve(xt.transpose() * y + beta0 / p0);
  CHECK(relative_error(beta, ridge) < 1e-8);
  // P is the inverse of the regularised gram.
  CHECK(relative_error(p, a.inverse()) < 1e-8);
}

}  // namespace

TEST_CASE("RLS with forgetting 1 and weight 1 is the ridge solution, M = 1") {
  check_ridge(1, 11);
  check_ridge(1, 12);
}

TEST_CASE("RLS with forgetting 1 and weight 1 is the ridge solution, M = 2") {
  check_ridge(2, 21);
  check_ridge(2, 22);
}

TEST_CASE("RLS with weights and forgetting is the exponentially weighted ridge solution") {
  // Minimiser of λ^N ‖β − β0‖²/p0 + Σ_n λ^{N−n} w_n ‖y_n − βᵀx̃_n‖²:
  //   (λ^N I/p0 + Σ λ^{N−n} w_n x̃x̃ᵀ)⁻¹ (λ^N β0/p0 + Σ λ^{N−n} w_n x̃ y ᵀ).
  Rng rng(31);
  const int n = 40;
  const int d = 2;
  const int m = 2;
  const double p0 = 50.0;
  const double lambda = 0.97;
  const Matrix xt = augmented(random_matrix(rng, n, d));
  const Matrix y = random_matrix(rng, n, m);
  const Matrix beta0 = random_matrix(rng, d + 1, m);
  Vector w(n);
  for (int i = 0; i < n; ++i) w(i) = rng.uniform(0.1, 1.0);

  Matrix p;
  const Matrix beta = run_rls(xt, y, beta0, p0, w, lambda, p);

  Matrix a = std::pow(lambda, n) * Matrix::Identity(d + 1, d + 1) / p0;
  Matrix b = std::pow(lambda, n) * beta0 / p0;
  for (int i = 0; i < n; ++i) {
    const double c = std::pow(lambda, n - 1 - i) * w(i);
    a += c * xt.row(i).transpose() * xt.row(i);
    b += c * xt.row(i).transpose() * y.row(i);
  }
  CHECK(relative_error(beta, a.ldlt().solve(b)) < 1e-8);
  CHECK(relative_error(p, a.inverse()) < 1e-8);
}

TEST_CASE("RLS keeps P symmetric") {
  Rng rng(41);
  const Matrix xt = augmented(random_matrix(rng, 200, 4));
  const Matrix y = random_matrix(rng, 200, 1);
  Matrix p;
  run_rls(xt, y, Matrix::Zero(5, 1), 200.0, Vector::Constant(200, 0.7), 0.95, p);
  CHECK((p - p.transpose()).norm() == 0.0);
}

TEST_CASE("effective_forgetting") {
  // weighted: 1 − (1 − λ) w
  CHECK(effective_forgetting(0.95, 1.0, true) == doctest::Approx(0.95).epsilon(1e-15));
  CHECK(effective_forgetting(0.95, 0.0, true) == 1.0);
  CHECK(effective_forgetting(0.95, 0.5, true) == doctest::Approx(0.975).epsilon(1e-15));
  CHECK(effective_forgetting(0.8, 1e-3, true) == doctest::Approx(1.0 - 0.2e-3).epsilon(1e-15));
  // literal: λ whatever the weight
  CHECK(effective_forgetting(0.95, 1.0, false) == 0.95);
  CHECK(effective_forgetting(0.95, 1e-3, false) == 0.95);
  CHECK(effective_forgetting(0.95, 0.0, false) == 0.95);
}
