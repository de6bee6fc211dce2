// The summary and trial field tables, the CSV writer (RFC 4180 quoting) and the one rule for numbers that
// are not finite ("nan", "inf", "-inf": as CSV text, as JSON strings).
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <set>

#include "experiment/csv_writer.hpp"
#include "experiment/number_text.hpp"
#include "experiment/outputs.hpp"
#include "experiment/summary_fields.hpp"
#include "experiment/sweep.hpp"

using namespace wsmoe;
using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

/// A summary with a value of its own in every field, and non-finite figures.
Summary sample_summary() {
  Summary s;
  s.dataset = "sine";
  s.test_set = "holdout";
  s.method = "wake_sleep";
  s.days = 4;
  s.bounds = false;
  s.splitting_threshold = 1e-60;
  s.trials = 3;
  s.model_size_avg = 21.5;
  s.ll_best = 40.25, s.ll_avg = -kInf, s.ll_std = 0.5;
  s.rmse_best = 0.0625, s.rmse_avg = 0.1 + 0.2, s.rmse_std = kInf;
  s.mse_best = 0.00390625, s.mse_avg = 0.125, s.mse_std = kNan;
  s.seconds = 1.5;
  return s;
}

}  // namespace

TEST_CASE("the columns of summary.csv and trials.csv, in the documented order") {
  CHECK(summary_columns() == std::vector<std::string>{"dataset", "method", "days", "bounds", "splitting_threshold",
                                                      "trials", "model_size_avg", "ll_best", "ll_avg", "ll_std",
                                                      "rmse_best", "rmse_avg", "rmse_std", "mse_best", "mse_avg",
                                                      "mse_std", "seconds", "bwt_avg", "bwt_rel_avg", "learning_avg",
                                                      "nmse_avg", "nmse_max_avg", "test_set"});
  CHECK(trial_columns() == std::vector<std::string>{"trial", "seed", "model_size", "ll", "rmse", "mse", "seconds", "bwt",
                                                    "bwt_rel", "learning", "nmse", "nmse_max", "gate_variance",
                                                    "expert_variance", "p_init", "window"});
}

TEST_CASE("the summary table is consistent: metrics are numbers with a place, columns have headings") {
  std::set<std::string_view> names;
  std::set<int> orders, positions;
  for (const SummaryField& f : summary_fields()) {
    CAPTURE(f.name);
    CHECK(names.insert(f.name).second);
    CHECK_FALSE(f.label.empty());
    CHECK_FALSE(f.title.empty());
    const bool metric = f.better != Better::none;
    if (metric)
      CHECK((std::holds_alternative<double Summary::*>(f.member) ||
             std::holds_alternative<std::optional<double> Summary::*>(f.member)));
    CHECK(metric == (f.metric_order > 0));
    if (metric) CHECK(orders.insert(f.metric_order).second);
    CHECK(f.column.heading.empty() == (f.column.position == 0));
    if (f.column.position > 0) CHECK(positions.insert(f.column.position).second);
    if (f.headline) CHECK(metric);
  }
  // The places run 1, 2, … without gaps.
  CHECK(*orders.rbegin() == static_cast<int>(orders.size()));
  CHECK(*positions.rbegin() == static_cast<int>(positions.size()));
  // The metrics in menu order; rmse_avg, the default rank, first.
  const auto metrics = metric_fields();
  REQUIRE(metrics.size() == 16);
  CHECK(metrics.front()->name == RankMetric{}.name);
  CHECK(find_summary_field("ll_avg")->better == Better::higher);
  CHECK(find_summary_field("rmse_std")->better == Better::lower);
  CHECK(find_summary_field("nothing") == nullptr);
}

TEST_CASE("a summary's cells: text as it is, booleans 1/0, numbers as format_number, non-finite as nan/inf/-inf") {
  CHECK(summary_cells(sample_summary()) ==
        std::vector<std::string>{"sine", "wake_sleep", "4", "0", "1e-60", "3", "21.5", "40.25", "-inf", "0.5",
                                 "0.0625", "0.30000000000000004", "inf", "0.00390625", "0.125", "nan", "1.5",
                                 "", "", "", "", "",  // the continual-learning figures: undefined, empty
                                 "holdout"});
  TrialResult trial;
  trial.trial = 2;
  trial.seed = 18446744073709551615ULL;
  trial.model_size = 7;
  trial.evaluation = {-kInf, 0.25, 0.0625};
  trial.seconds = 0.5;
  trial.online.gate_variance = 0.375;
  trial.online.expert_variance = 1.5;
  trial.online.p_init = 2.0 / 3.0;
  trial.online.window = 2000;
  CHECK(trial_cells(trial) == std::vector<std::string>{"2", "18446744073709551615", "7", "-inf", "0.25", "0.0625", "0.5",
                                                       "", "", "", "", "", "0.375", "1.5", "0.6666666666666666", "2000"});
  CHECK(trial_to_json(trial) == json::parse(R"({"trial": 2, "seed": 18446744073709551615, "model_size": 7,
                                                "ll": "-inf", "rmse": 0.25, "mse": 0.0625, "seconds": 0.5,
                                                "bwt": null, "bwt_rel": null, "learning": null, "nmse": null,
                                                "nmse_max": null, "gate_variance": 0.375, "expert_variance": 1.5,
                                                "p_init": 0.6666666666666666, "window": 2000})"));
}

TEST_CASE("a summary as JSON: every field, non-finite numbers as strings, read back exactly") {
  const Summary s = sample_summary();
  const json document = summary_to_json(s);
  CHECK(document.size() == summary_fields().size());
  CHECK(document.at("bounds") == false);
  CHECK(document.at("days") == 4);
  CHECK(document.at("ll_avg") == "-inf");
  CHECK(document.at("rmse_std") == "inf");
  CHECK(document.at("mse_std") == "nan");
  CHECK(document.at("splitting_threshold") == 1e-60);
  const Summary back = summary_from_json(json::parse(document.dump()));
  CHECK(summary_cells(back) == summary_cells(s));
  CHECK(back.rmse_avg == s.rmse_avg);  // bit for bit
  json broken = document;
  broken["rmse_avg"] = "fast";
  CHECK_THROWS_AS(summary_from_json(broken), std::invalid_argument);
  broken.erase("rmse_avg");
  CHECK_THROWS_AS(summary_from_json(broken), json::exception);
}

TEST_CASE("numbers in JSON: finite ones as numbers, the others as format_number's text") {
  CHECK(number_to_json(0.1).dump() == "0.1");
  CHECK(number_to_json(kNan) == "nan");
  CHECK(number_to_json(kInf) == "inf");
  CHECK(number_to_json(-kInf) == "-inf");
  CHECK(std::isnan(number_from_json("nan")));
  CHECK(number_from_json("-inf") == -kInf);
  CHECK(number_from_json(json(3)) == 3.0);
  CHECK(number_from_json(json(1e-300)) == 1e-300);
  CHECK_THROWS_AS(number_from_json("Infinity"), std::invalid_argument);
  CHECK_THROWS_AS(number_from_json(nullptr), std::invalid_argument);
}

TEST_CASE("CSV fields are quoted as RFC 4180 says, only when they must be") {
  CHECK(csv_field("plain") == "plain");
  CHECK(csv_field("") == "");
  CHECK(csv_field(" spaced ") == " spaced ");
  CHECK(csv_field("a,b") == "\"a,b\"");
  CHECK(csv_field("say \"hi\"") == "\"say \"\"hi\"\"\"");
  CHECK(csv_field("\"") == "\"\"\"\"");
  CHECK(csv_field("line\nbreak") == "\"line\nbreak\"");
  CHECK(csv_field("carriage\rreturn") == "\"carriage\rreturn\"");
}

TEST_CASE("CsvWriter: a header, rows ended by LF, numbers as format_number") {
  CsvWriter csv({"name", "x, y", "n"});
  csv.cell("a\"b").cell(0.1 + 0.2).cell(7).end_row();
  csv.cell("").cell(-kInf).cell(std::uint64_t{18446744073709551615ULL}).end_row();
  csv.cells({"p", "q", "r"}).end_row();
  CHECK(csv.text() == "name,\"x, y\",n\n\"a\"\"b\",0.30000000000000004,7\n,-inf,18446744073709551615\np,q,r\n");
}

TEST_CASE("summary.csv quotes a dataset name that holds a comma or a quote, as sweep.csv does") {
  Summary s = sample_summary();
  s.dataset = "data, \"v2\".csv";
  const std::string csv = summary_csv({s});
  CHECK(csv.substr(csv.find('\n') + 1).starts_with("\"data, \"\"v2\"\".csv\",wake_sleep,4,0,"));
}

TEST_CASE("GET /api/summary/fields' list: every field in column order, with its dashboard metadata") {
  const json list = summary_fields_json();
  REQUIRE(list.size() == summary_fields().size());
  for (std::size_t i = 0; i < list.size(); ++i) CHECK(list[i].at("name") == summary_columns()[i]);
  CHECK(list[0] == json::parse(R"({"name": "dataset", "type": "text", "better": null, "label": "dataset",
      "title": "The dataset the run learned", "column": null, "heading": null, "group": null, "digits": 4,
      "metric_order": null, "headline": false, "published": null, "published_title": null})"));
  const json& rmse_avg = list[11];
  CHECK(rmse_avg.at("type") == "number");
  CHECK(rmse_avg.at("better") == "lower");
  CHECK(rmse_avg.at("column") == 5);
  CHECK(rmse_avg.at("heading") == "avg");
  CHECK(rmse_avg.at("group") == "RMSE");
  CHECK(rmse_avg.at("metric_order") == 1);
  CHECK(rmse_avg.at("published") == "rmse_avg");
  CHECK(list[2].at("type") == "integer");
  CHECK(list[3].at("type") == "boolean");
  CHECK(list[6].at("digits") == 3);
}
