// run_experiments (experiment/runner.hpp): several runs' trials in one pool give each run's own
// results, bitwise, on any number of threads, and errors come back in run order.
#include <doctest/doctest.h>

#include <atomic>

#include "experiment/config_json.hpp"
#include "experiment/outputs.hpp"
#include "experiment/runner.hpp"

using namespace wsmoe;

namespace {

RunConfig config_from(const char* text) { return parse_config(nlohmann::json::parse(text), ConfigSource::cli); }

/// Counts the trials a listener saw finish.
class FinishedCount final : public RunListener {
 public:
  void on_trial_finished(const TrialResult&) override { ++count; }
  std::atomic<int> count{0};
};

void check_same_run(const RunResult& pooled, const RunResult& alone) {
  CHECK(curves_csv(pooled) == curves_csv(alone));
  REQUIRE(pooled.trials.size() == alone.trials.size());
  for (std::size_t t = 0; t < alone.trials.size(); ++t) {  // trials.csv but for its seconds
    CHECK(pooled.trials[t].seed == alone.trials[t].seed);
    CHECK(pooled.trials[t].model_size == alone.trials[t].model_size);
    CHECK(pooled.trials[t].evaluation.log_likelihood == alone.trials[t].evaluation.log_likelihood);
    CHECK(pooled.trials[t].evaluation.rmse == alone.trials[t].evaluation.rmse);
  }
  CHECK(predictions_csv(pooled) == predictions_csv(alone));
  CHECK(pooled.best_trial == alone.best_trial);
  CHECK(pooled.summary.rmse_avg == alone.summary.rmse_avg);
  CHECK(pooled.summary.ll_avg == alone.summary.ll_avg);
  CHECK(pooled.dataset_name == alone.dataset_name);
}

}  // namespace

TEST_CASE("runs pooled are each the run alone, bitwise, on 1, 2 and 3 threads") {
  const std::vector<RunConfig> configs{
      config_from(R"({"trials": 3, "days": 2, "sleep": {"max_cycles": 2}})"),
      config_from(R"({"trials": 1, "method": "em", "em": {"experts": 6, "iterations": 5}})"),
      config_from(R"({"trials": 4, "method": "online", "epochs": 2, "seed": 99})"),
      config_from(R"({"trials": 2, "dataset": "nelson", "days": 2})")};
  std::vector<RunResult> alone;
  for (const RunConfig& c : configs) alone.push_back(run_experiment(c, {}));
  for (const int threads : {1, 2, 3}) {
    CAPTURE(threads);
    std::vector<RunJob> jobs;
    FinishedCount finished;
    for (const RunConfig& c : configs) jobs.push_back({c, {}});
    for (RunJob& job : jobs) job.options.listener = &finished;
    const std::vector<RunResult> pooled = run_experiments(jobs, threads);
    REQUIRE(pooled.size() == configs.size());
    CHECK(finished.count == 3 + 1 + 4 + 2);
    for (std::size_t i = 0; i < configs.size(); ++i) {
      CAPTURE(i);
      check_same_run(pooled[i], alone[i]);
      CHECK(pooled[i].summary.seconds > 0.0);
    }
  }
}

TEST_CASE("a pool of runs throws the first run's error, after every other run's trials ran") {
  FinishedCount finished;
  std::vector<RunJob> jobs{{config_from(R"({"trials": 2})"), {}},
                           {config_from(R"({"trials": 1, "dataset": "nelson", "days": 200})"), {}},
                           {config_from(R"({"trials": 1, "dataset": "nelson", "split_column": 2})"), {}}};
  for (RunJob& job : jobs) job.options.listener = &finished;
  try {
    run_experiments(jobs, 2);
    FAIL("expected a ConfigError");
  } catch (const ConfigError& e) {
    CHECK(e.field() == "days");  // run 1's, not run 2's split_column
  }
  CHECK(finished.count == 2);
}

TEST_CASE("an empty pool gives no runs") { CHECK(run_experiments({}, 2).empty()); }
