// Issue 14's configuration: a tuned online set-up on arm2, five days in order along q1. With the thesis'
// data-measured expert KL the night turned experts' lines in their own regions and ended several times
// worse than online learning alone (under the thesis' validation, which kept those nights); the default
// profile (expert_kl: gate, per_point_rmse validation on a holdout) must end no worse than 1.25 ×
// online-only and never far above the outputs' spread.
#include <doctest/doctest.h>

#include <cmath>

#include "experiment/config_json.hpp"
#include "experiment/runner.hpp"

using namespace wsmoe;
using nlohmann::json;

namespace {

RunResult run(const std::string& method, const std::string& expert_kl, const json& validation = json::object()) {
  json config = {
      {"dataset", "arm2"},    {"method", method},         {"trials", 3},
      {"days", 5},            {"split", "contiguous"},    {"split_column", 0},
      {"standardize", true},  {"optimization", {{"expert_kl", expert_kl}}},
      {"online",
       {{"split_test", "mahalanobis"}, {"splitting_threshold", 0.0123}, {"gate_variance", 0.19},
        {"expert_variance", 0.003}, {"forgetting_factor", 1}, {"p_init", 520}, {"gate_adaptation", "fixed"}}}};
  if (!validation.empty()) config["validation"] = validation;
  return run_experiment(parse_config(config, ConfigSource::rest), {});
}

/// The population std of the test outputs, pooled over outputs: sqrt(mean_m Var(y_m)).
double output_spread(const RunResult& result) {
  const Matrix& y = result.trials.front().test.targets;
  const Matrix centred = y.rowwise() - y.colwise().mean();
  return std::sqrt(centred.squaredNorm() / static_cast<double>(y.size()));
}

}  // namespace

TEST_CASE("arm2 in five days along q1: the bounded night ends no worse than 1.25 × online-only") {
  const RunResult online = run("online", "gate");
  const RunResult gate = run("wake_sleep", "gate");
  // The thesis' bound under the thesis' validation (relative, on the test set), as issue 14 met it.
  const RunResult data = run("wake_sleep", "data", {{"rule", "relative"}, {"data", "test"}});
  const double spread = output_spread(online);
  for (std::size_t t = 0; t < online.trials.size(); ++t) {
    CAPTURE(t);
    const double base = online.trials[t].evaluation.rmse;
    MESSAGE("trial ", t, ": online ", base, ", wake_sleep gate ", gate.trials[t].evaluation.rmse, ", data ",
            data.trials[t].evaluation.rmse, " (test outputs' std ", spread, ")");
    CHECK(gate.trials[t].evaluation.rmse <= 1.25 * base);
    CHECK(gate.trials[t].evaluation.rmse <= 3.0 * spread);
  }
  CHECK(data.summary.rmse_avg > 1.25 * online.summary.rmse_avg);  // the thesis' bound: the defect this fixes
}
