// validation.data = holdout (core/validation.hpp, learner.hpp): a fraction of each day's points, drawn
// from the learner's Rng, that neither the day's learning nor the night sees, and only validation does.
#include <doctest/doctest.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "core/learner.hpp"
#include "core/sine_fixture.hpp"
#include "core/validation.hpp"

using namespace wsmoe;
using namespace wsmoe::testing;

namespace {

/// What each phase was given: the inputs the wake learned (one list per day), the sizes the pruning and
/// the optimisation saw, the validation's point counts; the real phases do the work.
struct Seen {
  std::vector<std::vector<double>> learned;
  std::vector<Eigen::Index> pruned_on, optimised_on, validated_on;
};

struct RecordingWake final : WakePhase {
  explicit RecordingWake(Seen& seen, const OnlineOptions& options) : seen_(seen), real_(make_wake_phase(options)) {}
  int learn(Model& model, const Data& day, std::span<const int> order, Rng& rng, int forced) override {
    seen_.learned.emplace_back(day.inputs.col(0).begin(), day.inputs.col(0).end());
    return real_->learn(model, day, order, rng, forced);
  }
  Seen& seen_;
  std::unique_ptr<WakePhase> real_;
};

struct RecordingPruning final : PruningPhase {
  RecordingPruning(Seen& seen, const PruningOptions& options) : seen_(seen), real_(make_pruning_phase(options)) {}
  int prune(Model& model, Vector& zeta, const Data& today) override {
    seen_.pruned_on.push_back(today.size());
    return real_->prune(model, zeta, today);
  }
  Seen& seen_;
  std::unique_ptr<PruningPhase> real_;
};

struct RecordingOptimisation final : OptimizationPhase {
  RecordingOptimisation(Seen& seen, const OptimizationOptions& options)
      : seen_(seen), real_(make_optimization_phase(options, OnlineOptions{}.gate_variance)) {}
  [[nodiscard]] Vector bounds(const Model& model, const Vector& zeta) const override {
    return real_->bounds(model, zeta);
  }
  void optimise(Model& model, const Data& today, const Vector& epsilon,
                const std::function<void(int)>& after_iteration) override {
    seen_.optimised_on.push_back(today.size());
    real_->optimise(model, today, epsilon, after_iteration);
  }
  Seen& seen_;
  std::unique_ptr<OptimizationPhase> real_;
};

struct RecordingValidation final : ValidationPhase {
  RecordingValidation(Seen& seen, const ValidationOptions& options)
      : seen_(seen), real_(make_validation_phase(options)) {}
  [[nodiscard]] ValidationVerdict accept(const Evaluation& before, const Evaluation& after,
                                         Eigen::Index n_points) const override {
    seen_.validated_on.push_back(n_points);
    return real_->accept(before, after, n_points);
  }
  Seen& seen_;
  std::unique_ptr<ValidationPhase> real_;
};

LearnerOptions holdout_options(double fraction = 0.1) {
  LearnerOptions options;
  options.validation.data = ValidationData::holdout;
  options.validation.holdout_fraction = fraction;
  options.optimization.iterations = 5;
  options.sleep.max_cycles = 2;
  return options;
}

/// A learner whose phases report to `seen`.
std::unique_ptr<WakeSleepLearner> recording_learner(const LearnerOptions& options, std::uint64_t seed, Seen& seen,
                                                    const Data* test = nullptr, Observer* observer = nullptr) {
  auto learner = std::make_unique<WakeSleepLearner>(options, 1, 1, seed, test, observer);
  learner->set_wake_phase(std::make_unique<RecordingWake>(seen, options.online));
  learner->set_pruning_phase(std::make_unique<RecordingPruning>(seen, options.pruning));
  learner->set_optimization_phase(std::make_unique<RecordingOptimisation>(seen, options.optimization));
  learner->set_validation_phase(std::make_unique<RecordingValidation>(seen, options.validation));
  return learner;
}

Data rows(const Data& all, int from, int to) {
  return Data{all.inputs.middleRows(from, to - from), all.targets.middleRows(from, to - from)};
}

/// The points of `day` whose inputs are not in `learned`, in the day's order.
Data withheld_points(const Data& day, const std::vector<double>& learned) {
  std::vector<Eigen::Index> index;
  for (Eigen::Index n = 0; n < day.size(); ++n)
    if (std::find(learned.begin(), learned.end(), day.inputs(n, 0)) == learned.end()) index.push_back(n);
  return Data{day.inputs(index, Eigen::all), day.targets(index, Eigen::all)};
}

void check_same_model(const Model& a, const Model& b) {
  REQUIRE(a.size() == b.size());
  for (int j = 0; j < a.size(); ++j) {
    CHECK(a.expert(j).alpha == b.expert(j).alpha);
    CHECK(a.expert(j).gate.mean() == b.expert(j).gate.mean());
    CHECK(a.expert(j).gate.covariance() == b.expert(j).gate.covariance());
    CHECK(a.expert(j).beta == b.expert(j).beta);
  }
}

}  // namespace

TEST_CASE("holdout_count: round(fraction·n), one point left each side, none of a day of one point") {
  CHECK(holdout_count(0, 0.1) == 0);
  CHECK(holdout_count(1, 0.1) == 0);
  CHECK(holdout_count(1, 0.9) == 0);
  CHECK(holdout_count(2, 0.1) == 1);   // round(0.2) = 0, but one point validates
  CHECK(holdout_count(2, 0.9) == 1);   // one point is left to learn
  CHECK(holdout_count(10, 0.1) == 1);
  CHECK(holdout_count(10, 0.25) == 3);  // round(2.5): halves away from zero
  CHECK(holdout_count(10, 0.99) == 9);
  CHECK(holdout_count(560, 0.1) == 56);
  CHECK(holdout_count(400, 0.5) == 200);
}

TEST_CASE("the holdout is withheld from the day's learning and the night, and validates alone") {
  const Data day = sine_train(21, 200);
  Seen seen;
  const auto learner = recording_learner(holdout_options(0.1), 21, seen);
  learner->learn_day(day);
  REQUIRE(seen.learned.size() == 1);
  CHECK(seen.learned[0].size() == 180u);
  CHECK(learner->held_samples() == 180);
  CHECK(learner->held_out_samples() == 20);
  REQUIRE(!seen.optimised_on.empty());
  for (const Eigen::Index n : seen.pruned_on) CHECK(n == 180);
  for (const Eigen::Index n : seen.optimised_on) CHECK(n == 180);
  REQUIRE(!seen.validated_on.empty());
  for (const Eigen::Index n : seen.validated_on) CHECK(n == 20);
  // the points learned are the day's, each once, in the day's order
  std::vector<double> day_inputs(day.inputs.col(0).begin(), day.inputs.col(0).end());
  std::vector<double> learned = seen.learned[0];
  CHECK(std::is_sorted(learned.begin(), learned.end(), [&](double a, double b) {
    return std::find(day_inputs.begin(), day_inputs.end(), a) < std::find(day_inputs.begin(), day_inputs.end(), b);
  }));
  std::sort(learned.begin(), learned.end());
  CHECK(std::adjacent_find(learned.begin(), learned.end()) == learned.end());
  for (const double x : learned) CHECK(std::find(day_inputs.begin(), day_inputs.end(), x) != day_inputs.end());
  CHECK(withheld_points(day, seen.learned[0]).size() == 20);
}

TEST_CASE("a validate row's figures are the holdout's, before and after the cycle") {
  const Data day = sine_train(22, 150);
  struct Rows final : Observer {
    std::vector<CurvePoint> validate;
    Model after_wake;
    void on_curve(const CurvePoint& point, const Model& model) override {
      if (point.phase == Phase::wake) after_wake = model;
      if (point.phase == Phase::validate) validate.push_back(point);
    }
  } observer;
  Seen seen;
  LearnerOptions options = holdout_options(0.2);
  options.sleep.max_cycles = 1;
  const auto learner = recording_learner(options, 22, seen, nullptr, &observer);
  learner->learn_day(day);
  REQUIRE(observer.validate.size() == 1);
  REQUIRE(observer.validate[0].validation.has_value());
  const ValidationCheck& check = *observer.validate[0].validation;
  const Data holdout = withheld_points(day, seen.learned.at(0));
  CHECK(check.points == 30);
  REQUIRE(holdout.size() == 30);
  const Evaluation expected = evaluate(observer.after_wake, holdout);  // the model before the (only) cycle
  CHECK(check.ll_before == expected.log_likelihood);
  CHECK(check.rmse_before == expected.rmse);
}

TEST_CASE("the holdout is reproducible by seed and differs between seeds") {
  const Data day = sine_train(23, 120);
  Seen a, b, c;
  recording_learner(holdout_options(), 5, a)->learn_day(day);
  recording_learner(holdout_options(), 5, b)->learn_day(day);
  recording_learner(holdout_options(), 6, c)->learn_day(day);
  CHECK(a.learned == b.learned);
  CHECK(a.learned != c.learned);
}

TEST_CASE("without a holdout the learner draws nothing for it: the same model as before") {
  const Data train = sine_train(24);
  const Data test = sine_test();
  // validation.data = holdout where nothing validates: the night is off (method online) or validation is
  for (const bool validation_off : {false, true}) {
    CAPTURE(validation_off);
    LearnerOptions holdout = holdout_options();
    LearnerOptions plain = holdout;
    plain.validation.data = ValidationData::test;
    for (LearnerOptions* options : {&holdout, &plain}) {
      if (validation_off) options->validation.enabled = false;
      else options->sleep_enabled = false;
    }
    WakeSleepLearner a(holdout, 1, 1, 24, &test, nullptr);
    WakeSleepLearner b(plain, 1, 1, 24, &test, nullptr);
    for (const Data& day : {rows(train, 0, 280), rows(train, 280, 560)}) {
      a.learn_day(day);
      b.learn_day(day);
    }
    CHECK(a.held_out_samples() == 0);
    CHECK(a.held_samples() == 280);
    check_same_model(a.model(), b.model());
  }
}

TEST_CASE("with archiving the holdout is archived apart: the night never learns it, validation sees all days'") {
  const Data train = sine_train(25);
  Seen seen;
  LearnerOptions options = holdout_options(0.1);
  options.archiving = true;
  options.sleep.max_cycles = 1;
  const auto learner = recording_learner(options, 25, seen);
  learner->learn_day(rows(train, 0, 300));
  learner->learn_day(rows(train, 300, 560));
  CHECK(learner->held_samples() == 270 + 234);
  CHECK(learner->held_out_samples() == 30 + 26);
  REQUIRE(seen.learned.size() == 2);
  CHECK(seen.learned[1].size() == 234u);  // the day learns today's points only
  CHECK(seen.optimised_on == std::vector<Eigen::Index>{270, 504});
  CHECK(seen.validated_on == std::vector<Eigen::Index>{30, 56});
}

TEST_CASE("a day of one point is learned whole and validated on itself") {
  Seen seen;
  LearnerOptions options = holdout_options(0.5);
  options.sleep.max_cycles = 1;
  const auto learner = recording_learner(options, 26, seen);
  learner->learn_day(sine_train(26, 1));
  REQUIRE(seen.learned.size() == 1);
  CHECK(seen.learned[0].size() == 1u);
  CHECK(learner->held_out_samples() == 0);
  CHECK(seen.validated_on == std::vector<Eigen::Index>{1});
}
