// How the model scales: size against the splitting threshold (claim 1 of docs/design.md §7),
// and a D = 3, M = 2 task end to end.
// Measured (sine, one shuffled pass, seeds 1–10): mean size 15.6 / 19.7 / 22.4 / 26.8 / 45.4 at
// density thresholds 1e-100 / 1e-60 / 1e-50 / 1e-30 / 1e-10; with the Mahalanobis test (gate
// variance 0.04) 13.6 / 16.3 / 20.6 / 26.0 / 39.5 at tail probabilities 1e-4 / 1e-3 / 0.01 / 0.05 / 0.2.
// D = 3, M = 2, two days, defaults: test RMSE 0.13 against 0.72 for the training mean.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "core/learner.hpp"
#include "core/sine_fixture.hpp"

using namespace wsmoe;
using namespace wsmoe::testing;

namespace {

double mean_size(const OnlineOptions& options) {
  double total = 0.0;
  for (int seed = 1; seed <= 10; ++seed)
    total += online_pass(sine_train(static_cast<std::uint64_t>(seed)), options, 1000 + seed).size();
  return total / 10.0;
}

/// y1 = sin(3 x1) + x2/2, y2 = x1 x3 − x2 on [−1, 1]³, noise std 0.1 when asked.
Data cube_task(std::uint64_t seed, int n, bool noise) {
  Rng rng(seed);
  Data d{Matrix(n, 3), Matrix(n, 2)};
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) d.inputs(i, k) = rng.uniform(-1.0, 1.0);
    const double x1 = d.inputs(i, 0);
    const double x2 = d.inputs(i, 1);
    const double x3 = d.inputs(i, 2);
    d.targets(i, 0) = std::sin(3.0 * x1) + 0.5 * x2 + (noise ? 0.1 * rng.normal() : 0.0);
    d.targets(i, 1) = x1 * x3 - x2 + (noise ? 0.1 * rng.normal() : 0.0);
  }
  return d;
}

struct PhaseCounter final : Observer {
  int optimize = 0;
  int validate = 0;
  void on_curve(const CurvePoint& p, const Model&) override {
    optimize += p.phase == Phase::optimize ? 1 : 0;
    validate += p.phase == Phase::validate ? 1 : 0;
  }
};

}  // namespace

TEST_CASE("a higher density splitting threshold gives more experts") {
  std::vector<double> sizes;
  for (const double threshold : {1e-100, 1e-60, 1e-50, 1e-30, 1e-10}) {
    OnlineOptions options;
    options.splitting_threshold = threshold;
    sizes.push_back(mean_size(options));
    MESSAGE("threshold ", threshold, ": mean size ", sizes.back());
  }
  for (std::size_t i = 1; i < sizes.size(); ++i) CHECK(sizes[i] >= sizes[i - 1]);
  CHECK(sizes[0] < sizes[2]);  // 1e-100 < 1e-50 (docs/design.md §3: ≈ 16 against ≈ 21 shuffled)
  CHECK(sizes[4] > 1.5 * sizes[1]);
}

TEST_CASE("sorted presentation gives more experts than shuffled (docs/design.md §3: ≈ 28/26/20 against 21/20/16)") {
  const double thresholds[3] = {1e-50, 1e-60, 1e-100};
  const double design_sorted[3] = {28.0, 26.0, 20.0};  // measured here: 27.9 / 26.0 / 20.2 (shuffled 21.1 / 19.4 / 16.0)
  for (int t = 0; t < 3; ++t) {
    const double threshold = thresholds[t];
    double sorted = 0.0;
    double shuffled = 0.0;
    for (int seed = 1; seed <= 10; ++seed) {
      for (const Order order : {Order::sorted, Order::shuffled}) {
        LearnerOptions options;
        options.sleep_enabled = false;  // method online
        options.order = order;
        options.online.splitting_threshold = threshold;
        WakeSleepLearner learner(options, 1, 1, static_cast<std::uint64_t>(seed));
        learner.learn_day(sine_train(static_cast<std::uint64_t>(seed)));
        (order == Order::sorted ? sorted : shuffled) += learner.model().size() / 10.0;
      }
    }
    MESSAGE("threshold ", threshold, ": mean size sorted ", sorted, ", shuffled ", shuffled);
    CHECK(sorted > shuffled);
    CHECK(sorted == doctest::Approx(design_sorted[t]).epsilon(0.08));
  }
}

TEST_CASE("a higher Mahalanobis tail probability gives more experts") {
  std::vector<double> sizes;
  for (const double threshold : {1e-4, 1e-3, 1e-2, 0.05, 0.2}) {
    OnlineOptions options;
    options.split_test = SplitTest::mahalanobis;
    options.gate_variance = 0.04;
    options.splitting_threshold = threshold;
    sizes.push_back(mean_size(options));
    MESSAGE("tail probability ", threshold, ": mean size ", sizes.back());
  }
  for (std::size_t i = 1; i < sizes.size(); ++i) CHECK(sizes[i] >= sizes[i - 1]);
  CHECK(sizes[0] < sizes[4]);
}

TEST_CASE("D = 3, M = 2 end to end: two days with the night on") {
  for (const std::uint64_t seed : {1u, 2u}) {
    CAPTURE(seed);
    const Data train = cube_task(seed, 600, true);
    const Data test = cube_task(seed + 100, 300, false);
    PhaseCounter counter;
    WakeSleepLearner learner(LearnerOptions{}, 3, 2, seed, &test, &counter);
    learner.learn_day(Data{train.inputs.topRows(300), train.targets.topRows(300)});
    learner.learn_day(Data{train.inputs.bottomRows(300), train.targets.bottomRows(300)});
    const Model& model = learner.model();
    CHECK(model.day() == 2);
    REQUIRE(model.size() > 1);
    CHECK(model.expert(0).beta.rows() == 4);
    CHECK(model.expert(0).beta.cols() == 2);
    CHECK(counter.optimize >= 2 * LearnerOptions{}.optimization.iterations);  // at least one cycle a night
    CHECK(counter.validate >= 2);  // the nights ran
    const Matrix predicted = model.predict_rows(test.inputs);
    CHECK(predicted.allFinite());
    const Evaluation e = evaluate(model, test);
    CHECK(std::isfinite(e.log_likelihood));
    const Matrix baseline = train.targets.colwise().mean().replicate(test.size(), 1);
    const double baseline_rmse = std::sqrt(mean_squared_error(baseline, test.targets));
    MESSAGE("seed ", seed, ": K ", model.size(), ", test RMSE ", e.rmse, " against the mean's ", baseline_rmse);
    CHECK(e.rmse < 0.4 * baseline_rmse);
    double alpha = 0.0;
    for (const auto& ex : model.experts()) alpha += ex.alpha;
    CHECK(alpha == doctest::Approx(1.0).epsilon(1e-9));
  }
}
