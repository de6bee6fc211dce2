// Batch EM (§2.1.2, docs/design.md §4 with bounds off) and the start of method em (§5).
#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>

#include "core/em.hpp"
#include "core/em_init.hpp"
#include "core/learner.hpp"
#include "core/linalg.hpp"
#include "core/model.hpp"
#include "core/sine_fixture.hpp"

using namespace wsmoe;
using namespace wsmoe::testing;

namespace {

/// A continuous 3-piece linear function on [0, 3]: slopes 1, −2, 1.5 with kinks at 1 and 2.
double piecewise(double x) {
  if (x < 1.0) return x;
  if (x < 2.0) return 1.0 - 2.0 * (x - 1.0);
  return -1.0 + 1.5 * (x - 2.0);
}

Data piecewise_data(std::uint64_t seed, int n, double noise_std) {
  Rng rng(seed);
  Data data{Matrix(n, 1), Matrix(n, 1)};
  for (int i = 0; i < n; ++i) {
    data.inputs(i, 0) = rng.uniform(0.0, 3.0);
    data.targets(i, 0) = piecewise(data.inputs(i, 0)) + noise_std * rng.normal();
  }
  return data;
}

Data piecewise_test(int n) {
  Data data{Matrix(n, 1), Matrix(n, 1)};
  for (int i = 0; i < n; ++i) {
    data.inputs(i, 0) = 3.0 * i / (n - 1.0);
    data.targets(i, 0) = piecewise(data.inputs(i, 0));
  }
  return data;
}

EmOptions sine_em_options() {
  EmOptions options;
  options.experts = 20;
  options.iterations = 40;
  options.init = EmInit::even;
  options.gate_variance = GateVarianceRule::auto_;
  return options;
}

}  // namespace

namespace {

double smallest_gate_variance(const Model& model) {
  double smallest = std::numeric_limits<double>::infinity();
  for (const auto& e : model.experts())
    smallest = std::min(smallest, e.gate.covariance().diagonal().minCoeff());
  return smallest;
}

/// `iterations` plain EM steps; checks that the joint LL never falls by more than 1e-9·|LL|.
struct Ascent {
  double start = 0.0;
  double end = 0.0;
  double worst_drop = 0.0;  ///< largest relative fall
  bool collapsed = false;   ///< some gate variance went below 1e-10
};

Ascent check_ascent(Model& model, const Data& train, const MStepOptions& m_options, int iterations) {
  Ascent a;
  double previous = model.joint_log_likelihood(train);
  a.start = previous;
  for (int i = 1; i <= iterations; ++i) {
    CAPTURE(i);
    const bool collapsed_before = smallest_gate_variance(model) < 1e-10;
    const double before = em_iteration(model, train, m_options);
    CHECK(before == doctest::Approx(previous).epsilon(1e-10));  // e_step's LL is the model's
    const double after = model.joint_log_likelihood(train);
    REQUIRE(std::isfinite(after));
    const bool collapsed = collapsed_before || smallest_gate_variance(model) < 1e-10;
    a.collapsed |= collapsed;
    a.worst_drop = std::max(a.worst_drop, (previous - after) / std::abs(previous));
    CHECK(after >= previous - 1e-9 * std::abs(previous));
    previous = after;
  }
  a.end = previous;
  return a;
}

/// The start of method em (fit_em): initial_em_model, then a first M-step from the gating.
Model em_start(const Data& train, const EmOptions& options, std::uint64_t seed) {
  Rng rng(seed);
  Model model = initial_em_model(train, options, rng);
  Matrix h;
  gating_responsibilities(model, train, h);
  m_step(model, expert_statistics(model, train, h), MStepOptions{options.learn_expert_variance});
  return model;
}

}  // namespace

// Measured (sine, K = 20/25/30, seeds 1–10): from method em's start (first step from the gating)
// no gate collapses (smallest variance ≥ 0.0015). From the random experts with a literal first
// E-step most runs collapse a gate onto a single point (8 of 10 at K = 20). When a gate's M-step
// covariance was lifted by a ridge the LL fell, in 16 of 30 runs, by up to 1.5% (seed 4, K = 20,
// iteration 14: −1704.39 → −1728.23); now such a gate keeps its Σ (a generalised EM step) and the
// LL never falls, collapse or not.
TEST_CASE("plain EM never decreases the joint training log likelihood (method em's start)") {
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    CAPTURE(seed);
    const Data train = sine_train(seed);
    Model model = em_start(train, sine_em_options(), seed);
    const Ascent a = check_ascent(model, train, MStepOptions{}, 40);
    MESSAGE("seed ", seed, ": joint LL ", a.start, " -> ", a.end);
    CHECK_FALSE(a.collapsed);
    CHECK(a.end > a.start);
  }
}

TEST_CASE("plain EM from random experts ascends, also where a gate collapses") {
  int collapsed = 0;
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u, 9u, 10u}) {
    CAPTURE(seed);
    const Data train = sine_train(seed);
    Rng rng(seed);
    Model model = initial_em_model(train, sine_em_options(), rng);
    const Ascent a = check_ascent(model, train, MStepOptions{}, 40);
    collapsed += a.collapsed ? 1 : 0;
    MESSAGE("seed ", seed, ": joint LL ", a.start, " -> ", a.end, ", collapsed ", a.collapsed, ", worst fall ",
            a.worst_drop);
  }
  MESSAGE(collapsed, " of 10 runs collapsed a gate");
}

TEST_CASE("a gate collapsed on one point keeps its covariance, so the joint LL does not fall") {
  // Six points y = 0 at x = 0..5; expert A is a spike on x = 2 (variance 1e-30), expert B already sits
  // at the ML fit of the other five. One plain EM step gives A an M-step variance of exactly 0. Lifting it
  // with a ridge of 1e-12 made the joint LL fall by ½ ln(1e18) ≈ 20.7; keeping A's Σ while μ moves does not.
  Data data{Matrix(6, 1), Matrix::Zero(6, 1)};
  data.inputs << 0.0, 1.0, 2.0, 3.0, 4.0, 5.0;
  Model model(1, 1);
  Expert spike;
  spike.alpha = 1.0 / 6.0;
  spike.gate = Gaussian(Vector::Constant(1, 2.0), Matrix::Constant(1, 1, 1e-30));
  spike.beta = Matrix::Zero(2, 1);
  spike.variance = 0.1;
  spike.rls_p = Matrix::Identity(2, 2);
  Expert rest = spike;
  rest.alpha = 5.0 / 6.0;
  const double mean = (0.0 + 1.0 + 3.0 + 4.0 + 5.0) / 5.0;
  const double var = ((0.0 - mean) * (0.0 - mean) + (1.0 - mean) * (1.0 - mean) + (3.0 - mean) * (3.0 - mean) +
                      (4.0 - mean) * (4.0 - mean) + (5.0 - mean) * (5.0 - mean)) / 5.0;
  rest.gate = Gaussian(Vector::Constant(1, mean), Matrix::Constant(1, 1, var));
  model.add_expert(spike);
  model.add_expert(rest);
  const double before = model.joint_log_likelihood(data);
  em_iteration(model, data, MStepOptions{});
  const double after = model.joint_log_likelihood(data);
  MESSAGE("joint LL ", before, " -> ", after, ", spike variance ", model.expert(0).gate.covariance()(0, 0));
  CHECK(after >= before - 1e-9 * std::abs(before));
  CHECK(model.expert(0).gate.covariance()(0, 0) == 1e-30);
}

TEST_CASE("plain EM also ascends with learned expert variances and with K = 30, kmeans++") {
  MStepOptions m_options;
  m_options.learn_expert_variance = true;
  EmOptions options = sine_em_options();
  options.experts = 30;
  options.init = EmInit::kmeanspp;
  options.learn_expert_variance = true;
  for (const std::uint64_t seed : {7u, 8u, 9u}) {
    CAPTURE(seed);
    const Data train = sine_train(seed);
    Model model = em_start(train, options, seed);
    const Ascent a = check_ascent(model, train, m_options, 40);
    CHECK(a.end > a.start);
  }
}

TEST_CASE("EM recovers a 3-piece piecewise-linear function") {
  // Measured (10 seeds, 300 points, noise std 0.1, 40 iterations, init even or kmeans++): 10/10 with
  // train RMSE < 0.12 and test RMSE ≤ 0.040 for σ² = 0.01 and 0.1. With init random and σ² = 0.01
  // only 6/10 (a gate can start on the wrong piece); with first_step joint and σ² = 0.01, 3/10.
  const double noise_std = 0.1;
  const Data test = piecewise_test(300);
  for (const double variance : {0.01, 0.1}) {
    for (const EmInit init : {EmInit::even, EmInit::kmeanspp}) {
      EmOptions options;
      options.experts = 3;
      options.iterations = 40;
      options.init = init;
      options.expert_variance = variance;
      double worst_test = 0.0;
      for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        CAPTURE(variance);
        CAPTURE(seed);
        const Data train = piecewise_data(seed, 300, noise_std);
        const Model model = fit_em(train, options, seed, nullptr, nullptr);
        const double train_rmse = evaluate(model, train).rmse;
        const double test_rmse = evaluate(model, test).rmse;
        worst_test = std::max(worst_test, test_rmse);
        CHECK(train_rmse < 1.2 * noise_std);
        CHECK(test_rmse < noise_std);
        // each piece's slope is found by one expert
        for (const double slope : {1.0, -2.0, 1.5}) {
          double best = 1e9;
          for (const auto& e : model.experts()) best = std::min(best, std::abs(e.beta(0, 0) - slope));
          CHECK(best < 0.25);  // 0.21 at worst (σ² = 0.1, seed 3)
        }
      }
      MESSAGE("σ² ", variance, ", init ", static_cast<int>(init), ": worst test RMSE over 10 seeds ", worst_test);
    }
  }
}

TEST_CASE("em.first_step: from the gating (default) EM fits the sine, from random experts (literal) it does not") {
  // Measured (K = 20, seeds 1–10): test RMSE avg 0.069 (0.052–0.087) from the gating, 1.41 (0.83–2.24) joint.
  EmOptions options;
  REQUIRE(options.first_step == EmFirstStep::gating);
  const Data test = sine_test();
  auto mean_rmse = [&](EmFirstStep step) {
    options.first_step = step;
    double total = 0.0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) total += rmse(fit_em(sine_train(seed), options, seed, nullptr, nullptr), test);
    return total / 10.0;
  };
  const double gating = mean_rmse(EmFirstStep::gating);
  const double joint = mean_rmse(EmFirstStep::joint);
  MESSAGE("sine EM K = 20: mean test RMSE gating ", gating, ", joint ", joint);
  CHECK(gating < 0.1);
  CHECK(joint > 5.0 * gating);
}

TEST_CASE("learn_expert_variance recovers the noise variance") {
  const double noise_std = 0.1;
  EmOptions options;
  options.experts = 3;
  options.iterations = 100;
  options.expert_variance = 0.1;  // start ten times too wide
  options.learn_expert_variance = true;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    CAPTURE(seed);
    const Data train = piecewise_data(seed, 600, noise_std);
    const Model model = fit_em(train, options, seed, nullptr, nullptr);
    double weighted = 0.0;
    for (const auto& e : model.experts()) {
      CHECK(e.variance > 0.4 * noise_std * noise_std);
      CHECK(e.variance < 2.0 * noise_std * noise_std);
      weighted += e.alpha * e.variance;
    }
    MESSAGE("seed ", seed, ": α-weighted learned σ² ", weighted, " (true 0.01)");
    CHECK(weighted == doctest::Approx(noise_std * noise_std).epsilon(0.25));
  }
}

TEST_CASE("the M-step is the weighted ML estimate of every parameter") {
  // Fixed responsibilities, checked against direct weighted formulas in original coordinates.
  Rng rng(17);
  const int n = 80;
  Data data{Matrix(n, 2), Matrix(n, 2)};
  for (int i = 0; i < n; ++i) {
    data.inputs(i, 0) = 100.0 + rng.normal();  // far from the origin: the centred statistics matter
    data.inputs(i, 1) = -50.0 + 2.0 * rng.normal();
    data.targets(i, 0) = 0.5 * data.inputs(i, 0) - data.inputs(i, 1) + 0.1 * rng.normal();
    data.targets(i, 1) = rng.normal();
  }
  Model model(2, 2);
  for (int j = 0; j < 2; ++j) {
    Expert e;
    e.alpha = 0.5;
    e.gate = Gaussian(data.inputs.row(j).transpose(), Matrix::Identity(2, 2));
    e.beta = Matrix::Zero(3, 2);
    e.variance = 0.3;
    e.rls_p = Matrix::Identity(3, 3);
    model.add_expert(e);
  }
  Matrix h(n, 2);
  for (int i = 0; i < n; ++i) {
    h(i, 0) = rng.uniform(0.05, 0.95);
    h(i, 1) = 1.0 - h(i, 0);
  }
  MStepOptions options;
  options.learn_expert_variance = true;
  m_step(model, expert_statistics(model, data, h), options);

  Matrix xt(n, 3);
  xt << data.inputs, Vector::Ones(n);
  for (int j = 0; j < 2; ++j) {
    CAPTURE(j);
    const Vector w = h.col(j);
    const double nk = w.sum();
    const Vector mu = data.inputs.transpose() * w / nk;
    Matrix sigma = Matrix::Zero(2, 2);
    for (int i = 0; i < n; ++i) {
      const Vector d = data.inputs.row(i).transpose() - mu;
      sigma += w(i) * d * d.transpose();
    }
    sigma /= nk;
    const Matrix beta = (xt.transpose() * w.asDiagonal() * xt).ldlt().solve(xt.transpose() * w.asDiagonal() * data.targets);
    const double var = (w.asDiagonal() * (data.targets - xt * beta)).cwiseProduct(data.targets - xt * beta).sum() / (2.0 * nk);
    const Expert& e = model.expert(j);
    CHECK(e.alpha == doctest::Approx(nk / n).epsilon(1e-12));
    CHECK((e.gate.mean() - mu).norm() < 1e-10 * mu.norm());
    CHECK((e.gate.covariance() - sigma).norm() < 1e-9 * sigma.norm());
    CHECK((e.beta - beta).norm() < 1e-8 * beta.norm());
    CHECK(e.variance == doctest::Approx(var).epsilon(1e-7));
  }
}

TEST_CASE("an expert without responsibility keeps its parameters and its prior") {
  Data data{Matrix(4, 1), Matrix(4, 1)};
  data.inputs << 0.0, 0.1, 0.2, 0.3;
  data.targets << 1.0, 1.1, 1.2, 1.3;
  Model model(1, 1);
  for (const double mean : {0.15, 50.0, 0.2}) {
    Expert e;
    e.alpha = mean == 50.0 ? 0.2 : 0.4;
    e.gate = Gaussian(Vector::Constant(1, mean), Matrix::Constant(1, 1, 0.01));
    e.beta = Matrix::Zero(2, 1);
    e.rls_p = Matrix::Identity(2, 2);
    model.add_expert(e);
  }
  const Expert far = model.expert(1);
  Matrix h;
  e_step(model, data, h);  // the responsibilities of the iteration's E-step
  em_iteration(model, data, MStepOptions{});
  CHECK(h.col(1).sum() < 1e-8);
  CHECK(model.expert(1).alpha == 0.2);
  CHECK(model.expert(1).gate.mean() == far.gate.mean());
  CHECK(model.expert(1).gate.covariance() == far.gate.covariance());
  CHECK(model.expert(1).beta == far.beta);
  // the others share the remaining 0.8 in proportion to N_k
  const double n0 = h.col(0).sum();
  const double n2 = h.col(2).sum();
  CHECK(model.expert(0).alpha == doctest::Approx(0.8 * n0 / (n0 + n2)).epsilon(1e-12));
  CHECK(model.expert(0).alpha + model.expert(1).alpha + model.expert(2).alpha == doctest::Approx(1.0).epsilon(1e-14));
}

TEST_CASE("e_step agrees with the model's responsibilities and joint log likelihood") {
  const Data train = sine_train(3, 100);
  Rng rng(3);
  const Model model = initial_em_model(train, sine_em_options(), rng);
  Matrix h;
  const double ll = e_step(model, train, h);
  CHECK(ll == doctest::Approx(model.joint_log_likelihood(train)).epsilon(1e-12));
  Vector log_h;
  for (int i = 0; i < train.size(); ++i) {
    model.log_responsibilities(train.inputs.row(i).transpose(), train.targets.row(i).transpose(), log_h);
    CHECK((h.row(i).transpose() - log_h.array().exp().matrix()).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(h.row(i).sum() == doctest::Approx(1.0).epsilon(1e-12));
  }
}

TEST_CASE("centred coordinates: β and gram conversions round-trip") {
  Rng rng(4);
  Matrix beta(3, 2);
  for (Eigen::Index i = 0; i < beta.size(); ++i) beta.data()[i] = rng.normal();
  Vector c(2);
  c << 3.0, -7.0;
  CHECK((beta_from_centred(beta_to_centred(beta, c), c) - beta).norm() < 1e-12);
  // β'ᵀ [x − c; 1] = βᵀ [x; 1]
  Vector x(2);
  x << 1.5, 2.5;
  Vector z(3);
  z << x - c, 1.0;
  Vector xt(3);
  xt << x, 1.0;
  CHECK((beta_to_centred(beta, c).transpose() * z - beta.transpose() * xt).norm() < 1e-12);
  Data data{Matrix(5, 2), Matrix(5, 1)};
  for (Eigen::Index i = 0; i < data.inputs.size(); ++i) data.inputs.data()[i] = rng.normal();
  Vector other(2);
  other << -1.0, 4.0;
  CHECK((recentre_gram(input_gram(data, c), c, other) - input_gram(data, other)).norm() < 1e-10);
}

TEST_CASE("initial_em_model: even means, gate variance rules, α = 1/K, β in range") {
  const Data train = sine_train(1);
  const double lo = train.inputs.minCoeff();
  const double hi = train.inputs.maxCoeff();
  const double mean = train.inputs.mean();
  const double var = (train.inputs.array() - mean).square().mean();
  EmOptions options = sine_em_options();
  options.expert_init_range = 0.7;
  Rng rng(1);
  const Model model = initial_em_model(train, options, rng);
  REQUIRE(model.size() == 20);
  for (int j = 0; j < 20; ++j) {
    const Expert& e = model.expert(j);
    CHECK(e.gate.mean()(0) == doctest::Approx(lo + (hi - lo) * j / 19.0).epsilon(1e-12));
    CHECK(e.gate.covariance()(0, 0) == doctest::Approx(var / 20.0).epsilon(1e-12));
    CHECK(e.alpha == doctest::Approx(1.0 / 20.0).epsilon(1e-15));
    CHECK(e.beta.cwiseAbs().maxCoeff() <= 0.7);
    CHECK(e.variance == options.expert_variance);
  }
  options.gate_variance = GateVarianceRule::per_input;
  const Model per_input = initial_em_model(train, options, rng);
  CHECK(per_input.expert(0).gate.covariance()(0, 0) == doctest::Approx(var).epsilon(1e-12));  // D = 1
  options.gate_variance = 0.25;
  const Model number = initial_em_model(train, options, rng);
  CHECK(number.expert(3).gate.covariance()(0, 0) == 0.25);
}

TEST_CASE("k-means++ and random init pick distinct training inputs") {
  Rng data_rng(2);
  Data data{Matrix(200, 2), Matrix(200, 1)};
  for (Eigen::Index i = 0; i < data.inputs.size(); ++i) data.inputs.data()[i] = data_rng.normal();
  data.targets.setZero();
  for (const EmInit init : {EmInit::kmeanspp, EmInit::random, EmInit::even}) {  // even is k-means++ for D > 1
    EmOptions options;
    options.experts = 12;
    options.init = init;
    Rng rng(5);
    const Model model = initial_em_model(data, options, rng);
    std::set<std::pair<double, double>> seen;
    for (const auto& e : model.experts()) {
      bool is_input = false;
      for (int i = 0; i < data.size(); ++i)
        is_input |= (data.inputs.row(i).transpose() - e.gate.mean()).norm() == 0.0;
      CHECK(is_input);
      seen.insert({e.gate.mean()(0), e.gate.mean()(1)});
    }
    CHECK(seen.size() == 12u);
  }
}

TEST_CASE("keep_underdetermined: an expert with N_k < D + 1 keeps its line; the joint LL still does not fall") {
  // Points on (0, 1) with y = x; expert A sits there, expert B's gate at x = 3 is reached by the points
  // with weights of about 1e-4 each (N_B ≈ 0.03 < D + 1 = 2). Refitting B by weighted least squares gives it
  // the data's line y = x, which at its own centre predicts 3 where it predicted 10.
  Rng rng(11);
  Data data{Matrix(40, 1), Matrix(40, 1)};
  for (int i = 0; i < 40; ++i) {
    data.inputs(i, 0) = rng.uniform(0.0, 1.0);
    data.targets(i, 0) = data.inputs(i, 0) + 0.01 * rng.normal();
  }
  Model model(1, 1);
  for (const double mean : {0.5, 3.0}) {
    Expert e;
    e.alpha = 0.5;
    e.gate = Gaussian(Vector::Constant(1, mean), Matrix::Constant(1, 1, mean == 3.0 ? 0.4 : 0.1));
    e.beta = Matrix::Zero(2, 1);
    e.beta(1, 0) = mean == 3.0 ? 10.0 : 0.5;
    e.variance = 100.0;
    e.rls_p = Matrix::Identity(2, 2);
    model.add_expert(e);
  }
  const auto stats = streamed_statistics(model, data, Weights::joint);
  REQUIRE(stats[1].weight > 1e-8);
  REQUIRE(stats[1].weight < 2.0);
  const Vector centre = Vector::Constant(1, 3.0);
  for (const bool keep : {false, true}) {
    CAPTURE(keep);
    Model night = model;
    MStepOptions options;
    options.keep_underdetermined = keep;
    const double before = night.joint_log_likelihood(data);
    em_iteration(night, data, options);
    CHECK(night.joint_log_likelihood(data) >= before - 1e-9 * std::abs(before));
    const double at_centre = night.expert_predictions(1, centre.transpose())(0, 0);
    MESSAGE("keep_underdetermined ", keep, ": expert B predicts ", at_centre, " at its centre (was 10), N_B ",
            stats[1].weight);
    if (keep) {
      CHECK(night.expert(1).beta == model.expert(1).beta);
      CHECK(night.expert(0).beta != model.expert(0).beta);  // a determined expert is still refitted
    } else {
      CHECK(at_centre == doctest::Approx(3.0).epsilon(0.05));
    }
  }
}

namespace {

/// One expert at the origin with gate Σ = gate_variance·I and the line `beta` (x̃ = [x; 1]): every point's
/// responsibility is 1, so its statistics are the data's.
Model one_expert(int dim, double gate_variance, const Matrix& beta) {
  Model model(dim, static_cast<int>(beta.cols()));
  Expert e;
  e.alpha = 1.0;
  e.gate = Gaussian(Vector::Zero(dim), gate_variance * Matrix::Identity(dim, dim));
  e.beta = beta;
  e.variance = 1.0;
  e.rls_p = Matrix::Identity(dim + 1, dim + 1);
  model.add_expert(e);
  return model;
}

/// n points with x₁ uniform in (−1, 1), every other input `across`·N(0, 1), y = 2x₁ + 0.01·N(0, 1).
Data along_a_trajectory(std::uint64_t seed, int n, int dim, double across) {
  Rng rng(seed);
  Data data{Matrix(n, dim), Matrix(n, 1)};
  for (int i = 0; i < n; ++i) {
    data.inputs(i, 0) = rng.uniform(-1.0, 1.0);
    for (int d = 1; d < dim; ++d) data.inputs(i, d) = across * rng.normal();
    data.targets(i, 0) = 2.0 * data.inputs(i, 0) + 0.01 * rng.normal();
  }
  return data;
}

}  // namespace

TEST_CASE("keep_undetermined_directions: points along a trajectory move the slope along it, not across it") {
  // 40 points along x₁ through a gate of variance 0.5 in 3-D; across it they vary by 1e-4 (the noise of a
  // recorded trajectory). The old line has slopes 1 (x₁), 5 and −3 (x₂, x₃) and intercept 0.3.
  const Data data = along_a_trajectory(3, 40, 3, 1e-4);
  Matrix old_beta(4, 1);
  old_beta << 1.0, 5.0, -3.0, 0.3;
  const Model model = one_expert(3, 0.5, old_beta);
  const ExpertStatistics stats = streamed_statistics(model, data, Weights::joint)[0];
  REQUIRE(stats.weight == doctest::Approx(40.0).epsilon(1e-12));
  const Matrix refit = beta_from_centred(solve_spd(stats.gram, stats.cross), stats.centre);
  const Matrix kept = determined_line(stats, old_beta, model.expert(0).gate.cholesky());
  MESSAGE("weighted least squares: ", refit.transpose(), "; determined directions only: ", kept.transpose());
  // Plain least squares sets the slopes across the trajectory from the noise: far from 5 and −3.
  CHECK(std::abs(refit(1, 0) - 5.0) + std::abs(refit(2, 0) + 3.0) > 1.0);
  CHECK(kept(0, 0) == doctest::Approx(2.0).epsilon(0.01));  // along it: the data's slope
  CHECK(kept(1, 0) == doctest::Approx(5.0).epsilon(1e-3));   // across it: the old line's
  CHECK(kept(2, 0) == doctest::Approx(-3.0).epsilon(1e-3));
  // The intercept is determined: at the inputs' mean the line predicts the targets' mean.
  const Vector mean = weighted_mean(stats);
  const double at_mean = (kept.topRows(3).transpose() * mean)(0) + kept(3, 0);
  CHECK(at_mean == doctest::Approx(data.targets.mean()).epsilon(1e-6).scale(1.0));
  // Least squares over a subspace that holds the old line: its residual is at most the old one's.
  CHECK(weighted_residual(stats, kept) <= weighted_residual(stats, old_beta));
}

TEST_CASE("determined_line: every direction determined gives the weighted least squares line") {
  for (const int dim : {1, 2, 4, 6}) {
    CAPTURE(dim);
    const Data data = along_a_trajectory(static_cast<std::uint64_t>(10 + dim), 200, dim, 0.6);
    const Matrix old_beta = Matrix::Constant(dim + 1, 1, 0.7);
    const Model model = one_expert(dim, 0.3, old_beta);
    const ExpertStatistics stats = streamed_statistics(model, data, Weights::joint)[0];
    const Matrix refit = beta_from_centred(solve_spd(stats.gram, stats.cross), stats.centre);
    const Matrix kept = determined_line(stats, old_beta, model.expert(0).gate.cholesky());
    CHECK((kept - refit).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("determined_line never raises the weighted residual (300 random experts, D up to 12)") {
  double worst = -std::numeric_limits<double>::infinity();  // largest (after − before) / before
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    Rng rng(seed);
    const int dim = std::array{1, 2, 4, 6, 8, 12}[seed % 6];
    const int n = 1 + static_cast<int>(rng.uniform(0.0, 3.0 * (dim + 1)));
    const double scale = std::pow(10.0, rng.uniform(-3.0, 4.0));
    Data data = along_a_trajectory(seed, n, dim, rng.uniform(0.0, 1.0) < 0.5 ? 1e-6 : 0.3);
    data.inputs *= scale;
    Matrix old_beta(dim + 1, 2);
    for (Eigen::Index i = 0; i < old_beta.size(); ++i) old_beta(i) = rng.normal();
    data.targets.conservativeResize(n, 2);
    data.targets.col(1) = data.targets.col(0) * 0.5;
    const Model model = one_expert(dim, scale * scale * rng.uniform(0.05, 2.0), old_beta);
    const ExpertStatistics stats = streamed_statistics(model, data, Weights::joint)[0];
    const Matrix kept = determined_line(stats, old_beta, model.expert(0).gate.cholesky());
    REQUIRE(kept.allFinite());
    const double before = weighted_residual(stats, old_beta);
    const double after = weighted_residual(stats, kept);
    CAPTURE(seed);
    CHECK(after <= before * (1.0 + 1e-9) + 1e-12);
    if (before > 0.0) worst = std::max(worst, (after - before) / before);
  }
  MESSAGE("largest relative rise of the residual: ", worst);
}

TEST_CASE("floored_covariance: the constrained maximum likelihood Σ ⪰ floor·I") {
  Rng rng(5);
  for (const int dim : {1, 3, 6}) {
    CAPTURE(dim);
    Matrix a(dim, dim);
    for (Eigen::Index i = 0; i < a.size(); ++i) a(i) = rng.normal();
    a.col(0).setZero();  // a scatter of rank D − 1: a gate collapsed onto a hyperplane
    const Matrix scatter = a * a.transpose() / dim;
    const double floor = 0.2;
    const Matrix floored = floored_covariance(scatter, floor);
    const Eigen::SelfAdjointEigenSolver<Matrix> eigen(floored);
    CHECK(eigen.eigenvalues().minCoeff() >= floor * (1.0 - 1e-12));
    CHECK((floored - floored.transpose()).norm() == 0.0);
    // Q(Σ) = −log det Σ − tr(Σ⁻¹ S), the Gaussian log likelihood of the scatter up to constants, is highest
    // at the floored Σ among feasible ones: S + floor·I and the floored Σ stretched along random directions.
    const auto q = [&](const Matrix& sigma) {
      const Eigen::LLT<Matrix> llt(sigma);
      return -2.0 * Matrix(llt.matrixL()).diagonal().array().log().sum() - llt.solve(scatter).trace();
    };
    CHECK(q(floored) >= q(scatter + floor * Matrix::Identity(dim, dim)));
    for (int trial = 0; trial < 20; ++trial) {
      Vector v(dim);
      for (int i = 0; i < dim; ++i) v(i) = rng.normal();
      CHECK(q(floored) >= q(floored + 0.1 * v * v.transpose()));
    }
    // Eigenvalues already above the floor are kept.
    const Matrix wide = scatter + Matrix::Identity(dim, dim);
    CHECK((floored_covariance(wide, floor) - wide).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("min_gate_eigenvalue: plain EM on points along a trajectory keeps the gate's width across it") {
  const Data data = along_a_trajectory(7, 60, 3, 1e-5);
  Matrix beta = Matrix::Zero(4, 1);
  for (const double floor : {0.0, 0.05}) {
    CAPTURE(floor);
    Model model = one_expert(3, 0.5, beta);
    MStepOptions options;
    options.min_gate_eigenvalue = floor;
    double previous = model.joint_log_likelihood(data);
    for (int i = 0; i < 5; ++i) {
      em_iteration(model, data, options);
      const double now = model.joint_log_likelihood(data);
      CHECK(now >= previous - 1e-9 * std::abs(previous));
      previous = now;
    }
    const double smallest = Eigen::SelfAdjointEigenSolver<Matrix>(model.expert(0).gate.covariance()).eigenvalues()(0);
    MESSAGE("floor ", floor, ": smallest eigenvalue of Σ ", smallest);
    if (floor > 0.0) CHECK(smallest >= floor * (1.0 - 1e-12));
    else CHECK(smallest < 1e-8);  // without it, the gate collapses onto the trajectory
  }
}
