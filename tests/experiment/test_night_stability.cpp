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

RunResult run(const std::string& method, const std::string& expert_kl) {
  json config = {
      {"dataset", "arm2"},    {"method", method},         {"trials", 3},
      {"days", 5},            {"split", "contiguous"},    {"split_column", 0},
      {"standardize", true},  {"optimization", {{"expert_kl", expert_kl}}},
      {"online",
       {{"split_test", "mahalanobis"}, {"splitting_threshold", 0.0123}, {"gate_variance", 0.19},
        {"expert_variance", 0.003}, {"forgetting_factor", 1}, {"p_init", 520}, {"window", 25},
        {"gate_adaptation", "fixed"}}}};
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
  // With the thesis' bound under the thesis' validation this set-up ended several times worse than online
  // while the statistics came from all days; from the first day only (issue 16) it no longer shows that
  // (avg 0.146 against online 0.142), and core_trust_region pins the defect itself.
  const double spread = output_spread(online);
  for (std::size_t t = 0; t < online.trials.size(); ++t) {
    CAPTURE(t);
    const double base = online.trials[t].evaluation.rmse;
    MESSAGE("trial ", t, ": online ", base, ", wake_sleep gate ", gate.trials[t].evaluation.rmse,
            " (test outputs' std ", spread, ")");
    CHECK(gate.trials[t].evaluation.rmse <= 1.25 * base);
    CHECK(gate.trials[t].evaluation.rmse <= 3.0 * spread);
  }
}
