// The wake-sleep learner (docs/design.md §4–§5): rollback, data held, carrying a model on,
// the curves (the validation rules: test_validation.cpp).
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/learner.hpp"
#include "core/sine_fixture.hpp"
#include "core/validation.hpp"

using namespace wsmoe;
using namespace wsmoe::testing;

namespace {

Data rows(const Data& all, int from, int to) {
  return Data{all.inputs.middleRows(from, to - from), all.targets.middleRows(from, to - from)};
}

/// Every stored parameter of two experts equal, bit for bit.
void check_same_expert(const Expert& a, const Expert& b, bool aged_and_cleared) {
  CHECK(a.alpha == b.alpha);
  CHECK(a.gate.mean() == b.gate.mean());
  CHECK(a.gate.covariance() == b.gate.covariance());
  CHECK(a.gate.cholesky() == b.gate.cholesky());
  CHECK(a.gate.log_det() == b.gate.log_det());
  CHECK(a.beta == b.beta);
  CHECK(a.variance == b.variance);
  CHECK(a.rls_p == b.rls_p);
  CHECK(a.rls_denominator == b.rls_denominator);
  if (aged_and_cleared) {
    CHECK(b.age == a.age + 1.0);
    CHECK(b.swa == 0.0);
  } else {
    CHECK(a.age == b.age);
    CHECK(a.swa == b.swa);
  }
}

struct AlwaysReject final : ValidationPhase {
  mutable int calls = 0;
  mutable Eigen::Index points = 0;
  [[nodiscard]] ValidationVerdict accept(const Evaluation&, const Evaluation&, Eigen::Index n) const override {
    ++calls;
    points = n;
    return {ValidationReason::ll};
  }
};

struct CountingAccept final : ValidationPhase {
  mutable Eigen::Index points = 0;
  [[nodiscard]] ValidationVerdict accept(const Evaluation&, const Evaluation&, Eigen::Index n) const override {
    points = n;
    return {};
  }
};

/// Records the curves, the model at the end of the wake and after the last EM iteration.
struct Recorder final : Observer {
  const Data* evaluation = nullptr;
  std::vector<CurvePoint> points;
  std::vector<std::pair<int, Phase>> phases;
  Model after_wake;
  Model after_optimise;
  int bad_evaluations = 0;
  void on_phase(int day, Phase phase) override { phases.emplace_back(day, phase); }
  void on_curve(const CurvePoint& point, const Model& model) override {
    points.push_back(point);
    if (point.phase == Phase::wake) after_wake = model;
    if (point.phase == Phase::optimize) after_optimise = model;
    if (point.model_size != model.size()) ++bad_evaluations;
    if (evaluation != nullptr) {
      const Evaluation e = evaluate(model, *evaluation);
      if (e.log_likelihood != point.ll || e.rmse != point.rmse) ++bad_evaluations;
    }
  }
};

}  // namespace

TEST_CASE("a rejected cycle restores the model from before it, bit for bit") {
  const Data train = sine_train(1);
  const Data test = sine_test();
  Recorder recorder;
  LearnerOptions options;
  options.optimization.bounds = false;  // plain EM at night: the model moves a lot
  WakeSleepLearner learner(options, 1, 1, 1, &test, &recorder);
  auto reject = std::make_unique<AlwaysReject>();
  const AlwaysReject* judge = reject.get();
  learner.set_validation_phase(std::move(reject));
  learner.learn_day(train);
  CHECK(judge->calls == 1);  // a rejected cycle ends the night
  CHECK(judge->points == test.size());  // validation.data = test by default
  const Model& before = recorder.after_wake;
  const Model& after = learner.model();
  REQUIRE(before.size() > 5);
  REQUIRE(after.size() == before.size());
  // the night did change the model before it was rolled back
  REQUIRE(recorder.after_optimise.size() > 0);
  double moved = 0.0;
  for (int j = 0; j < recorder.after_optimise.size() && j < before.size(); ++j)
    moved += (recorder.after_optimise.expert(j).beta - before.expert(j).beta).norm();
  CHECK((moved > 1e-3 || recorder.after_optimise.size() != before.size()));
  for (int j = 0; j < before.size(); ++j) {
    CAPTURE(j);
    check_same_expert(before.expert(j), after.expert(j), true);
  }
  CHECK(after.day() == 1);
  REQUIRE(!recorder.points.empty());
  CHECK(recorder.points.back().phase == Phase::validate);
  CHECK(recorder.points.back().accepted == 0);
}

TEST_CASE("validation on today's data validates on the day's points") {
  const Data train = sine_train(2);
  const Data test = sine_test();
  LearnerOptions options;
  options.validation.data = ValidationData::day;
  options.sleep.max_cycles = 1;
  WakeSleepLearner learner(options, 1, 1, 2, &test, nullptr);
  auto judge = std::make_unique<CountingAccept>();
  const CountingAccept* seen = judge.get();
  learner.set_validation_phase(std::move(judge));
  learner.learn_day(rows(train, 0, 100));
  CHECK(seen->points == 100);
}

TEST_CASE("the learner holds only the current day's data, unless archiving") {
  const Data train = sine_train(3);
  const Data test = sine_test();
  const Data day1 = rows(train, 0, 300);
  const Data day2 = rows(train, 300, 560);
  for (const bool archiving : {false, true}) {
    CAPTURE(archiving);
    LearnerOptions options;
    options.archiving = archiving;
    options.optimization.iterations = 5;
    WakeSleepLearner learner(options, 1, 1, 3, &test, nullptr);
    learner.learn_day(day1);
    CHECK(learner.held_samples() == 300);
    learner.learn_day(day2);
    CHECK(learner.held_samples() == (archiving ? 560 : 260));
  }
}

TEST_CASE("a run started from a model carries its days and ages on") {
  const Data train = sine_train(4);
  const Data test = sine_test();
  LearnerOptions options;
  options.optimization.iterations = 10;
  WakeSleepLearner first(options, 1, 1, 4, &test, nullptr);
  first.learn_day(rows(train, 0, 280));
  first.learn_day(rows(train, 280, 560));
  const Model saved = first.model();
  REQUIRE(saved.day() == 2);
  REQUIRE(saved.size() > 0);
  double oldest = 0.0;
  for (const auto& e : saved.experts()) oldest = std::max(oldest, e.age);
  CHECK(oldest == 3.0);  // created on day 1, aged after two nights

  SUBCASE("wake only: every expert ages by one day, none is forced") {
    LearnerOptions wake_only = options;
    wake_only.sleep_enabled = false;
    wake_only.online.init_experts = 5;  // would force 5 new experts on a fresh model
    WakeSleepLearner next(wake_only, 1, 1, 99, &test, nullptr);
    next.start_from(saved);
    // Day 3: points the model already covers (x of the saved gates' centres).
    Data day3{Matrix(saved.size(), 1), Matrix(saved.size(), 1)};
    for (int j = 0; j < saved.size(); ++j) {
      day3.inputs(j, 0) = saved.expert(j).gate.mean()(0);
      day3.targets(j, 0) = std::sin(day3.inputs(j, 0));
    }
    next.learn_day(day3);
    CHECK(next.model().day() == 3);
    REQUIRE(next.model().size() == saved.size());  // all covered: nothing new, nothing forced
    for (int j = 0; j < saved.size(); ++j) CHECK(next.model().expert(j).age == saved.expert(j).age + 1.0);
  }
  SUBCASE("with the night: the day counter continues and old experts stay old") {
    WakeSleepLearner next(options, 1, 1, 99, &test, nullptr);
    next.start_from(saved);
    next.learn_day(sine_train(5, 100));
    CHECK(next.model().day() == 3);
    double next_oldest = 0.0;
    for (const auto& e : next.model().experts()) next_oldest = std::max(next_oldest, e.age);
    CHECK(next_oldest == 4.0);
  }
  SUBCASE("dimensions must match") {
    WakeSleepLearner wrong(options, 2, 1, 1, nullptr, nullptr);
    CHECK_THROWS_AS(wrong.start_from(saved), std::invalid_argument);
  }
}

TEST_CASE("the curves: wake, then prune / optimize... / validate per cycle, in order") {
  const Data train = sine_train(6);
  const Data test = sine_test();
  Recorder recorder;
  recorder.evaluation = &test;
  LearnerOptions options;
  options.epochs = 2;
  options.optimization.iterations = 7;
  options.sleep.max_cycles = 3;
  options.pruning.threshold = 0.03;  // so that cycles remove experts and the night runs several
  WakeSleepLearner learner(options, 1, 1, 6, &test, &recorder);
  learner.learn_day(rows(train, 0, 280));
  learner.learn_day(rows(train, 280, 560));
  CHECK(recorder.bad_evaluations == 0);  // ll, rmse, size describe the model handed over

  std::size_t i = 0;
  int total_cycles = 0;
  const auto& p = recorder.points;
  for (int day = 1; day <= 2; ++day) {
    CAPTURE(day);
    for (int epoch = 1; epoch <= 2; ++epoch, ++i) {
      REQUIRE(i < p.size());
      CHECK(p[i].day == day);
      CHECK(p[i].phase == Phase::wake);
      CHECK(p[i].iteration == epoch);
      CHECK(p[i].accepted == -1);
    }
    int cycles = 0;
    for (int cycle = 1; cycle <= 3; ++cycle) {
      CAPTURE(cycle);
      REQUIRE(i < p.size());
      const int size_before = i > 0 ? p[i - 1].model_size : 0;
      CHECK(p[i].day == day);
      CHECK(p[i].phase == Phase::prune);
      CHECK(p[i].iteration == cycle);
      ++i;
      for (int it = 1; it <= 7; ++it, ++i) {
        REQUIRE(i < p.size());
        CHECK(p[i].phase == Phase::optimize);
        CHECK(p[i].iteration == it);
        CHECK(p[i].accepted == -1);
      }
      REQUIRE(i < p.size());
      CHECK(p[i].phase == Phase::validate);
      CHECK(p[i].iteration == cycle);
      CHECK((p[i].accepted == 0 || p[i].accepted == 1));
      const bool stop = p[i].accepted == 0 || p[i].model_size == size_before;
      ++i;
      ++cycles;
      if (stop) break;
    }
    MESSAGE("day ", day, ": ", cycles, " cycle(s)");
    total_cycles += cycles;
  }
  CHECK(total_cycles > 2);  // some night ran more than one cycle
  CHECK(i == p.size());
  // the phases were announced in the same order
  REQUIRE(!recorder.phases.empty());
  CHECK(recorder.phases.front() == std::make_pair(1, Phase::wake));
}

TEST_CASE("snapshots: before EM after pruning, after EM with the cycle's verdict") {
  struct Snapshots final : Observer {
    std::vector<std::string> events;
    Model last_optimised;
    int size_at_prune = -1;
    int mismatches = 0;
    [[nodiscard]] bool wants_snapshots() const override { return true; }
    void on_curve(const CurvePoint& p, const Model& model) override {
      events.push_back(std::string(to_string(p.phase)) + (p.phase == Phase::validate ? std::to_string(p.accepted) : ""));
      if (p.phase == Phase::prune) size_at_prune = model.size();
      if (p.phase == Phase::optimize) last_optimised = model;
    }
    void on_snapshot(const Snapshot& s) override {
      events.push_back(s.after ? "after" + std::to_string(s.accepted) : "before");
      if (s.model == nullptr || s.epsilon == nullptr) {
        ++mismatches;
        return;
      }
      if (s.epsilon->size() != s.model->size()) ++mismatches;  // bounds on: one ε per expert
      if (!s.after && s.model->size() != size_at_prune) ++mismatches;
      if (s.after) {
        if (s.model->size() != last_optimised.size()) ++mismatches;
        for (int j = 0; j < s.model->size() && j < last_optimised.size(); ++j)
          if (s.model->expert(j).beta != last_optimised.expert(j).beta) ++mismatches;
      }
    }
  } observer;
  const Data train = sine_train(10);
  const Data test = sine_test();
  LearnerOptions options;
  options.optimization.iterations = 2;
  options.sleep.max_cycles = 1;
  WakeSleepLearner learner(options, 1, 1, 10, &test, &observer);
  learner.learn_day(train);
  CHECK(observer.mismatches == 0);
  REQUIRE(observer.events.size() == 7u);
  CHECK(observer.events[0] == "wake");
  CHECK(observer.events[1] == "prune");
  CHECK(observer.events[2] == "before");
  CHECK(observer.events[3] == "optimize");
  CHECK(observer.events[4] == "optimize");
  REQUIRE(observer.events[5].rfind("validate", 0) == 0);
  // the after snapshot comes once the verdict is known, with the same verdict
  CHECK(observer.events[6] == "after" + observer.events[5].substr(8));
}

TEST_CASE("without a night only wake rows are reported; fit_em reports optimize rows") {
  const Data train = sine_train(7);
  const Data test = sine_test();
  Recorder recorder;
  LearnerOptions options;
  options.sleep_enabled = false;
  options.epochs = 3;
  WakeSleepLearner learner(options, 1, 1, 7, &test, &recorder);
  learner.learn_day(train);
  REQUIRE(recorder.points.size() == 3);
  for (int e = 0; e < 3; ++e) {
    CHECK(recorder.points[static_cast<std::size_t>(e)].phase == Phase::wake);
    CHECK(recorder.points[static_cast<std::size_t>(e)].iteration == e + 1);
  }
  Recorder em_recorder;
  EmOptions em;
  em.iterations = 6;
  const Model model = fit_em(train, em, 7, nullptr, &em_recorder);  // no evaluation: ll and rmse stay 0
  REQUIRE(em_recorder.points.size() == 6);
  for (int i = 0; i < 6; ++i) {
    CHECK(em_recorder.points[static_cast<std::size_t>(i)].phase == Phase::optimize);
    CHECK(em_recorder.points[static_cast<std::size_t>(i)].iteration == i + 1);
  }
  CHECK(em_recorder.points.back().rmse == 0.0);
  CHECK(em_recorder.points.back().model_size == 20);
  CHECK(model.day() == 1);
}

TEST_CASE("the same seed gives the same model") {
  const Data train = sine_train(8);
  const Data test = sine_test();
  LearnerOptions options;
  options.optimization.iterations = 10;
  WakeSleepLearner a(options, 1, 1, 8, &test, nullptr);
  WakeSleepLearner b(options, 1, 1, 8, &test, nullptr);
  a.learn_day(train);
  b.learn_day(train);
  REQUIRE(a.model().size() == b.model().size());
  for (int j = 0; j < a.model().size(); ++j) check_same_expert(a.model().expert(j), b.model().expert(j), false);
  WakeSleepLearner c(options, 1, 1, 9, &test, nullptr);
  c.learn_day(train);
  CHECK(evaluate(c.model(), test).rmse != evaluate(a.model(), test).rmse);
}

TEST_CASE("an observer can stop the run") {
  struct Stopper final : Observer {
    [[nodiscard]] bool stop_requested() const override { return true; }
  } stopper;
  const Data train = sine_train(9, 50);
  WakeSleepLearner learner(LearnerOptions{}, 1, 1, 9, nullptr, &stopper);
  CHECK_THROWS_AS(learner.learn_day(train), Cancelled);
}
