// The continual-learning figures (experiment/continual_metrics.hpp) against a retention matrix and
// predictions worked out by hand, and their path into trials.csv, summary.csv and the summary's JSON.
#include <doctest/doctest.h>

#include <cmath>

#include "experiment/continual_metrics.hpp"
#include "experiment/outputs.hpp"
#include "experiment/summary_fields.hpp"

using namespace wsmoe;

namespace {

/// R[t][i] of a 3-day trial, given row by row (after day t: the regions 1..t).
std::vector<RetentionRow> three_day_retention() {
  // t\i    1     2     3
  //  1   0.10
  //  2   0.30  0.20
  //  3   0.40  0.25  0.50
  return {{0, 1, 1, 0.10}, {0, 2, 1, 0.30}, {0, 2, 2, 0.20},
          {0, 3, 1, 0.40}, {0, 3, 2, 0.25}, {0, 3, 3, 0.50}};
}

}  // namespace

TEST_CASE("learning, bwt and bwt_rel of a hand-computed retention matrix") {
  const ContinualFigures f = forgetting_figures(three_day_retention());
  // learning = (0.10 + 0.20 + 0.50) / 3; bwt = ((0.40 − 0.10) + (0.25 − 0.20)) / 2;
  // bwt_rel = (0.30 / 0.10 + 0.05 / 0.20) / 2 = (3 + 0.25) / 2.
  REQUIRE(f.learning);
  REQUIRE(f.bwt);
  REQUIRE(f.bwt_rel);
  CHECK(*f.learning == doctest::Approx(0.8 / 3).epsilon(1e-12));
  CHECK(*f.bwt == doctest::Approx(0.175).epsilon(1e-12));
  CHECK(*f.bwt_rel == doctest::Approx(1.625).epsilon(1e-12));

  // The rows' order does not matter.
  std::vector<RetentionRow> reversed = three_day_retention();
  std::reverse(reversed.begin(), reversed.end());
  CHECK(*forgetting_figures(reversed).bwt == doctest::Approx(0.175).epsilon(1e-12));
}

TEST_CASE("a day that improved gives a negative bwt; missing entries leave their terms out") {
  // Day 1 got better after day 2 (0.4 → 0.1); day 2's own entry is missing (no test points in its region).
  const ContinualFigures f = forgetting_figures({{0, 1, 1, 0.4}, {0, 2, 1, 0.1}, {0, 3, 1, 0.2}, {0, 3, 3, 0.3}});
  CHECK(*f.bwt == doctest::Approx(-0.2).epsilon(1e-12));
  CHECK(*f.bwt_rel == doctest::Approx(-0.5).epsilon(1e-12));
  CHECK(*f.learning == doctest::Approx(0.35).epsilon(1e-12));
}

TEST_CASE("one day: learning is its RMSE, bwt and bwt_rel are undefined") {
  const ContinualFigures f = forgetting_figures({{0, 1, 1, 0.3}});
  CHECK(*f.learning == doctest::Approx(0.3));
  CHECK_FALSE(f.bwt);
  CHECK_FALSE(f.bwt_rel);
  const ContinualFigures none = forgetting_figures({});
  CHECK_FALSE(none.learning);
  CHECK_FALSE(none.bwt);
}

TEST_CASE("the normalised MSE divides each output's MSE by its test targets' population variance") {
  Matrix targets(4, 2);
  targets << 0, 10,  //
      1, 10,         //
      2, 10,         //
      3, 10;         // output 1 does not vary
  Matrix predictions = targets;
  predictions.col(0) << 0.5, 1.0, 2.0, 2.5;  // squared errors 0.25, 0, 0, 0.25: MSE 0.125
  const Vector nmse = normalised_mse(predictions, targets);
  CHECK(nmse(0) == doctest::Approx(0.125 / 1.25).epsilon(1e-12));  // Var{0, 1, 2, 3} = 1.25
  CHECK(std::isnan(nmse(1)));

  const ContinualFigures f = continual_figures({}, predictions, targets);
  CHECK(*f.nmse == doctest::Approx(0.1).epsilon(1e-12));  // the one defined output
  CHECK(*f.nmse_max == doctest::Approx(0.1).epsilon(1e-12));

  predictions.col(1).setConstant(12.0);
  targets.col(1) << 9, 11, 9, 11;  // variance 1, MSE (9 + 1 + 9 + 1) / 4 = 5
  const ContinualFigures two = continual_figures({}, predictions, targets);
  CHECK(*two.nmse == doctest::Approx((0.1 + 5.0) / 2).epsilon(1e-12));
  CHECK(*two.nmse_max == doctest::Approx(5.0).epsilon(1e-12));
}

TEST_CASE("the figures reach trials.csv, summary.csv and JSON; undefined ones are empty cells and null") {
  RunResult run;
  run.output_names = {"y"};
  TrialResult trial;
  trial.continual = forgetting_figures({{0, 1, 1, 0.3}});
  trial.continual.nmse = 0.5;
  run.trials = {trial};
  run.summary.learning_avg = 0.3;

  const std::vector<std::string>& columns = trial_columns();
  const std::vector<std::string> cells = trial_cells(trial);
  const auto cell = [&](const std::string& name) {
    return cells.at(static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin()));
  };
  CHECK(cell("bwt").empty());
  CHECK(cell("learning") == "0.3");
  CHECK(cell("nmse") == "0.5");
  CHECK(trial_to_json(trial).at("bwt").is_null());

  const nlohmann::json summary = summary_to_json(run.summary);
  CHECK(summary.at("bwt_avg").is_null());
  CHECK(summary.at("learning_avg") == 0.3);
  // A summary stored before these fields existed reads them as undefined.
  nlohmann::json older = summary;
  for (const char* name : {"bwt_avg", "bwt_rel_avg", "learning_avg", "nmse_avg", "nmse_max_avg"}) older.erase(name);
  const Summary read = summary_from_json(older);
  CHECK_FALSE(read.learning_avg);
  CHECK(summary_from_json(summary).learning_avg == std::optional<double>(0.3));
  CHECK(std::isnan(summary_number(read, *find_summary_field("bwt_avg"))));
}
