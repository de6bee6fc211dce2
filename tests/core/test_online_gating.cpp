// Day learning (docs/design.md §3): the gating updates (4.1)–(4.4), the split test
// and the start of a new expert.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "core/gaussian.hpp"
#include "core/model.hpp"
#include "core/online.hpp"
#include "core/rng.hpp"

using namespace wsmoe;

namespace {

Vector vec(std::initializer_list<double> values) {
  Vector v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v(i++) = x;
  return v;
}

Expert scalar_expert(double alpha, double mean, double var, double slope, double bias, double noise, double p,
                     double denominator) {
  Expert e;
  e.alpha = alpha;
  e.gate = Gaussian(vec({mean}), Matrix::Constant(1, 1, var));
  e.beta = Matrix(2, 1);
  e.beta << slope, bias;
  e.variance = noise;
  e.rls_p = p * Matrix::Identity(2, 2);
  e.rls_denominator = denominator;
  return e;
}

/// The state of one scalar expert, updated by hand from the formulas of §3.
struct HandExpert {
  double alpha, mean, var, b1, b0, noise, d, zeta;  // b1 slope, b0 bias
  double p[2][2];
};

}  // namespace

TEST_CASE("online gating reproduces (4.1)-(4.4) on a hand-computed three-sample example") {
  OnlineOptions options;
  options.gate_adaptation = GateAdaptation::full;
  options.window = 4.0;            // L: large steps so that every term matters
  options.forgetting_factor = 0.9;
  options.forgetting = Forgetting::weighted;
  options.active_threshold = 0.0;  // update every expert

  Model model(1, 1);
  model.add_expert(scalar_expert(0.4, 0.0, 0.5, 1.0, 0.2, 0.1, 10.0, 1.0));
  model.add_expert(scalar_expert(0.6, 1.0, 0.8, -0.5, 0.7, 0.2, 20.0, 2.0));

  std::array<HandExpert, 2> hand{{
      {0.4, 0.0, 0.5, 1.0, 0.2, 0.1, 1.0, 0.0, {{10.0, 0.0}, {0.0, 10.0}}},
      {0.6, 1.0, 0.8, -0.5, 0.7, 0.2, 2.0, 0.0, {{20.0, 0.0}, {0.0, 20.0}}},
  }};
  const double xs[3] = {0.3, 0.9, 0.55};
  const double ys[3] = {0.4, 0.5, 0.6};
  const double pi = std::numbers::pi;
  const double inv_l = 1.0 / options.window;

  OnlineLearner learner(options);
  for (int n = 0; n < 3; ++n) {
    const double x = xs[n];
    const double y = ys[n];
    // (2.12): h_j ∝ α_j N(x; μ_j, Σ_j) N(y; b1 x + b0, σ_j²), computed with plain exp.
    double joint[2];
    for (int j = 0; j < 2; ++j) {
      const HandExpert& e = hand[j];
      const double gate = std::exp(-(x - e.mean) * (x - e.mean) / (2.0 * e.var)) / std::sqrt(2.0 * pi * e.var);
      const double r = y - (e.b1 * x + e.b0);
      const double expert = std::exp(-r * r / (2.0 * e.noise)) / std::sqrt(2.0 * pi * e.noise);
      joint[j] = e.alpha * gate * expert;
    }
    const double h[2] = {joint[0] / (joint[0] + joint[1]), joint[1] / (joint[0] + joint[1])};
    REQUIRE(h[0] > 0.05);  // both experts take part
    REQUIRE(h[1] > 0.05);
    for (int j = 0; j < 2; ++j) {
      HandExpert& e = hand[j];
      e.alpha += inv_l * (h[j] - e.alpha);           // (4.1)
      e.d = (1.0 - inv_l) * e.d + h[j];              // (4.4)
      const double step = h[j] / e.d;                // λ_j
      const double dx = x - e.mean;                  // old μ
      e.var += step * (dx * dx - e.var);             // (4.3)
      e.mean += step * dx;                           // (4.2)
      // RLS (3.7)–(3.8) on x̃ = [x, 1], weight h, forgetting 1 − (1 − λ) h, by hand in 2×2.
      const double lam = 1.0 - (1.0 - options.forgetting_factor) * h[j];
      const double xt[2] = {x, 1.0};
      const double px[2] = {e.p[0][0] * xt[0] + e.p[0][1] * xt[1], e.p[1][0] * xt[0] + e.p[1][1] * xt[1]};
      const double denom = lam / h[j] + xt[0] * px[0] + xt[1] * px[1];
      const double err = y - (e.b1 * x + e.b0);
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) e.p[a][b] = (e.p[a][b] - px[a] * px[b] / denom) / lam;
      const double gain0 = e.p[0][0] * xt[0] + e.p[0][1] * xt[1];
      const double gain1 = e.p[1][0] * xt[0] + e.p[1][1] * xt[1];
      e.b1 += h[j] * gain0 * err;
      e.b0 += h[j] * gain1 * err;
      e.zeta += h[j];
    }
    learner.update(model, vec({x}), vec({y}));

    for (int j = 0; j < 2; ++j) {
      CAPTURE(n);
      CAPTURE(j);
      const Expert& e = model.expert(j);
      const HandExpert& want = hand[static_cast<std::size_t>(j)];
      CHECK(e.alpha == doctest::Approx(want.alpha).epsilon(1e-12));
      CHECK(e.rls_denominator == doctest::Approx(want.d).epsilon(1e-12));
      CHECK(e.gate.mean()(0) == doctest::Approx(want.mean).epsilon(1e-12));
      CHECK(e.gate.covariance()(0, 0) == doctest::Approx(want.var).epsilon(1e-12));
      CHECK(e.swa == doctest::Approx(want.zeta).epsilon(1e-12));
      CHECK(e.beta(0, 0) == doctest::Approx(want.b1).epsilon(1e-10));
      CHECK(e.beta(1, 0) == doctest::Approx(want.b0).epsilon(1e-10));
      CHECK(e.rls_p(0, 0) == doctest::Approx(want.p[0][0]).epsilon(1e-10));
      CHECK(e.rls_p(0, 1) == doctest::Approx(want.p[0][1]).epsilon(1e-10));
      CHECK(e.rls_p(1, 1) == doctest::Approx(want.p[1][1]).epsilon(1e-10));
    }
  }
  // α stays a distribution under (4.1) since Σh = 1.
  CHECK(model.expert(0).alpha + model.expert(1).alpha == doctest::Approx(1.0).epsilon(1e-14));
}

TEST_CASE("gate adaptation fixed and mean leave what they promise") {
  for (const GateAdaptation mode : {GateAdaptation::fixed, GateAdaptation::mean}) {
    OnlineOptions options;
    options.gate_adaptation = mode;
    Model model(1, 1);
    model.add_expert(scalar_expert(0.5, 0.0, 0.5, 0.0, 0.0, 0.1, 10.0, 1.0));
    model.add_expert(scalar_expert(0.5, 1.0, 0.5, 0.0, 0.0, 0.1, 10.0, 1.0));
    OnlineLearner learner(options);
    learner.update(model, vec({0.3}), vec({0.2}));
    CHECK(model.expert(0).gate.covariance()(0, 0) == 0.5);
    CHECK(model.expert(1).gate.covariance()(0, 0) == 0.5);
    if (mode == GateAdaptation::fixed) {
      CHECK(model.expert(0).gate.mean()(0) == 0.0);
      CHECK(model.expert(1).gate.mean()(0) == 1.0);
    } else {
      CHECK(model.expert(0).gate.mean()(0) > 0.0);
      CHECK(model.expert(1).gate.mean()(0) < 1.0);
    }
    CHECK(model.expert(0).alpha != 0.5);  // α and D still update
    CHECK(model.expert(0).rls_denominator != 1.0);
  }
}

TEST_CASE("an expert under the active threshold only decays") {
  OnlineOptions options;
  options.gate_adaptation = GateAdaptation::full;
  options.active_threshold = 1e-10;
  Model model(1, 1);
  model.add_expert(scalar_expert(0.5, 0.0, 0.001, 0.0, 0.0, 0.1, 200.0, 1.0));
  model.add_expert(scalar_expert(0.5, 10.0, 0.001, 0.0, 0.0, 0.1, 200.0, 1.0));
  const Expert far_before = model.expert(1);
  OnlineLearner learner(options);
  learner.update(model, vec({0.0}), vec({0.0}));
  const Expert& far = model.expert(1);
  CHECK(far.alpha == doctest::Approx(0.5 * (1.0 - 1.0 / 25.0)).epsilon(1e-12));
  CHECK(far.rls_denominator == doctest::Approx(1.0 - 1.0 / 25.0).epsilon(1e-12));
  CHECK(far.gate.mean() == far_before.gate.mean());
  CHECK(far.gate.covariance() == far_before.gate.covariance());
  CHECK(far.beta == far_before.beta);
  CHECK(far.rls_p == far_before.rls_p);
}

TEST_CASE("density split test") {
  OnlineOptions options;
  options.splitting_threshold = 1e-60;
  options.gate_variance = 0.001;
  OnlineLearner learner(options);
  Model model(1, 1);
  CHECK(learner.needs_new_expert(model, vec({3.0})));  // K = 0
  model.add_expert(scalar_expert(1.0, 5.0, 0.001, 0.0, 0.0, 0.1, 200.0, 1.0));
  // p(x) = thr at r = sqrt(2 v (log p_max − log thr)), p_max = 1/sqrt(2π v).
  const double v = 0.001;
  const double log_pmax = -0.5 * std::log(2.0 * std::numbers::pi * v);
  const double r = std::sqrt(2.0 * v * (log_pmax - std::log(1e-60)));
  CHECK(r == doctest::Approx(0.5305).epsilon(1e-3));  // docs/design.md §3: ≈ 0.53 for 1e-60
  CHECK_FALSE(learner.needs_new_expert(model, vec({5.0})));
  CHECK_FALSE(learner.needs_new_expert(model, vec({5.0 + 0.999 * r})));
  CHECK_FALSE(learner.needs_new_expert(model, vec({5.0 - 0.999 * r})));
  CHECK(learner.needs_new_expert(model, vec({5.0 + 1.001 * r})));
  CHECK(learner.needs_new_expert(model, vec({5.0 - 1.001 * r})));
  // Any gate covering x is enough.
  model.add_expert(scalar_expert(0.5, 5.0 + 1.5 * r, 0.001, 0.0, 0.0, 0.1, 200.0, 1.0));
  CHECK_FALSE(learner.needs_new_expert(model, vec({5.0 + 1.001 * r})));
  // A threshold far below every double still works, since it is compared as a log.
  OnlineOptions tiny = options;
  tiny.splitting_threshold = 1e-300;
  OnlineLearner tiny_learner(tiny);
  const double r_tiny = std::sqrt(2.0 * v * (log_pmax - std::log(1e-300)));
  CHECK_FALSE(tiny_learner.needs_new_expert(model, vec({5.0 - 0.999 * r_tiny})));
  CHECK(tiny_learner.needs_new_expert(model, vec({5.0 - 1.001 * r_tiny})));
}

TEST_CASE("mahalanobis split test, measured with the gate's Σ (split_covariance = gate)") {
  OnlineOptions options;
  options.split_test = SplitTest::mahalanobis;
  options.split_covariance = SplitCovariance::gate;
  options.splitting_threshold = 0.05;
  OnlineLearner learner(options);
  SUBCASE("D = 1: new when d² exceeds the χ²_1 95% quantile 3.8415") {
    Model model(1, 1);
    model.add_expert(scalar_expert(1.0, 2.0, 4.0, 0.0, 0.0, 0.1, 200.0, 1.0));  // std 2
    const double q = 3.841458820694124;
    CHECK_FALSE(learner.needs_new_expert(model, vec({2.0 + 2.0 * std::sqrt(q * 0.999)})));
    CHECK(learner.needs_new_expert(model, vec({2.0 + 2.0 * std::sqrt(q * 1.001)})));
    CHECK(learner.needs_new_expert(model, vec({2.0 - 2.0 * std::sqrt(q * 1.001)})));
  }
  SUBCASE("D = 2: P(χ²_2 > d²) = exp(−d²/2), scale free") {
    Model model(2, 1);
    Expert e;
    e.gate = Gaussian(vec({0.0, 0.0}), (Matrix(2, 2) << 1e6, 0.0, 0.0, 1e-6).finished());
    e.beta = Matrix::Zero(3, 1);
    e.rls_p = Matrix::Identity(3, 3);
    model.add_expert(e);
    const double q = 2.0 * std::log(1.0 / 0.05);  // 5.99
    // along each axis in its own units
    CHECK_FALSE(learner.needs_new_expert(model, vec({1e3 * std::sqrt(q * 0.999), 0.0})));
    CHECK(learner.needs_new_expert(model, vec({1e3 * std::sqrt(q * 1.001), 0.0})));
    CHECK_FALSE(learner.needs_new_expert(model, vec({0.0, 1e-3 * std::sqrt(q * 0.999)})));
    CHECK(learner.needs_new_expert(model, vec({0.0, 1e-3 * std::sqrt(q * 1.001)})));
  }
}

TEST_CASE("split_covariance = initial (default) measures every gate at gate_variance·I") {
  OnlineOptions options;
  REQUIRE(options.split_covariance == SplitCovariance::initial);
  options.gate_variance = 0.001;
  const double v = 0.001;
  const double log_pmax = -0.5 * std::log(2.0 * std::numbers::pi * v);
  const double r = std::sqrt(2.0 * v * (log_pmax - std::log(options.splitting_threshold)));
  Model model(1, 1);
  model.add_expert(scalar_expert(1.0, 5.0, 0.5, 0.0, 0.0, 0.1, 200.0, 1.0));  // a gate the night widened
  OnlineLearner initial(options);
  CHECK_FALSE(initial.needs_new_expert(model, vec({5.0 + 0.999 * r})));
  CHECK(initial.needs_new_expert(model, vec({5.0 + 1.001 * r})));
  CHECK(initial.needs_new_expert(model, vec({8.0})));
  options.split_covariance = SplitCovariance::gate;
  OnlineLearner gate(options);
  CHECK_FALSE(gate.needs_new_expert(model, vec({5.0 + 1.001 * r})));
  CHECK_FALSE(gate.needs_new_expert(model, vec({8.0})));  // 4.2 std away, density 1e-4 ≫ 1e-60
  // Mahalanobis at the initial width: d² = (x − μ)²/gate_variance
  OnlineOptions maha;
  maha.split_test = SplitTest::mahalanobis;
  maha.splitting_threshold = 0.05;
  maha.gate_variance = 4.0;
  OnlineLearner m(maha);
  const double q = 3.841458820694124;
  CHECK_FALSE(m.needs_new_expert(model, vec({5.0 + 2.0 * std::sqrt(q * 0.999)})));
  CHECK(m.needs_new_expert(model, vec({5.0 + 2.0 * std::sqrt(q * 1.001)})));
}

TEST_CASE("a new expert starts as §3 step 1 says") {
  OnlineOptions options;
  options.gate_variance = 0.01;
  options.p_init = 123.0;
  options.expert_variance = 0.25;
  OnlineLearner learner(options);
  Rng rng(5);
  Model model(2, 2);
  Expert a;
  a.alpha = 0.3;
  a.gate = Gaussian(vec({0.0, 0.0}), Matrix::Identity(2, 2));
  a.beta = Matrix::Constant(3, 2, 0.5);
  a.rls_p = Matrix::Identity(3, 3);
  a.age = 4.0;
  Expert b = a;
  b.alpha = 0.7;
  b.gate = Gaussian(vec({10.0, 0.0}), Matrix::Identity(2, 2));
  b.beta = Matrix::Constant(3, 2, -2.0);
  model.add_expert(a);
  model.add_expert(b);

  const Vector x = vec({3.0, -1.0});
  const Vector y = vec({0.7, -0.4});
  learner.add_expert(model, x, y, rng);
  REQUIRE(model.size() == 3);
  CHECK(model.expert(0).alpha == doctest::Approx(0.3 * 2.0 / 3.0).epsilon(1e-15));
  CHECK(model.expert(1).alpha == doctest::Approx(0.7 * 2.0 / 3.0).epsilon(1e-15));
  const Expert& e = model.expert(2);
  CHECK(e.alpha == doctest::Approx(1.0 / 3.0).epsilon(1e-15));
  CHECK(e.gate.mean() == x);
  CHECK(e.gate.covariance() == (0.01 * Matrix::Identity(2, 2)).eval());
  CHECK(e.rls_p == (123.0 * Matrix::Identity(3, 3)).eval());
  CHECK(e.rls_denominator == 1.0);
  CHECK(e.age == 1.0);
  CHECK(e.swa == 0.0);
  CHECK(e.variance == 0.25);
  Matrix want_beta = Matrix::Zero(3, 2);  // β = [0; yᵀ]: no slope, bias y
  want_beta.row(2) = y.transpose();
  CHECK(e.beta == want_beta);
  CHECK(e.predict(x) == y);
  CHECK(model.gating(x)(2) > 0.999);  // the new expert owns its point
}

TEST_CASE("new expert: K = 0 gets α = 1; nearest copies the nearest gate's β; random is uniform in range") {
  Rng rng(9);
  SUBCASE("empty model") {
    OnlineOptions options;
    OnlineLearner learner(options);
    Model model(1, 1);
    learner.add_expert(model, vec({1.0}), vec({2.0}), rng);
    CHECK(model.size() == 1);
    CHECK(model.expert(0).alpha == 1.0);
  }
  SUBCASE("nearest") {
    OnlineOptions options;
    options.new_expert = NewExpert::nearest;
    OnlineLearner learner(options);
    Model model(1, 1);
    learner.add_expert(model, vec({1.0}), vec({2.0}), rng);  // empty: own point
    CHECK(model.expert(0).beta(1, 0) == 2.0);
    model.add_expert(scalar_expert(0.5, 5.0, 0.001, 3.0, -1.0, 0.1, 200.0, 1.0));
    learner.add_expert(model, vec({4.0}), vec({7.0}), rng);
    CHECK(model.expert(2).beta == model.expert(1).beta);
  }
  SUBCASE("random") {
    OnlineOptions options;
    options.new_expert = NewExpert::random;
    options.expert_init_range = 0.5;
    OnlineLearner learner(options);
    Model model(3, 2);
    double largest = 0.0;
    for (int i = 0; i < 50; ++i) {
      learner.add_expert(model, vec({1.0 * i, 0.0, 0.0}), vec({2.0, 1.0}), rng);
      largest = std::max(largest, model.expert(i).beta.cwiseAbs().maxCoeff());
    }
    CHECK(largest <= 0.5);
    CHECK(largest > 0.45);
    CHECK(model.expert(0).beta != model.expert(1).beta);
  }
}

TEST_CASE("learn: split, then the update of steps 2-5 on the new expert too") {
  OnlineOptions options;
  OnlineLearner learner(options);
  Rng rng(3);
  Model model(1, 1);
  CHECK(learner.learn(model, vec({1.0}), vec({0.5}), rng));
  REQUIRE(model.size() == 1);
  // h = 1 for the only expert: α stays 1, D = (1 − 1/L)·1 + 1, ζ = 1.
  CHECK(model.expert(0).alpha == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(model.expert(0).rls_denominator == doctest::Approx(2.0 - 1.0 / 25.0).epsilon(1e-15));
  CHECK(model.expert(0).swa == doctest::Approx(1.0).epsilon(1e-15));
  CHECK_FALSE(learner.learn(model, vec({1.01}), vec({0.5}), rng));  // covered
  CHECK(model.size() == 1);
  CHECK(learner.learn(model, vec({1.01}), vec({0.5}), rng, true));  // forced
  CHECK(model.size() == 2);
  CHECK(learner.learn(model, vec({5.0}), vec({0.5}), rng));  // far away
  CHECK(model.size() == 3);
}
