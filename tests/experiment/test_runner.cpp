// The trial runner: per-configuration figures (§6), best trial, curves, retention, determinism.
#include <doctest/doctest.h>

#include <cmath>

#include "experiment/config_json.hpp"
#include "experiment/outputs.hpp"
#include "experiment/runner.hpp"

using namespace wsmoe;

namespace {

TrialResult trial_with(int index, int size, double ll, double rmse) {
  TrialResult t;
  t.trial = index;
  t.model_size = size;
  t.evaluation = {ll, rmse, rmse * rmse};
  return t;
}

RunConfig config_from(const char* text) { return parse_config(nlohmann::json::parse(text), ConfigSource::cli); }

}  // namespace

TEST_CASE("summarize: best per column, averages and the population std") {
  const std::vector<TrialResult> trials{trial_with(0, 10, -5.0, 0.3), trial_with(1, 20, 7.0, 0.1),
                                        trial_with(2, 30, 1.0, 0.2)};
  const Summary s = summarize(RunConfig{}, "sine", trials, 1.5);
  CHECK(s.model_size_avg == doctest::Approx(20.0));
  CHECK(s.ll_best == 7.0);  // max
  CHECK(s.ll_avg == doctest::Approx(1.0));
  CHECK(s.ll_std == doctest::Approx(std::sqrt((36.0 + 36.0 + 0.0) / 3.0)).epsilon(1e-12));  // population std
  CHECK(s.rmse_best == 0.1);  // min
  CHECK(s.rmse_avg == doctest::Approx(0.2));
  CHECK(s.rmse_std == doctest::Approx(std::sqrt(0.02 / 3.0)).epsilon(1e-12));
  CHECK(s.mse_best == doctest::Approx(0.01));
  CHECK(s.trials == 3);
  CHECK(s.method == std::string("wake_sleep"));
  const Summary one = summarize(RunConfig{}, "sine", {trial_with(0, 5, 2.0, 0.4)}, 0.0);
  CHECK(one.rmse_std == 0.0);
  CHECK(one.ll_std == 0.0);
}

TEST_CASE("the best trial has the lowest RMSE, the lowest index on ties") {
  CHECK(best_trial({trial_with(0, 1, 0, 0.3), trial_with(1, 1, 0, 0.1), trial_with(2, 1, 0, 0.1)}) == 1);
  CHECK(best_trial({trial_with(0, 1, 0, 0.1), trial_with(1, 1, 0, 0.2)}) == 0);
}

TEST_CASE("a run reports curves in step order, retention per earlier day, and results independent of threads") {
  const RunConfig one = config_from(R"({"trials": 3, "days": 3, "threads": 1, "sleep": {"max_cycles": 2}})");
  RunConfig two = one;
  two.threads = 2;
  const RunResult a = run_experiment(one, {});
  const RunResult b = run_experiment(two, {});
  REQUIRE(a.trials.size() == 3);
  for (const TrialResult& t : a.trials) {
    for (std::size_t i = 0; i < t.curves.size(); ++i) CHECK(t.curves[i].step == static_cast<int>(i));
    CHECK(t.curves.front().point.phase == Phase::wake);
    CHECK(t.curves.back().point.day == 3);
    // after day d there is one retention row per region 1..d (each region has test points here)
    CHECK(t.retention.size() == 1 + 2 + 3);
    for (const RetentionRow& r : t.retention) {
      CHECK(r.region_day <= r.after_day);
      CHECK(std::isfinite(r.rmse));
    }
    CHECK(t.model_size == t.model.size());
  }
  CHECK(curves_csv(a) == curves_csv(b));
  CHECK(retention_csv(a) == retention_csv(b));
  CHECK(predictions_csv(a) == predictions_csv(b));
  CHECK(a.summary.rmse_avg == b.summary.rmse_avg);
}

TEST_CASE("standardize reports in the original units") {
  const RunConfig raw = config_from(R"({"trials": 2, "method": "em", "em": {"experts": 5, "iterations": 10}})");
  RunConfig standardized = raw;
  standardized.standardize = true;
  const RunResult r = run_experiment(standardized, {});
  REQUIRE(r.trials.front().standardizer.has_value());
  // sine's targets are in [-1, 1]: an RMSE in original units stays well below the target range.
  CHECK(r.summary.rmse_avg < 0.5);
  const RunResult p = run_experiment(raw, {});
  CHECK(std::abs(r.summary.rmse_avg - p.summary.rmse_avg) < 0.2);
}

TEST_CASE("a run that asks for more days than samples, or a missing column, names the key") {
  RunConfig config = config_from(R"({"trials": 1, "dataset": "nelson", "days": 200})");
  CHECK_THROWS_WITH_AS(run_experiment(config, {}), doctest::Contains("days"), ConfigError);
  config = config_from(R"({"trials": 1, "dataset": "nelson", "split_column": 2})");
  try {
    run_experiment(config, {});
    FAIL("expected a ConfigError");
  } catch (const ConfigError& e) {
    CHECK(e.field() == "split_column");
  }
}
