// Days given by the data (issue 13 item 1): dataset.day_column, split: column, days left to the data,
// per-day test_fraction, retention per day, the day numbering after an init_model, and the bad input.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "experiment/config_json.hpp"
#include "experiment/outputs.hpp"
#include "experiment/runner.hpp"
#include "experiment/splits.hpp"

using namespace wsmoe;
using nlohmann::json;

namespace {

/// The day of row i of day_csv: 20, 10, 30, 20, 10, 30, … (not sorted, so that file order shows).
double day_of_row(int i) { return std::vector<double>{20.0, 10.0, 30.0}[static_cast<std::size_t>(i % 3)]; }

/// x, day, y = 2x + 1 + day/100 on `rows` rows: the day column in the middle of the inputs.
std::string day_csv(int rows) {
  std::string csv = "x,day,y\n";
  for (int i = 0; i < rows; ++i) {
    const double x = i / 10.0;
    csv += format_number(x) + "," + format_number(day_of_row(i)) + "," + format_number(2 * x + 1 + day_of_row(i) / 100) +
           "\n";
  }
  return csv;
}

DatasetLookup uploads(std::map<std::string, std::string> files) {
  return [files = std::move(files)](const std::string& name) -> std::optional<std::string> {
    const auto it = files.find(name);
    if (it == files.end()) return std::nullopt;
    return it->second;
  };
}

DatasetSpec with_days(const std::string& name, const std::string& day_column = "day") {
  DatasetSpec spec;
  spec.name = name;
  spec.day_column = day_column;
  return spec;
}

/// The CsvError that loading `spec` raises.
CsvError csv_error(const DatasetSpec& spec, const DatasetLookup& lookup) {
  try {
    (void)load_trial_data(spec, 1, lookup);
  } catch (const CsvError& e) {
    return e;
  }
  FAIL("no CsvError");
  return CsvError("", 0, 0, "");
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

RunConfig config_of(const json& document, ConfigSource source = ConfigSource::cli) {
  return parse_config(document, source);
}

/// A wake-sleep run of 2 trials on the upload "days" (day_csv(60)) split by its day column.
RunConfig column_run(json extra = json::object()) {
  json document = {{"dataset", {{"name", "days"}, {"day_column", "day"}}}, {"split", "column"}, {"trials", 2},
                   {"threads", 1}, {"online", {{"gate_variance", 0.5}}}};
  document.update(extra);
  return config_of(document);
}

RunOptions options_with(const DatasetLookup& lookup) {
  RunOptions options;
  options.lookup = lookup;
  return options;
}

}  // namespace

TEST_CASE("split: column without days leaves them to the data; days: 1 is days: 1") {
  const RunConfig open = config_of({{"split", "column"}});
  CHECK(!open.days);
  CHECK(config_to_json(open).at("days").is_null());
  CHECK(!config_of(config_to_json(open)).days);  // the written config reads back the same
  CHECK(!config_of({{"split", "column"}, {"days", nullptr}}).days);
  CHECK(config_of({{"split", "column"}, {"days", 1}}).days == 1);
  CHECK(config_of({{"split", "column"}, {"days", 4}}).days == 4);
  // Every other split keeps its default of 1 day.
  CHECK(config_of(json::object()).days == 1);
  CHECK(config_of({{"split", "random"}}).days == 1);
  CHECK_THROWS_AS(config_of({{"split", "contiguous"}, {"days", nullptr}}), ConfigError);  // only column leaves days open
  CHECK(effective_days(open) == 0);
  CHECK(effective_days(config_of({{"split", "column"}, {"method", "em"}})) == 1);
}

TEST_CASE("dataset.day_column is read and written with the dataset; without it the dataset keeps its form") {
  const RunConfig config = config_of({{"dataset", {{"name", "nelson"}, {"day_column", "temperature_c"}}}});
  CHECK(config.dataset.day_column == "temperature_c");
  const json written = config_to_json(config).at("dataset");
  CHECK(written == json{{"name", "nelson"}, {"outputs", 1}, {"day_column", "temperature_c"}});
  CHECK(config_of({{"dataset", written}}).dataset.day_column == "temperature_c");
  CHECK(config_to_json(config_of({{"dataset", "nelson"}})).at("dataset") == "nelson");
  CHECK(!config_to_json(config_of(json::object())).at("dataset").is_object());
  CHECK(find_config_key("dataset.day_column") != nullptr);
  CHECK(find_config_key("split")->values == std::vector<std::string>{"contiguous", "random", "column"});
}

TEST_CASE("the day column is taken out of the inputs of the training and test data") {
  const auto lookup = uploads({{"days", day_csv(30)}, {"days-test", "day,x,y\n30,5,11.3\n10,6,13.1\n"}});
  const TrialData data = load_trial_data(with_days("days"), 1, lookup);
  CHECK(data.day_column == "day");
  CHECK(data.input_names == std::vector<std::string>{"x"});
  CHECK(data.output_names == std::vector<std::string>{"y"});
  REQUIRE(data.train.input_dim() == 1);
  REQUIRE(data.train_days.size() == 30);
  for (int i = 0; i < 30; ++i) {
    CHECK(data.train_days[static_cast<std::size_t>(i)] == day_of_row(i));
    CHECK(data.train.inputs(i, 0) == doctest::Approx(i / 10.0).epsilon(1e-15));
  }
  CHECK(data.test_days == data.train_days);  // tested on the training rows

  // A test set is matched by the column's name, wherever it stands.
  DatasetSpec spec = with_days("days");
  spec.test_name = "days-test";
  const TrialData tested = load_trial_data(spec, 1, lookup);
  CHECK(tested.test_days == std::vector<double>{30.0, 10.0});
  CHECK(tested.test.inputs(1, 0) == 6.0);
  CHECK(tested.test.targets(1, 0) == 13.1);

  // Without a day column nothing changes.
  const TrialData plain = load_trial_data(with_days("days", ""), 1, lookup);
  CHECK(plain.day_column.empty());
  CHECK(plain.input_names == std::vector<std::string>{"x", "day"});
  CHECK(plain.train_days.empty());
  CHECK(plain.test_days.empty());
}

TEST_CASE("a built-in CSV takes a day column from the config: nelson by temperature") {
  const TrialData data = load_trial_data(with_days("nelson", "temperature_c"), 1, {});
  CHECK(data.input_names == std::vector<std::string>{"time_weeks"});
  CHECK(distinct_days(data.train_days) == std::vector<double>{180.0, 225.0, 250.0, 275.0});
}

TEST_CASE("test_fraction with a day column is drawn per day: every day has test rows and training rows") {
  const auto lookup = uploads({{"days", day_csv(61)}});  // days of 21, 20 and 20 rows
  DatasetSpec spec = with_days("days");
  spec.test_fraction = 0.25;
  const TrialData data = load_trial_data(spec, 7, lookup);
  std::map<double, int> train_rows, test_rows;
  for (const double day : data.train_days) ++train_rows[day];
  for (const double day : data.test_days) ++test_rows[day];
  CHECK(test_rows == std::map<double, int>{{10.0, 5}, {20.0, 5}, {30.0, 5}});  // round(0.25·20), round(0.25·21)
  CHECK(train_rows == std::map<double, int>{{10.0, 15}, {20.0, 16}, {30.0, 15}});
  // Each part keeps the file order, and each row's day stays with it (x = i/10 names the row).
  for (const auto* part : {&data.train, &data.test}) {
    const std::vector<double>& days = part == &data.train ? data.train_days : data.test_days;
    for (Eigen::Index n = 0; n < part->size(); ++n) {
      const int row = static_cast<int>(std::lround(part->inputs(n, 0) * 10));
      CHECK(days[static_cast<std::size_t>(n)] == day_of_row(row));
      if (n > 0) CHECK(part->inputs(n, 0) > part->inputs(n - 1, 0));
    }
  }
  CHECK(load_trial_data(spec, 7, lookup).test.inputs == data.test.inputs);  // from the seed
  CHECK(load_trial_data(spec, 8, lookup).test.inputs != data.test.inputs);
}

TEST_CASE("split: column makes one day per value, ascending, each day's rows in file order") {
  const auto lookup = uploads({{"days", day_csv(30)}});
  const TrialData data = load_trial_data(with_days("days"), 1, lookup);
  const DaySplit split = split_days(data.train, 3, SplitMode::column, 0, 1, data.train_days);
  CHECK(split.values == std::vector<double>{10.0, 20.0, 30.0});
  REQUIRE(split.days.size() == 3);
  for (std::size_t d = 0; d < 3; ++d) {
    REQUIRE(split.days[d].size() == 10);
    for (Eigen::Index n = 0; n < 10; ++n) {
      const int row = static_cast<int>(std::lround(split.days[d].inputs(n, 0) * 10));
      CHECK(day_of_row(row) == split.values[d]);
      if (n > 0) CHECK(split.days[d].inputs(n, 0) > split.days[d].inputs(n - 1, 0));
    }
    CHECK(split.ranges[d].first == split.days[d].inputs.col(0).minCoeff());
  }
  CHECK_THROWS_AS(split_days(data.train, 2, SplitMode::column, 0, 1, data.train_days), std::invalid_argument);
  CHECK_THROWS_AS(split_days(data.train, 3, SplitMode::column, 0, 1, {}), std::invalid_argument);
}

TEST_CASE("a run by the day column: its days, config.json and retention on each day's own test rows") {
  const auto lookup = uploads({{"days", day_csv(60)}});
  const RunResult run = run_experiment(column_run(), options_with(lookup));
  CHECK(run.config.days == 3);
  CHECK(run.summary.days == 3);
  CHECK(json::parse(run_file(run, "config.json")).at("config").at("days") == 3);
  CHECK(run.input_names == std::vector<std::string>{"x"});

  for (const TrialResult& trial : run.trials) {
    const TrialData data = load_trial_data(run.config.dataset, trial.seed, lookup);  // the trial's own test rows
    REQUIRE(trial.retention.size() == 1 + 2 + 3);
    std::set<int> days;
    for (const CurveRow& row : trial.curves) days.insert(row.point.day);
    CHECK(days == std::set<int>{1, 2, 3});
    // After the last day, region i's RMSE is the final model's on the test rows of the i-th day value.
    const std::vector<double> values{10.0, 20.0, 30.0};
    for (const RetentionRow& row : trial.retention) {
      CHECK(row.region_day <= row.after_day);
      if (row.after_day != 3) continue;
      std::vector<Eigen::Index> rows;
      for (Eigen::Index n = 0; n < data.test.size(); ++n)
        if (data.test_days[static_cast<std::size_t>(n)] == values[static_cast<std::size_t>(row.region_day - 1)])
          rows.push_back(n);
      const Standardizer* standardizer = trial.standardizer ? &*trial.standardizer : nullptr;
      const Matrix predictions = predict_original(trial.model, standardizer, data.test.inputs(rows, Eigen::all));
      const double rmse = std::sqrt(mean_squared_error(predictions, data.test.targets(rows, Eigen::all)));
      CHECK(row.rmse == doctest::Approx(rmse).epsilon(1e-12));
    }
  }
  // The same run with the days written out, or resolved before it starts, is the same run.
  CHECK(resolve_days(column_run(), lookup).days == 3);
  const RunResult given = run_experiment(column_run({{"days", 3}}), options_with(lookup));
  CHECK(retention_csv(given) == retention_csv(run));
  CHECK(curves_csv(given) == curves_csv(run));
}

TEST_CASE("a run from an init_model carries on the day numbering in its curves and retention") {
  const auto lookup = uploads({{"days", day_csv(60)}});
  const RunResult first = run_experiment(column_run({{"trials", 1}}), options_with(lookup));
  REQUIRE(first.trials[0].model.day() == 3);
  RunOptions options = options_with(lookup);
  options.init_model = SavedModel{first.trials[0].model, std::nullopt, std::nullopt};
  const RunResult next = run_experiment(column_run({{"trials", 1}}), options);
  CHECK(next.trials[0].model.day() == 6);
  std::set<int> curve_days;
  for (const CurveRow& row : next.trials[0].curves) curve_days.insert(row.point.day);
  CHECK(curve_days == std::set<int>{4, 5, 6});
  // Rows (after_day, region_day) for the days this run learned: 4: 4; 5: 4, 5; 6: 4, 5, 6.
  std::vector<std::pair<int, int>> cells;
  for (const RetentionRow& row : next.trials[0].retention) cells.emplace_back(row.after_day, row.region_day);
  CHECK(cells == std::vector<std::pair<int, int>>{{4, 4}, {5, 4}, {5, 5}, {6, 4}, {6, 5}, {6, 6}});

  // The same holds for the other splits (the day column still out of the inputs, as the model's are).
  const RunResult again = run_experiment(column_run({{"split", "contiguous"}, {"days", 2}, {"trials", 1}}), options);
  std::vector<std::pair<int, int>> contiguous_cells;
  for (const RetentionRow& row : again.trials[0].retention) contiguous_cells.emplace_back(row.after_day, row.region_day);
  CHECK(contiguous_cells == std::vector<std::pair<int, int>>{{4, 4}, {5, 4}, {5, 5}});
}

// ---- bad input ---------------------------------------------------------------------------------

TEST_CASE("a day column missing from the header, among the outputs, or leaving no input") {
  const auto lookup = uploads({{"days", day_csv(6)}, {"narrow", "day,y\n1,2\n"}});
  CsvError missing = csv_error(with_days("days", "episode"), lookup);
  CHECK(missing.field() == "dataset.day_column");
  CHECK(missing.source() == "upload 'days'");
  CHECK(missing.line() == 1);
  CHECK(contains(missing.message(),
                 "no column 'episode' for the day column (dataset.day_column); the header has 'x', 'day', 'y'"));

  CsvError output = csv_error(with_days("days", "y"), lookup);
  CHECK(output.field() == "dataset.day_column");
  CHECK(output.line() == 1);
  CHECK(output.column() == 3);
  CHECK(contains(output.message(), "is one of the 1 output column(s)"));

  CsvError alone = csv_error(with_days("narrow"), lookup);
  CHECK(alone.field() == "dataset.day_column");
  CHECK(contains(alone.message(), "no input column is left"));

  // A built-in CSV names its file.
  CsvError nelson = csv_error(with_days("nelson", "breakdown_kv"), {});
  CHECK(nelson.field() == "dataset.day_column");
  CHECK(nelson.source().ends_with("nelson.csv"));
}

TEST_CASE("a day that is not a number is an error on dataset.day_column at its line and column") {
  const auto lookup = uploads({{"bad", "x,day,y\n1,1,2\n2,monday,3\n"}, {"bad-x", "x,day,y\n1,1,2\nz,2,3\n"}});
  const CsvError day = csv_error(with_days("bad"), lookup);
  CHECK(day.field() == "dataset.day_column");
  CHECK(day.line() == 3);
  CHECK(day.column() == 2);
  CHECK(contains(day.message(), "'monday' is not a number (column 'day')"));
  CHECK(contains(day.message(), "the day column (dataset.day_column) must hold a number in every row"));
  // A bad cell elsewhere is still the data's.
  const CsvError other = csv_error(with_days("bad-x"), lookup);
  CHECK(other.field() == "dataset");
  CHECK(other.column() == 1);
}

TEST_CASE("a test set without the day column, or with a day no training row has") {
  const auto lookup = uploads({{"days", day_csv(30)},
                               {"no-days", "x,when,y\n1,10,3\n"},
                               {"new-day", "x,day,y\n1,10,3\n2,40,5\n"}});
  DatasetSpec spec = with_days("days");
  spec.test_name = "no-days";
  const CsvError without = csv_error(spec, lookup);
  CHECK(without.field() == "dataset.day_column");
  CHECK(without.source() == "upload 'no-days'");
  CHECK(without.line() == 1);
  CHECK(contains(without.message(), "the test data has no day column 'day'"));

  spec.test_name = "new-day";
  const CsvError unknown = csv_error(spec, lookup);
  CHECK(unknown.field() == "dataset.day_column");
  CHECK(unknown.source() == "upload 'new-day'");
  CHECK(unknown.line() == 3);
  CHECK(unknown.column() == 2);
  CHECK(contains(unknown.message(),
                 "day 40 (of the day column 'day', dataset.day_column) has test rows but no training rows"));
}

TEST_CASE("test_fraction cannot hold out a day of one row") {
  const auto lookup = uploads({{"lonely", "x,day,y\n1,1,2\n2,1,3\n3,2,4\n"}});
  DatasetSpec spec = with_days("lonely");
  spec.test_fraction = 0.5;
  const CsvError error = csv_error(spec, lookup);
  CHECK(error.field() == "dataset.day_column");
  CHECK(contains(error.message(), "day 2 (of the day column 'day', dataset.day_column) has one row"));
}

TEST_CASE("split: column needs a day column; a days it gives must be the number of day values") {
  const auto lookup = uploads({{"days", day_csv(30)}});
  const auto field_of = [&](const RunConfig& config, std::string* message = nullptr) -> std::string {
    try {
      check_data_fits(config, load_trial_data(config.dataset, config.seed, lookup));
    } catch (const ConfigError& e) {
      if (message != nullptr) *message = e.what();
      return e.field();
    }
    return "";
  };
  std::string message;
  CHECK(field_of(config_of({{"split", "column"}}), &message) == "split");
  CHECK(contains(message, "'sine' has none: set dataset.day_column"));
  CHECK(field_of(column_run({{"days", 4}}), &message) == "days");
  CHECK(contains(message, "days (4) disagrees with the day column 'day' of 'days', which has 3 distinct values"));
  CHECK(field_of(column_run({{"days", 1}}), &message) == "days");
  CHECK(field_of(column_run({{"days", 3}})).empty());
  CHECK(field_of(column_run()).empty());
  // A day column without split: column leaves the days to the other splits.
  CHECK(field_of(column_run({{"split", "contiguous"}, {"days", 2}})).empty());
  // The run and resolve_days refuse the same way.
  CHECK_THROWS_AS(run_experiment(column_run({{"days", 4}}), options_with(lookup)), ConfigError);
  CHECK_THROWS_AS(resolve_days(config_of({{"split", "column"}}), lookup), ConfigError);
}
