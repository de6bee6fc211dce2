// REM replay (core/replay.hpp): pseudo-points of the regions today's data does not reach, and a night's
// validation that sees them.
#include <doctest/doctest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "core/learner.hpp"
#include "core/linalg.hpp"
#include "core/night_fixture.hpp"
#include "core/replay.hpp"

using namespace wsmoe;
using namespace wsmoe::testing;

namespace {

/// Today's expert at 0.5 (y = 0) and an earlier day's at `far` (y = 3), with priors 0.75 and 0.25.
Model two_regions(double far = 5.0, double far_level = 3.0) {
  Model model(1, 1);
  model.add_expert(constant_expert(0.5, 0.1, 0.0, 0.75));
  model.add_expert(constant_expert(far, 0.1, far_level, 0.25));
  return model;
}

/// `n` points with x evenly in [0, 1] and y = ±0.1 alternately (today's expert predicts 0).
Data flat_day(int n) {
  Data day{Matrix(n, 1), Matrix(n, 1)};
  for (int i = 0; i < n; ++i) {
    day.inputs(i, 0) = static_cast<double>(i) / (n - 1);
    day.targets(i, 0) = i % 2 == 0 ? 0.1 : -0.1;
  }
  return day;
}

}  // namespace

TEST_CASE("replay_points: from the uncovered experts' gates, as many as their prior mass, labelled by the model") {
  const Model model = two_regions();
  const Data today = flat_day(30);
  Rng rng(3);
  const Data few = replay_points(model, today, 20, 1.0, rng);
  CHECK(few.size() == 7);  // round(1 · 20 · 0.25 / 0.75)
  CHECK(replay_points(model, today, 20, 3.0, rng).size() == 20);
  CHECK(same_bits(few.targets, model.predict_rows(few.inputs)));
  for (Eigen::Index i = 0; i < few.size(); ++i) CHECK(std::abs(few.inputs(i, 0) - 5.0) < 6.0 * std::sqrt(0.1));

  const Data many = replay_points(model, today, 20, 300.0, rng);
  REQUIRE(many.size() == 2000);  // 300 · 20 · 0.25 / 0.75
  const double mean = many.inputs.col(0).mean();
  const double variance = (many.inputs.col(0).array() - mean).square().mean();
  CHECK(mean == doctest::Approx(5.0).epsilon(0.01));      // 4σ of the sample mean: 0.03
  CHECK(variance == doctest::Approx(0.1).epsilon(0.15));  // 4σ of the sample variance: 13 %

  Rng again(3);
  CHECK(same_bits(replay_points(model, today, 20, 1.0, again).inputs, few.inputs));  // the trial's stream decides
}

TEST_CASE("replay_points: none with weight 0 or when today covers every expert; else from the others") {
  const Data today = flat_day(30);
  Rng rng(5);
  CHECK(replay_points(two_regions(), today, 20, 0.0, rng).size() == 0);
  CHECK(replay_points(two_regions(0.6), today, 20, 1.0, rng).size() == 0);  // both gates over today's points
  Data elsewhere = today;  // near the other expert: now today's expert is the one replayed
  elsewhere.inputs.array() += 4.5;
  const Data replayed = replay_points(two_regions(), elsewhere, 20, 1.0, rng);
  CHECK(replayed.size() == 60);  // round(20 · 0.75 / 0.25)
  CHECK(std::abs(replayed.inputs.col(0).mean() - 0.5) < 0.2);
  CHECK(replay_points(two_regions(), today, 0, 1.0, rng).size() == 0);
}

TEST_CASE("validation.replay: a night that ruins a region today does not reach is rolled back") {
  const Data day = flat_day(30);
  for (const double replay : {0.0, 1.0}) {
    CAPTURE(replay);
    LearnerOptions options;
    options.validation.rule = ValidationRule::per_point_rmse;
    options.validation.data = ValidationData::day;  // today's points alone cannot see the earlier region
    options.validation.replay = replay;
    options.pruning.enabled = false;
    options.sleep.max_cycles = 1;
    ValidateRows observer;
    WakeSleepLearner learner(options, 1, 1, 1, nullptr, &observer);
    learner.set_wake_phase(std::make_unique<ModelWake>(two_regions()));
    // The night leaves today's region as it is and ruins the earlier one (its line moved to 100).
    learner.set_optimization_phase(std::make_unique<ModelNight>(two_regions(5.0, 100.0)));
    learner.learn_day(day);
    REQUIRE(observer.rows.size() == 1);
    const ValidationCheck& check = *observer.rows.front().validation;
    const double far_level = learner.model().expert(1).beta(1, 0);
    if (replay == 0.0) {
      CHECK(check.points == 30);
      CHECK(check.reason == ValidationReason::accepted);
      CHECK(far_level == 100.0);  // forgotten
    } else {
      CHECK(check.points == 40);  // 30 of today's and round(30 · 0.25 / 0.75) replayed
      CHECK(check.rmse_after > 10.0 * check.rmse_before);
      CHECK(check.reason != ValidationReason::accepted);
      CHECK(far_level == 3.0);  // rolled back
    }
  }
}

TEST_CASE("validation.replay draws from a stream of its own: a night that changes nothing leaves the days as they were") {
  // Three days on separate slabs of y = sin x, learned online in shuffled order; the nights neither prune
  // nor optimise, so validation (with replay, or without validation at all) must leave every later day's
  // learning exactly as it was.
  Rng data_rng(8);
  std::vector<Data> days;
  for (int d = 0; d < 3; ++d) {
    Data day{Matrix(60, 1), Matrix(60, 1)};
    for (int i = 0; i < 60; ++i) {
      day.inputs(i, 0) = 2.0 * d + data_rng.uniform(0.0, 2.0);
      day.targets(i, 0) = std::sin(day.inputs(i, 0)) + 0.1 * data_rng.normal();
    }
    days.push_back(day);
  }
  const auto learned = [&](bool validate, double replay, ValidateRows* observer) {
    LearnerOptions options;
    options.order = Order::shuffled;
    options.online.gate_variance = 0.05;
    options.online.splitting_threshold = 0.01;
    options.pruning.enabled = false;
    options.optimization.enabled = false;
    options.validation.enabled = validate;
    options.validation.data = ValidationData::day;
    options.validation.replay = replay;
    WakeSleepLearner learner(options, 1, 1, 3, nullptr, observer);
    for (const Data& day : days) learner.learn_day(day);
    return learner.model();
  };
  ValidateRows observer;
  const Model with_replay = learned(true, 1.0, &observer);
  const Model without_validation = learned(false, 0.0, nullptr);
  REQUIRE(observer.rows.size() == 3);
  CHECK(observer.rows.back().validation->points > 60);  // pseudo-points of the first days joined the last night's
  REQUIRE(with_replay.size() == without_validation.size());
  for (int j = 0; j < with_replay.size(); ++j) {
    CAPTURE(j);
    CHECK(same_parameters(with_replay.expert(j), without_validation.expert(j)));
  }
}
