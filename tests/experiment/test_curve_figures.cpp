// The curves' figures (experiment/runner.cpp): every curve point's test log likelihood and RMSE are
// bitwise those of a fresh evaluation of the model it reports, although the runner keeps the test set's
// row figures between points (core/row_figures_cache.hpp) and a settled night stops iterating.
#include <doctest/doctest.h>

#include <optional>

#include "core/linalg.hpp"
#include "experiment/config_json.hpp"
#include "experiment/dataset.hpp"
#include "experiment/runner.hpp"
#include "experiment/standardize.hpp"

using namespace wsmoe;

namespace {

/// Evaluates the model of every curve point afresh and counts the points whose figures differ.
class FreshEvaluation final : public RunListener {
 public:
  explicit FreshEvaluation(Data test) : test_(std::move(test)) {}

  void on_trial_prepared(int, const std::optional<Standardizer>& standardizer, const OnlineOptions&) override {
    standardizer_ = standardizer;
  }

  void on_curve(const CurveRow& row, const Model& model) override {
    const Evaluation fresh = evaluate_original(model, standardizer_ ? &*standardizer_ : nullptr, test_);
    ++points;
    if (!same_bits(fresh.log_likelihood, row.point.ll) || !same_bits(fresh.rmse, row.point.rmse)) ++differing;
    if (previous_ll && same_bits(*previous_ll, row.point.ll)) ++repeated;
    previous_ll = row.point.ll;
  }

  int points = 0, differing = 0;
  int repeated = 0;  ///< points whose log likelihood is bitwise the one before (a settled night)

 private:
  Data test_;
  std::optional<Standardizer> standardizer_;
  std::optional<double> previous_ll;
};

/// One trial of `config` on one thread, its curve points checked against fresh evaluations.
FreshEvaluation checked_run(const char* config_text) {
  const RunConfig config = parse_config(nlohmann::json::parse(config_text), ConfigSource::cli);
  FreshEvaluation listener(load_trial_data(config.dataset, config.seed, {}).test);
  RunOptions options;
  options.listener = &listener;
  run_experiment(config, options);
  return listener;
}

}  // namespace

TEST_CASE("every curve point of a night at K ≈ N is a fresh evaluation of its model") {
  // The thesis' night on the sine with narrow gates: an expert for nearly every point, few of them moved
  // by each EM iteration, the trust regions used up within a cycle.
  const FreshEvaluation run = checked_run(
      R"({"profile": "thesis", "days": 4, "trials": 1, "threads": 1, "online": {"gate_variance": 1e-5}})");
  MESSAGE(run.points, " curve points, ", run.repeated, " repeating the one before");
  CHECK(run.points > 100);
  CHECK(run.repeated > 0);
  CHECK(run.differing == 0);
}

TEST_CASE("every curve point of a standardized run is a fresh evaluation of its model") {
  // The default profile learns in z-scores: the log likelihood carries the Jacobian, the predictions are
  // mapped back.
  const FreshEvaluation run =
      checked_run(R"({"dataset": "cross", "days": 3, "trials": 1, "threads": 1, "optimization": {"iterations": 10}})");
  CHECK(run.points > 20);
  CHECK(run.differing == 0);
}
