// Numerics of §2: everything in log space, Cholesky, the χ² tail, KL.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/em.hpp"
#include "core/gaussian.hpp"
#include "core/linalg.hpp"
#include "core/model.hpp"
#include "core/rng.hpp"

using namespace wsmoe;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vector vec(std::initializer_list<double> values) {
  Vector v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v(i++) = x;
  return v;
}

Model two_narrow_experts() {
  Model model(1, 1);
  for (const double mean : {0.0, 1.0}) {
    Expert e;
    e.alpha = 0.5;
    e.gate = Gaussian(vec({mean}), Matrix::Constant(1, 1, 0.001));  // std 0.0316
    e.beta = Matrix(2, 1);
    e.beta << 1.0, mean;
    e.variance = 0.1;
    e.rls_p = Matrix::Identity(2, 2);
    model.add_expert(e);
  }
  return model;
}

Matrix random_spd(Rng& rng, int d) {
  Matrix a(d, d);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = rng.normal();
  return a * a.transpose() + 0.5 * Matrix::Identity(d, d);
}

}  // namespace

TEST_CASE("no density underflows: a point 1e3 standard deviations away") {
  const Model model = two_narrow_experts();
  const double std_dev = std::sqrt(0.001);
  for (const double x : {1.0 + 1e3 * std_dev, -1e3 * std_dev, 0.5 + 1e4 * std_dev}) {
    CAPTURE(x);
    const Vector xv = vec({x});
    const Vector y = vec({std::sin(x)});
    for (const auto& e : model.experts()) {
      const double log_p = e.gate.log_density(xv);
      CHECK(std::isfinite(log_p));
      CHECK(log_p < std::log(1e-300));  // the density itself would underflow
      CHECK(std::exp(log_p) == 0.0);
    }
    const Vector g = model.gating(xv);
    CHECK(g.allFinite());
    CHECK(g.sum() == doctest::Approx(1.0).epsilon(1e-14));
    // the nearer gate takes the point
    CHECK(g(x > 0.5 ? 1 : 0) == doctest::Approx(1.0).epsilon(1e-14));
    CHECK(model.predict(xv).allFinite());
    CHECK(std::isfinite(model.log_conditional(xv, y)));
    Vector log_h;
    const double joint = model.log_responsibilities(xv, y, log_h);
    CHECK(std::isfinite(joint));
    CHECK(log_h.allFinite());
    CHECK(log_h.array().exp().sum() == doctest::Approx(1.0).epsilon(1e-14));
  }
  // the same through the batched E-step
  Data far{Matrix(3, 1), Matrix(3, 1)};
  far.inputs << 1.0 + 1e3 * std_dev, -1e3 * std_dev, 0.5;
  far.targets << 0.0, 0.0, 1e3;  // the last one is also 3000 σ off every expert's line
  Matrix h;
  const double ll = e_step(model, far, h);
  CHECK(std::isfinite(ll));
  CHECK(h.allFinite());
  for (int i = 0; i < 3; ++i) CHECK(h.row(i).sum() == doctest::Approx(1.0).epsilon(1e-14));
  CHECK(std::isfinite(model.log_likelihood(far)));
  CHECK(std::isfinite(model.joint_log_likelihood(far)));
}

TEST_CASE("the batched row functions agree with the per-point ones, near and far") {
  Rng rng(3);
  Model model(2, 2);
  for (int k = 0; k < 4; ++k) {
    Expert e;
    e.alpha = 0.1 + 0.2 * k;
    e.gate = Gaussian(vec({rng.normal(), rng.normal()}), random_spd(rng, 2) * 0.01);
    e.beta = Matrix(3, 2);
    for (Eigen::Index i = 0; i < e.beta.size(); ++i) e.beta.data()[i] = rng.normal();
    e.variance = 0.05 + 0.1 * k;
    e.rls_p = Matrix::Identity(3, 3);
    model.add_expert(e);
  }
  model.normalise_priors();
  Data data{Matrix(40, 2), Matrix(40, 2)};
  for (int i = 0; i < 40; ++i) {
    const double scale = i < 30 ? 1.0 : 1e3;  // the last ten are ~1e4 gate standard deviations away
    for (int c = 0; c < 2; ++c) {
      data.inputs(i, c) = scale * rng.normal();
      data.targets(i, c) = rng.normal();
    }
  }
  const Matrix predicted = model.predict_rows(data.inputs);
  double ll = 0.0;
  double joint = 0.0;
  Vector log_h;
  for (int i = 0; i < 40; ++i) {
    const Vector x = data.inputs.row(i).transpose();
    const Vector y = data.targets.row(i).transpose();
    CHECK((predicted.row(i).transpose() - model.predict(x)).norm() < 1e-9 * (1.0 + model.predict(x).norm()));
    ll += model.log_conditional(x, y);
    joint += model.log_responsibilities(x, y, log_h);
    for (int k = 0; k < 4; ++k)
      CHECK(model.expert(k).gate.log_density_rows(data.inputs)(i) ==
            doctest::Approx(model.expert(k).gate.log_density(x)).epsilon(1e-12));
  }
  CHECK(predicted.allFinite());
  CHECK(model.log_likelihood(data) == doctest::Approx(ll).epsilon(1e-9));
  CHECK(model.joint_log_likelihood(data) == doctest::Approx(joint).epsilon(1e-12));
  Matrix h;
  CHECK(e_step(model, data, h) == doctest::Approx(joint).epsilon(1e-12));
  CHECK(h.allFinite());
}

TEST_CASE("a prior that decayed to 0 stays finite in log space") {
  Model model = two_narrow_experts();
  model.expert(1).alpha = 0.0;
  CHECK(std::isfinite(safe_log(0.0)));
  const Vector g = model.gating(vec({1.0}));
  CHECK(g.allFinite());
  CHECK(g.sum() == doctest::Approx(1.0).epsilon(1e-14));
  CHECK(std::isfinite(model.log_conditional(vec({1.0}), vec({2.0}))));
}

TEST_CASE("log_sum_exp edge cases") {
  CHECK(log_sum_exp(Vector()) == -kInf);
  CHECK(log_sum_exp(vec({-kInf, -kInf})) == -kInf);
  CHECK(log_sum_exp(vec({-kInf, 2.5})) == 2.5);
  CHECK(log_sum_exp(vec({3.0})) == 3.0);
  CHECK(log_sum_exp(vec({1000.0, 1000.0})) == doctest::Approx(1000.0 + std::log(2.0)).epsilon(1e-15));
  CHECK(log_sum_exp(vec({-1000.0, -1000.0})) == doctest::Approx(-1000.0 + std::log(2.0)).epsilon(1e-15));
  CHECK(log_sum_exp(vec({-1e6, 0.0})) == 0.0);
  CHECK(log_sum_exp(vec({kInf, 0.0})) == kInf);
  CHECK(log_sum_exp(vec({std::log(0.25), std::log(0.75)})) == doctest::Approx(0.0).epsilon(1e-15));
  CHECK(std::abs(log_sum_exp(vec({std::log(0.25), std::log(0.75)}))) < 1e-15);
}

TEST_CASE("log_chi2_survival against known values") {
  // χ² quantiles at 95%
  CHECK(log_chi2_survival(3.841458820694124, 1) == doctest::Approx(std::log(0.05)).epsilon(1e-10));
  CHECK(log_chi2_survival(5.991464547107979, 2) == doctest::Approx(std::log(0.05)).epsilon(1e-10));
  CHECK(log_chi2_survival(7.814727903251178, 3) == doctest::Approx(std::log(0.05)).epsilon(1e-10));
  CHECK(log_chi2_survival(18.307038053275146, 10) == doctest::Approx(std::log(0.05)).epsilon(1e-10));
  // dof 2: P(χ²_2 > v) = exp(−v/2), on both sides of the series / continued-fraction switch at v = 4
  for (const double v : {1e-8, 0.5, 3.0, 3.9999, 4.0, 4.0001, 10.0, 100.0, 1000.0, 1e5}) {
    CAPTURE(v);
    CHECK(log_chi2_survival(v, 2) == doctest::Approx(-v / 2.0).epsilon(1e-12));
  }
  // dof 1 near 0: log(1 − erf(sqrt(v/2))) ≈ −sqrt(2v/π)
  CHECK(log_chi2_survival(1e-10, 1) == doctest::Approx(std::log(std::erfc(std::sqrt(0.5e-10)))).epsilon(1e-8));
  CHECK(log_chi2_survival(0.0, 3) == 0.0);
  // far tail, where the probability underflows: dof 1, v = 2000 → log erfc(sqrt(1000))
  const double z = std::sqrt(1000.0);
  const double asymptotic = -z * z - std::log(z * std::sqrt(std::numbers::pi)) +
                            std::log(1.0 - 1.0 / (2 * z * z) + 3.0 / (4 * std::pow(z, 4)) - 15.0 / (8 * std::pow(z, 6)));
  const double far = log_chi2_survival(2000.0, 1);
  CHECK(std::isfinite(far));
  CHECK(far == doctest::Approx(asymptotic).epsilon(1e-10));
  CHECK(std::isfinite(log_chi2_survival(1e8, 5)));
  CHECK(log_chi2_survival(1e8, 5) < -4e7);
  // monotone in the value
  double previous = 0.0;
  for (double v = 0.1; v < 200.0; v *= 1.3) {
    const double s = log_chi2_survival(v, 3);
    CHECK(s < previous);
    previous = s;
  }
}

TEST_CASE("Gaussian: log density, Mahalanobis distance and log det from the Cholesky factor") {
  Rng rng(1);
  const Matrix sigma = random_spd(rng, 3);
  const Vector mu = vec({1.0, -2.0, 0.5});
  const Gaussian g(mu, sigma);
  const Vector x = vec({0.3, 0.1, -0.4});
  const Vector d = x - mu;
  const double m2 = d.dot(sigma.ldlt().solve(d));
  CHECK(g.mahalanobis2(x) == doctest::Approx(m2).epsilon(1e-12));
  CHECK(g.log_det() == doctest::Approx(std::log(sigma.determinant())).epsilon(1e-12));
  const double direct = -0.5 * (3.0 * std::log(2.0 * std::numbers::pi) + std::log(sigma.determinant()) + m2);
  CHECK(g.log_density(x) == doctest::Approx(direct).epsilon(1e-12));
  CHECK(log_isotropic_normal(vec({1.0, 2.0}), vec({0.5, 2.5}), 0.2) ==
        doctest::Approx(-std::log(2.0 * std::numbers::pi * 0.2) - 0.5 * 0.5 / 0.2).epsilon(1e-14));
}

TEST_CASE("a ridge only where a covariance does not factorise") {
  Gaussian g(vec({0.0, 0.0}), Matrix::Identity(2, 2));
  CHECK(g.set_covariance((Matrix(2, 2) << 2.0, 0.5, 0.5, 1.0).finished()) == 0.0);
  CHECK(g.covariance()(0, 0) == 2.0);
  const double ridge = g.set_covariance((Matrix(2, 2) << 1.0, 1.0, 1.0, 1.0).finished());  // singular
  CHECK(ridge > 0.0);
  CHECK(ridge < 1e-6);
  CHECK(std::isfinite(g.log_det()));
  CHECK(std::isfinite(g.log_density(vec({1.0, -1.0}))));
  Matrix zero = Matrix::Zero(2, 2);
  Eigen::LLT<Matrix> llt;
  CHECK(factorise_with_ridge(zero, llt) > 0.0);
  Matrix bad = Matrix::Constant(2, 2, std::numeric_limits<double>::quiet_NaN());
  CHECK_THROWS_AS(factorise_with_ridge(bad, llt), std::runtime_error);
}

TEST_CASE("kl_divergence") {
  Rng rng(2);
  const Gaussian p(vec({1.0, 2.0, 3.0}), random_spd(rng, 3));
  CHECK(std::abs(kl_divergence(p, p)) < 1e-14);
  const Gaussian copy(p.mean(), p.covariance());
  CHECK(std::abs(kl_divergence(p, copy)) < 1e-14);
  // KL(N(0, 1) ‖ N(1, 2)) = ½ (1/2 + 1/2 − 1 + log 2)
  const Gaussian a(vec({0.0}), Matrix::Constant(1, 1, 1.0));
  const Gaussian b(vec({1.0}), Matrix::Constant(1, 1, 2.0));
  CHECK(kl_divergence(a, b) == doctest::Approx(0.5 * std::log(2.0)).epsilon(1e-14));
  // KL(N(1, 2) ‖ N(0, 1)) = ½ (2 + 1 − 1 − log 2)
  CHECK(kl_divergence(b, a) == doctest::Approx(0.5 * (2.0 - std::log(2.0))).epsilon(1e-14));
  // general D = 3 against the textbook formula
  const Gaussian q(vec({0.0, 1.0, -1.0}), random_spd(rng, 3));
  const Matrix qi = q.covariance().inverse();
  const Vector dm = q.mean() - p.mean();
  const double want = 0.5 * ((qi * p.covariance()).trace() + dm.dot(qi * dm) - 3.0 +
                             std::log(q.covariance().determinant() / p.covariance().determinant()));
  CHECK(kl_divergence(p, q) == doctest::Approx(want).epsilon(1e-12));
  CHECK(kl_divergence(p, q) > 0.0);
}

TEST_CASE("Rng: fixed streams, uniform ranges, unbiased below, permutations") {
  Rng a(42);
  Rng b(42);
  for (int i = 0; i < 100; ++i) CHECK(a.next_u64() == b.next_u64());
  Rng r(7);
  double sum = 0.0;
  double sq = 0.0;
  const int n = 20000;
  int outside = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform(2.0, 3.0);
    outside += (u >= 2.0 && u < 3.0) ? 0 : 1;
    const double z = r.normal();
    sum += z;
    sq += z * z;
  }
  CHECK(outside == 0);
  CHECK(std::abs(sum / n) < 0.03);
  CHECK(sq / n == doctest::Approx(1.0).epsilon(0.05));
  auto perm = r.permutation(50);
  std::sort(perm.begin(), perm.end());
  for (int i = 0; i < 50; ++i) CHECK(perm[static_cast<std::size_t>(i)] == i);
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 3000; ++i) ++counts[r.below(3)];
  for (const int c : counts) CHECK(std::abs(c - 1000) < 120);
}
