// REM: the validation rules and their reasons (core/validation.hpp), the validation phase, and what a
// validate row reports.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/learner.hpp"
#include "core/night_fixture.hpp"
#include "core/validation.hpp"

using namespace wsmoe;
using namespace wsmoe::testing;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Figures with a log likelihood `ll` and an RMSE `rmse`.
Evaluation figures(double ll, double rmse = 1.0) { return Evaluation{ll, rmse, rmse * rmse}; }

/// The LL-only rules' verdict on an LL that went from `before` to `after` (the RMSE unchanged).
bool cycle_accepted(double before, double after, Eigen::Index n_points, const ValidationOptions& options) {
  return judge_cycle(figures(before), figures(after), n_points, options).accepted();
}

ValidationReason reason(const Evaluation& before, const Evaluation& after, Eigen::Index n_points,
                        const ValidationOptions& options) {
  return judge_cycle(before, after, n_points, options).reason;
}

ValidationOptions with_rule(ValidationRule rule) {
  ValidationOptions options;
  options.rule = rule;
  options.tolerance = 0.05;
  options.rmse_tolerance = 0.05;
  return options;
}

/// An expert over x ∈ R with a wide gate at 0.5 predicting the constant `level` with variance 0.1.
Expert wide_expert(double level, double alpha) { return constant_expert(0.5, 1.0, level, alpha); }

/// One expert predicting 0.5 everywhere.
Model honest_model() {
  Model model(1, 1);
  model.add_expert(wide_expert(0.5, 1.0));
  return model;
}

/// Two experts under one gate: one predicts 0 (the data exactly), the other 1000. The mixture's LL is
/// better than honest_model's on y = 0 (one expert explains every point), its mean prediction 500 ruined.
Model ruined_model() {
  Model model(1, 1);
  model.add_expert(wide_expert(0.0, 0.5));
  model.add_expert(wide_expert(1000.0, 0.5));
  return model;
}

/// `n` points with x evenly in [0, 1] and y = 0.
Data flat_day(int n) {
  Data day{Matrix(n, 1), Matrix::Zero(n, 1)};
  for (int i = 0; i < n; ++i) day.inputs(i, 0) = static_cast<double>(i) / (n - 1);
  return day;
}

}  // namespace

TEST_CASE("cycle_accepted: relative") {
  ValidationOptions o;
  o.rule = ValidationRule::relative;
  o.tolerance = 0.05;
  // negative LL: the floor is LL_before − 0.05·|LL_before|
  CHECK(cycle_accepted(-100.0, -104.0, 10, o));
  CHECK(cycle_accepted(-100.0, -105.0, 10, o));  // exactly at the floor: not worse than allowed
  CHECK_FALSE(cycle_accepted(-100.0, -105.1, 10, o));
  CHECK(cycle_accepted(-100.0, -50.0, 10, o));
  // positive LL
  CHECK(cycle_accepted(100.0, 95.5, 10, o));
  CHECK_FALSE(cycle_accepted(100.0, 94.0, 10, o));
  // the number of points does not matter
  CHECK(cycle_accepted(-100.0, -104.0, 1, o) == cycle_accepted(-100.0, -104.0, 1000, o));
  // non-finite
  CHECK_FALSE(cycle_accepted(-100.0, -std::numeric_limits<double>::infinity(), 10, o));
  CHECK_FALSE(cycle_accepted(-100.0, std::numeric_limits<double>::quiet_NaN(), 10, o));
  CHECK(cycle_accepted(-std::numeric_limits<double>::infinity(), -1e6, 10, o));
  o.tolerance = 0.0;
  CHECK(cycle_accepted(-100.0, -100.0, 10, o));
  CHECK_FALSE(cycle_accepted(-100.0, -100.0001, 10, o));
}

TEST_CASE("cycle_accepted: per_point") {
  ValidationOptions o;
  o.rule = ValidationRule::per_point;
  o.tolerance = 0.05;
  CHECK(cycle_accepted(-100.0, -100.4, 10, o));       // 0.04 per point
  CHECK_FALSE(cycle_accepted(-100.0, -100.6, 10, o)); // 0.06 per point
  CHECK(cycle_accepted(-100.0, -104.0, 100, o));      // 0.04 per point
  CHECK_FALSE(cycle_accepted(-100.0, -106.0, 100, o));
  CHECK(cycle_accepted(1.0, 0.96, 1, o));
  CHECK_FALSE(cycle_accepted(1.0, 0.94, 1, o));
  CHECK(cycle_accepted(-100.0, -90.0, 10, o));        // better is always accepted
  CHECK_FALSE(cycle_accepted(-100.0, std::numeric_limits<double>::quiet_NaN(), 10, o));
}

TEST_CASE("the validation phase follows its options") {
  ValidationOptions o;
  o.tolerance = 0.05;
  const auto relative = make_validation_phase(o);
  CHECK(relative->accept(figures(-100.0), figures(-104.0), 10).accepted());
  CHECK_FALSE(relative->accept(figures(-100.0), figures(-106.0), 10).accepted());
  o.rule = ValidationRule::per_point;
  const auto per_point = make_validation_phase(o);
  CHECK_FALSE(per_point->accept(figures(-100.0), figures(-104.0), 10).accepted());
  CHECK(per_point->accept(figures(-100.0), figures(-104.0), 100).accepted());
  o.rule = ValidationRule::per_point_rmse;
  const auto per_point_rmse = make_validation_phase(o);
  CHECK(per_point_rmse->accept(figures(-100.0, 1.0), figures(-100.0, 2.0), 10).reason == ValidationReason::rmse);
}

TEST_CASE("the LL-only rules give only accepted or ll, whatever the RMSE does") {
  for (const ValidationRule rule : {ValidationRule::relative, ValidationRule::per_point}) {
    CAPTURE(to_string(rule));
    const ValidationOptions o = with_rule(rule);
    CHECK(reason(figures(-100.0, 1.0), figures(-100.0, 1e6), 10, o) == ValidationReason::accepted);
    CHECK(reason(figures(-100.0, 1.0), figures(-100.0, kNaN), 10, o) == ValidationReason::accepted);
    CHECK(reason(figures(-100.0, 1.0), figures(-200.0, 1e6), 10, o) == ValidationReason::ll);
    CHECK(reason(figures(-100.0, 1.0), figures(-kInf, 1.0), 10, o) == ValidationReason::ll);
  }
}

TEST_CASE("per_point_rmse: each reason") {
  const ValidationOptions o = with_rule(ValidationRule::per_point_rmse);
  // 10 points: the mean LL may fall by 0.05 (a total of 0.5), the RMSE rise to 1.05 from 1
  CHECK(reason(figures(-100.0, 1.0), figures(-100.4, 1.04), 10, o) == ValidationReason::accepted);
  CHECK(reason(figures(-100.0, 1.0), figures(-100.5, 1.05), 10, o) == ValidationReason::accepted);  // at both limits
  CHECK(reason(figures(-100.0, 1.0), figures(-90.0, 0.5), 10, o) == ValidationReason::accepted);    // better
  CHECK(reason(figures(-100.0, 1.0), figures(-100.6, 1.0), 10, o) == ValidationReason::ll);
  CHECK(reason(figures(-100.0, 1.0), figures(-100.0, 1.06), 10, o) == ValidationReason::rmse);
  CHECK(reason(figures(-100.0, 1.0), figures(-100.6, 1.06), 10, o) == ValidationReason::ll_rmse);
  // the LL part is per point: the same fall over 100 points passes
  CHECK(reason(figures(-100.0, 1.0), figures(-104.0, 1.0), 100, o) == ValidationReason::accepted);
  CHECK(reason(figures(-100.0, 1.0), figures(-104.0, 1.0), 10, o) == ValidationReason::ll);
  // the RMSE part is relative: scale free
  CHECK(reason(figures(-100.0, 1e-3), figures(-100.0, 1.04e-3), 10, o) == ValidationReason::accepted);
  CHECK(reason(figures(-100.0, 1e3), figures(-100.0, 1.06e3), 10, o) == ValidationReason::rmse);
}

TEST_CASE("per_point_rmse: tolerances and figures that are not finite") {
  ValidationOptions o = with_rule(ValidationRule::per_point_rmse);
  o.rmse_tolerance = 0.0;
  CHECK(reason(figures(-100.0, 1.0), figures(-100.0, 1.0), 10, o) == ValidationReason::accepted);
  CHECK(reason(figures(-100.0, 1.0), figures(-100.0, std::nextafter(1.0, 2.0)), 10, o) == ValidationReason::rmse);
  o.rmse_tolerance = 1.0;  // the RMSE may double
  CHECK(reason(figures(-100.0, 1.0), figures(-100.0, 2.0), 10, o) == ValidationReason::accepted);
  CHECK(reason(figures(-100.0, 1.0), figures(-100.0, 2.01), 10, o) == ValidationReason::rmse);
  o.rmse_tolerance = 0.05;
  CHECK(reason(figures(-100.0, 1.0), figures(-100.0, kInf), 10, o) == ValidationReason::rmse);
  CHECK(reason(figures(-100.0, 1.0), figures(-100.0, kNaN), 10, o) == ValidationReason::rmse);
  CHECK(reason(figures(-100.0, 1.0), figures(kNaN, kNaN), 10, o) == ValidationReason::ll_rmse);
  // a figure that was not finite before cannot reject
  CHECK(reason(figures(-kInf, kInf), figures(-1e6, 1e6), 10, o) == ValidationReason::accepted);
  CHECK(reason(figures(-100.0, 0.0), figures(-100.0, 0.0), 10, o) == ValidationReason::accepted);
}

TEST_CASE("an LL that rises while the mean prediction is ruined: per_point_rmse rejects, relative accepts") {
  const Data day = flat_day(20);
  const Evaluation before = evaluate(honest_model(), day);
  const Evaluation after = evaluate(ruined_model(), day);
  // the mixture's likelihood: one expert explains every point, so the LL rises ...
  REQUIRE(after.log_likelihood > before.log_likelihood);
  // ... while Σ_j g_j ŷ_j = 500 where y = 0 and the honest model predicted 0.5
  CHECK(before.rmse == doctest::Approx(0.5).epsilon(1e-12));
  CHECK(after.rmse == doctest::Approx(500.0).epsilon(1e-12));
  CHECK(judge_cycle(before, after, day.size(), with_rule(ValidationRule::relative)).accepted());
  CHECK(judge_cycle(before, after, day.size(), with_rule(ValidationRule::per_point)).accepted());
  CHECK(reason(before, after, day.size(), with_rule(ValidationRule::per_point_rmse)) == ValidationReason::rmse);
}

TEST_CASE("a validate row carries what the rule compared and its reason; a rejected night rolls back") {
  const Data day = flat_day(30);
  for (const ValidationRule rule : {ValidationRule::relative, ValidationRule::per_point_rmse}) {
    CAPTURE(to_string(rule));
    LearnerOptions options;
    options.validation = with_rule(rule);
    options.validation.data = ValidationData::day;
    options.pruning.enabled = false;
    options.sleep.max_cycles = 1;
    ValidateRows observer;
    WakeSleepLearner learner(options, 1, 1, 1, nullptr, &observer);
    learner.set_wake_phase(std::make_unique<ModelWake>(honest_model()));
    learner.set_optimization_phase(std::make_unique<ModelNight>(ruined_model()));  // ruins the mean prediction
    learner.learn_day(day);
    REQUIRE(observer.rows.size() == 1);
    const CurvePoint& row = observer.rows.front();
    REQUIRE(row.validation.has_value());
    const ValidationCheck& check = *row.validation;
    CHECK(check.points == day.size());
    CHECK(check.ll_before == evaluate(honest_model(), day).log_likelihood);
    CHECK(check.rmse_before == evaluate(honest_model(), day).rmse);
    CHECK(check.ll_after == evaluate(ruined_model(), day).log_likelihood);
    CHECK(check.rmse_after == evaluate(ruined_model(), day).rmse);
    const bool rejects = rule == ValidationRule::per_point_rmse;
    CHECK(check.reason == (rejects ? ValidationReason::rmse : ValidationReason::accepted));
    CHECK(row.accepted == (rejects ? 0 : 1));
    CHECK(learner.model().size() == (rejects ? 1 : 2));  // rolled back to the honest model, or kept
  }
}

TEST_CASE("rows other than validate carry no validation figures") {
  LearnerOptions options;
  options.pruning.enabled = false;
  options.sleep.max_cycles = 1;
  struct All final : Observer {
    int without = 0, with = 0;
    void on_curve(const CurvePoint& point, const Model&) override {
      (point.validation.has_value() == (point.phase == Phase::validate) ? with : without) += 1;
    }
  } observer;
  WakeSleepLearner learner(options, 1, 1, 1, nullptr, &observer);
  learner.set_wake_phase(std::make_unique<ModelWake>(honest_model()));
  learner.set_optimization_phase(std::make_unique<ModelNight>(ruined_model()));  // ruins the mean prediction
  learner.learn_day(flat_day(10));
  CHECK(observer.without == 0);
  CHECK(observer.with == 3);  // wake, optimize, validate
}

TEST_CASE("the reasons' names") {
  CHECK(enum_names_joined<ValidationReason>() == "accepted, ll, rmse, ll_rmse");
  CHECK(enum_names_joined<ValidationRule>() == "relative, per_point, per_point_rmse");
  CHECK(enum_names_joined<ValidationData>() == "test, day, holdout");
}
