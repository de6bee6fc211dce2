// curves.csv's appended validation columns (experiment/curve_fields.hpp): their names after the existing
// columns, the figures the rule compared on validate rows, empty cells on every other row.
#include <doctest/doctest.h>

#include <sstream>
#include <string>
#include <vector>

#include "experiment/config_json.hpp"
#include "experiment/curve_fields.hpp"
#include "experiment/number_text.hpp"
#include "experiment/outputs.hpp"
#include "experiment/runner.hpp"

using namespace wsmoe;

namespace {

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> cells;
  std::stringstream stream(line);
  std::string cell;
  while (std::getline(stream, cell, separator)) cells.push_back(cell);
  if (!line.empty() && line.back() == separator) cells.emplace_back();
  return cells;
}

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  for (const std::string& line : split(text, '\n'))
    if (!line.empty()) rows.push_back(split(line, ','));
  return rows;
}

RunResult run(const nlohmann::json& document) {
  RunConfig config = parse_config(document, ConfigSource::cli);
  return run_experiment(config, RunOptions{});
}

nlohmann::json small_run(const char* rule, const char* data) {
  return {{"profile", "thesis"},  {"trials", 2}, {"days", 2}, {"optimization", {{"iterations", 4}}},
          {"pruning", {{"threshold", 0.03}}},
          {"validation", {{"rule", rule}, {"data", data}}}};
}

}  // namespace

TEST_CASE("curves.csv appends the validation columns after its existing ones") {
  CHECK(validation_columns() == std::vector<std::string>{"val_points", "val_mean_ll_before", "val_mean_ll_after",
                                                         "val_rmse_before", "val_rmse_after", "reason"});
  const RunResult result = run(small_run("relative", "test"));
  const auto rows = csv_rows(curves_csv(result));
  REQUIRE(!rows.empty());
  std::vector<std::string> header{"trial", "step", "day", "phase", "iteration", "model_size", "ll", "rmse", "accepted"};
  header.insert(header.end(), validation_columns().begin(), validation_columns().end());
  CHECK(rows.front() == header);
}

TEST_CASE("a validate row has the figures its rule compared; every other row empty cells") {
  for (const auto& rule_and_data : {std::pair{"relative", "test"}, std::pair{"per_point_rmse", "holdout"}}) {
    const char* const rule = rule_and_data.first;  // not a structured binding: CAPTURE captures it in a lambda
    const char* const data = rule_and_data.second;
    CAPTURE(rule);
    const RunResult result = run(small_run(rule, data));
    const auto rows = csv_rows(curves_csv(result));
    std::size_t r = 1;
    int validate_rows = 0;
    for (const TrialResult& trial : result.trials)
      for (const CurveRow& curve : trial.curves) {
        REQUIRE(r < rows.size());
        const std::vector<std::string>& row = rows[r++];
        REQUIRE(row.size() == 15u);
        const CurvePoint& p = curve.point;
        if (p.phase != Phase::validate) {
          for (std::size_t c = 9; c < 15; ++c) CHECK(row[c].empty());
          CHECK_FALSE(p.validation.has_value());
          continue;
        }
        ++validate_rows;
        REQUIRE(p.validation.has_value());
        const ValidationCheck& check = *p.validation;
        // test: the test set's 200 points; holdout: round(0.1 · 280) of each day's 280
        CHECK(check.points == (std::string(data) == "test" ? 200 : 28));
        CHECK(row[9] == std::to_string(check.points));
        CHECK(row[10] == format_number(check.ll_before / static_cast<double>(check.points)));
        CHECK(row[11] == format_number(check.ll_after / static_cast<double>(check.points)));
        CHECK(row[12] == format_number(check.rmse_before));
        CHECK(row[13] == format_number(check.rmse_after));
        CHECK(row[14] == to_string(check.reason));
        CHECK((check.reason == ValidationReason::accepted) == (p.accepted == 1));
        CHECK(judge_cycle({check.ll_before, check.rmse_before, 0.0}, {check.ll_after, check.rmse_after, 0.0},
                          check.points, result.config.validation)
                  .reason == check.reason);  // the figures give the verdict again
        if (std::string(rule) == "relative")
          CHECK((check.reason == ValidationReason::accepted || check.reason == ValidationReason::ll));
      }
    CHECK(r == rows.size());
    CHECK(validate_rows >= 4);  // a night per day and trial at least
  }
}
