// The experts packed for day learning (core/online_experts.hpp) and the pass over a day's samples
// (OnlineLearner::learn_pass): the packed kernels give the Model's own densities and
// responsibilities, the experts go back to the model whole, and a pass is bitwise the per-sample
// steps.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "core/gaussian.hpp"
#include "core/learner.hpp"
#include "core/model.hpp"
#include "core/online.hpp"
#include "core/online_experts.hpp"
#include "core/rng.hpp"

using namespace wsmoe;

namespace {

/// K experts in D dimensions with M outputs: random means, full covariances, β, σ², α, D_k and ζ_k.
Model random_model(int k, int d, int m, std::uint64_t seed) {
  Rng rng(seed);
  Model model(d, m);
  for (int j = 0; j < k; ++j) {
    Expert e;
    Vector mean(d);
    for (int i = 0; i < d; ++i) mean(i) = rng.uniform(-1.0, 1.0);
    Matrix a(d, d);
    for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = rng.uniform(-0.5, 0.5);
    e.gate = Gaussian(mean, a * a.transpose() + 0.05 * Matrix::Identity(d, d));
    e.beta = Matrix(d + 1, m);
    for (Eigen::Index i = 0; i < e.beta.size(); ++i) e.beta.data()[i] = rng.uniform(-1.0, 1.0);
    e.variance = rng.uniform(0.05, 0.5);
    e.rls_p = 10.0 * Matrix::Identity(d + 1, d + 1);
    e.alpha = rng.uniform(0.1, 1.0);
    e.rls_denominator = rng.uniform(1.0, 5.0);
    e.swa = rng.uniform(0.0, 3.0);
    model.add_expert(std::move(e));
  }
  model.normalise_priors();
  return model;
}

Vector random_point(int d, Rng& rng) {
  Vector x(d);
  for (int i = 0; i < d; ++i) x(i) = rng.uniform(-1.0, 1.0);
  return x;
}

Data sample_data(int n, int d, int m, std::uint64_t seed) {
  Rng rng(seed);
  Data data{Matrix(n, d), Matrix(n, m)};
  for (Eigen::Index i = 0; i < data.inputs.size(); ++i) data.inputs.data()[i] = rng.uniform(-1.0, 1.0);
  for (Eigen::Index i = 0; i < data.targets.size(); ++i) data.targets.data()[i] = rng.normal();
  return data;
}

void check_same_experts(const Model& a, const Model& b) {
  REQUIRE(a.size() == b.size());
  for (int j = 0; j < a.size(); ++j) {
    const Expert& x = a.expert(j);
    const Expert& y = b.expert(j);
    CHECK(x.alpha == y.alpha);
    CHECK(x.rls_denominator == y.rls_denominator);
    CHECK(x.swa == y.swa);
    CHECK(x.gate.mean() == y.gate.mean());
    CHECK(x.gate.covariance() == y.gate.covariance());
    CHECK(x.beta == y.beta);
    CHECK(x.rls_p == y.rls_p);
  }
}

}  // namespace

TEST_CASE("packed distances and responsibilities are the Model's (relative 1e-12)") {
  for (const int d : {1, 2, 3, 8}) {
    for (const int m : {1, 2}) {
      const Model model = random_model(13, d, m, 100 + d * 10 + m);
      OnlineExperts packed(model);
      Rng rng(5);
      for (int trial = 0; trial < 5; ++trial) {
        const Vector x = random_point(d, rng);
        Vector y(m);
        for (int o = 0; o < m; ++o) y(o) = rng.normal();
        Eigen::ArrayXd maha;
        packed.mahalanobis2(x.data(), maha);
        Eigen::ArrayXd squared;
        packed.squared_distances(x.data(), squared);
        for (int j = 0; j < model.size(); ++j) {
          CHECK(maha(j) == doctest::Approx(model.expert(j).gate.mahalanobis2(x)).epsilon(1e-12));
          CHECK(squared(j) == doctest::Approx((x - model.expert(j).gate.mean()).squaredNorm()).epsilon(1e-12));
          CHECK(packed.half_neg_log_det()(j) == -0.5 * model.expert(j).gate.log_det());
        }
        Vector log_h;
        const double joint = model.log_responsibilities(x, y, log_h);
        Eigen::ArrayXd h;
        CHECK(packed.responsibilities(x.data(), y.data(), h) == doctest::Approx(joint).epsilon(1e-12));
        for (int j = 0; j < model.size(); ++j)
          CHECK(h(j) == doctest::Approx(std::exp(log_h(j))).epsilon(1e-12).scale(1e-300));
        CHECK(h.sum() == doctest::Approx(1.0).epsilon(1e-14));
      }
    }
  }
}

TEST_CASE("packed distances of a strongly correlated gate (condition number about 1e8), relative 1e-6") {
  for (const int d : {2, 4}) {
    Model model(d, 1);
    Rng rng(21);
    for (int j = 0; j < 3; ++j) {
      Vector direction(d);
      for (int i = 0; i < d; ++i) direction(i) = rng.uniform(-1.0, 1.0);
      direction.normalize();
      Expert e;
      e.gate = Gaussian(Vector::Zero(d), direction * direction.transpose() + 1e-8 * Matrix::Identity(d, d));
      e.beta = Matrix::Zero(d + 1, 1);
      e.rls_p = Matrix::Identity(d + 1, d + 1);
      model.add_expert(std::move(e));
    }
    OnlineExperts packed(model);
    for (int trial = 0; trial < 20; ++trial) {
      const Vector x = 0.01 * random_point(d, rng);
      Eigen::ArrayXd maha;
      packed.mahalanobis2(x.data(), maha);
      for (int j = 0; j < model.size(); ++j)
        CHECK(maha(j) == doctest::Approx(model.expert(j).gate.mahalanobis2(x)).epsilon(1e-6));
    }
  }
}

TEST_CASE("an update of a model without experts changes nothing") {
  Model model(2, 1);
  OnlineLearner learner(OnlineOptions{});
  learner.update(model, Vector::Zero(2), Vector::Zero(1));
  CHECK(model.size() == 0);
  OnlineExperts packed(model);
  Eigen::ArrayXd h;
  const double x[2] = {0.0, 0.0}, y = 0.0;
  CHECK(packed.responsibilities(x, &y, h) == -std::numeric_limits<double>::infinity());
  CHECK(h.size() == 0);
}

TEST_CASE("the chi-squared split test is log P(chi2_D > d2) >= log threshold, for any threshold") {
  for (const int d : {1, 2, 5}) {
    for (const double threshold : {0.5, 1e-3, 1e-40, 1e-300, 1.0, 0.0, 2.0}) {
      CAPTURE(d);
      CAPTURE(threshold);
      OnlineOptions options;
      options.split_test = SplitTest::mahalanobis;
      options.splitting_threshold = threshold;
      options.gate_variance = 1.0;
      OnlineLearner learner(options);
      Model model(d, 1);
      Rng rng(8);
      learner.add_expert(model, Vector::Zero(d), Vector::Zero(1), rng);
      for (int trial = 0; trial < 200; ++trial) {
        const double d2 = trial == 0 ? 0.0 : rng.uniform(0.0, 3000.0) * rng.uniform(0.0, 1.0);
        Vector x = Vector::Zero(d);
        x(0) = std::sqrt(d2);
        const double measured = x.squaredNorm();  // the d² the test sees, after the rounding of sqrt
        const bool covered = log_chi2_survival(measured, d) >= std::log(threshold);
        CHECK(learner.needs_new_expert(model, x) == !covered);
      }
    }
  }
}

TEST_CASE("responsibilities too small for a normal double are exactly 0, and the rest still sum to 1") {
  Model model(1, 1);
  for (const double mean : {0.0, 50.0}) {
    Expert e;
    e.gate = Gaussian(Vector::Constant(1, mean), Matrix::Constant(1, 1, 0.01));
    e.beta = Matrix::Zero(2, 1);
    e.rls_p = Matrix::Identity(2, 2);
    e.alpha = 0.5;
    model.add_expert(std::move(e));
  }
  OnlineExperts packed(model);
  const double x = 0.1, y = 0.0;
  Eigen::ArrayXd h;
  packed.responsibilities(&x, &y, h);
  CHECK(h(0) == 1.0);
  CHECK(h(1) == 0.0);  // exp of about −1.2e5: not the 5e-309 of a clamped vectorised exp
}

TEST_CASE("packing moves the experts out and back whole, with the packed alpha, D and zeta") {
  Model model = random_model(6, 2, 1, 7);
  const Model original = model;
  {
    OnlineExperts packed(model);
    CHECK(model.size() == 0);  // out of the model while packed
    CHECK(packed.size() == 6);
    packed.alpha()(2) = 0.125;
    packed.denominator()(3) = 9.0;
    packed.activity()(4) = 2.5;
  }
  REQUIRE(model.size() == 6);
  Model expected = original;
  expected.expert(2).alpha = 0.125;
  expected.expert(3).rls_denominator = 9.0;
  expected.expert(4).swa = 2.5;
  check_same_experts(model, expected);

  const OnlineExperts copy(static_cast<const Model&>(model));  // read-only: the model keeps its experts
  CHECK(model.size() == 6);
  CHECK(copy.size() == 6);
}

TEST_CASE("a pass is bitwise the per-sample steps, for every option that changes the path") {
  struct Variant {
    std::string name;
    OnlineOptions options;
  };
  std::vector<Variant> variants(5);
  variants[0].name = "defaults";
  variants[0].options.splitting_threshold = 1e-2;
  variants[1].name = "full gate adaptation, gate covariance in the split test";
  variants[1].options.gate_adaptation = GateAdaptation::full;
  variants[1].options.split_covariance = SplitCovariance::gate;
  variants[1].options.splitting_threshold = 10.0;  // above the widened gates' peak density
  variants[2].name = "chi-squared split test, nearest start";
  variants[2].options.split_test = SplitTest::mahalanobis;
  variants[2].options.splitting_threshold = 1e-3;
  variants[2].options.new_expert = NewExpert::nearest;
  variants[3].name = "random start, literal forgetting, every expert active";
  variants[3].options.new_expert = NewExpert::random;
  variants[3].options.forgetting = Forgetting::literal;
  variants[3].options.active_threshold = 0.0;
  variants[3].options.splitting_threshold = 1e-2;
  variants[4].name = "mean adaptation, chi-squared test on the gates";
  variants[4].options.gate_adaptation = GateAdaptation::mean;
  variants[4].options.split_test = SplitTest::mahalanobis;
  variants[4].options.split_covariance = SplitCovariance::gate;
  variants[4].options.splitting_threshold = 1e-4;
  for (Variant& v : variants) {
    CAPTURE(v.name);
    v.options.gate_variance = 0.005;
    v.options.init_experts = 3;
    const Data data = sample_data(400, 2, 2, 31);
    std::vector<int> order(static_cast<std::size_t>(data.size()));
    std::iota(order.begin(), order.end(), 0);
    std::reverse(order.begin(), order.end());

    Model pass_model(2, 2);
    OnlineLearner pass_learner(v.options);
    Rng pass_rng(9);
    const int created = pass_learner.learn_pass(pass_model, data, order, pass_rng, v.options.init_experts);

    Model step_model(2, 2);
    OnlineLearner step_learner(v.options);
    Rng step_rng(9);
    int step_created = 0;
    for (std::size_t s = 0; s < order.size(); ++s) {
      const int row = order[s];
      step_created += step_learner.learn(step_model, data.inputs.row(row).transpose(),
                                         data.targets.row(row).transpose(), step_rng,
                                         static_cast<int>(s) < v.options.init_experts);
    }
    CHECK(created == step_created);
    CHECK(created == pass_model.size());
    CHECK(created > v.options.init_experts);  // the split test fired too
    check_same_experts(pass_model, step_model);
  }
}

TEST_CASE("learn_pass refuses data of other dimensions, or a row that is not there, and keeps the experts") {
  Model model = random_model(3, 2, 1, 3);
  const Model before = model;
  OnlineLearner learner(OnlineOptions{});
  Rng rng(1);
  const Data wrong = sample_data(5, 3, 1, 4);
  const std::vector<int> order{0, 1, 2};
  CHECK_THROWS_AS(learner.learn_pass(model, wrong, order, rng), std::invalid_argument);
  check_same_experts(model, before);
  const Data right = sample_data(2, 2, 1, 4);
  CHECK_THROWS_AS(learner.learn_pass(model, right, order, rng), std::out_of_range);  // row 2 of 2
  CHECK(model.size() >= before.size());  // the experts are back in the model, the first two samples learned
}

TEST_CASE("the first init_experts samples of a fresh model create experts, across epochs, and no later day's") {
  LearnerOptions options;
  options.online.splitting_threshold = 0.0;  // log 0 = −∞: the split test never fires
  options.online.init_experts = 5;
  options.epochs = 2;
  options.sleep_enabled = false;
  WakeSleepLearner learner(options, 1, 1, 11);
  const Data day = sample_data(3, 1, 1, 12);
  learner.learn_day(day);  // 3 forced in epoch 1, 2 in epoch 2
  CHECK(learner.model().size() == 5);
  learner.learn_day(day);  // the model has a completed day: nothing forced
  CHECK(learner.model().size() == 5);
}
