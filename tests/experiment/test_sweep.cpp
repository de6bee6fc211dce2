// Sweep specs: grid and random expansion, spec errors naming their field, running a cell, sweep.csv, ranking.
#include <doctest/doctest.h>

#include <cmath>
#include <set>
#include <sstream>

#include "experiment/outputs.hpp"
#include "experiment/sweep.hpp"

using namespace wsmoe;
using nlohmann::json;
using nlohmann::ordered_json;

namespace {

SweepSpec grid_spec(const std::string& grid, const json& base = json::object()) {
  return parse_sweep_spec(base, SweepKind::grid, ordered_json::parse(grid), ConfigSource::cli);
}

SweepSpec random_spec(const std::string& random, const json& base = json::object()) {
  return parse_sweep_spec(base, SweepKind::random, ordered_json::parse(random), ConfigSource::cli);
}

/// The field of the SweepError that `action` throws ("<none>" when it throws none).
template <class Action>
std::string error_field(Action&& action, std::string* message = nullptr) {
  try {
    action();
  } catch (const SweepError& e) {
    if (message != nullptr) *message = e.what();
    return e.field();
  }
  return "<none>";
}

std::string request_error(const std::string& body, std::string* message = nullptr) {
  return error_field([&] { expand_sweep(parse_sweep_request(ordered_json::parse(body))); }, message);
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

}  // namespace

TEST_CASE("a grid expands to the product in the spec's key order, the last key fastest") {
  // "online.splitting_threshold" sorts after "days" alphabetically: the spec's order must win.
  const SweepSpec spec = grid_spec(R"({"online.splitting_threshold": [1e-50, 1e-60, 1e-100], "days": [1, 4]})");
  REQUIRE(spec.keys == std::vector<std::string>{"online.splitting_threshold", "days"});
  const std::vector<SweepCell> cells = expand_sweep(spec);
  REQUIRE(cells.size() == 6);
  const double thresholds[] = {1e-50, 1e-50, 1e-60, 1e-60, 1e-100, 1e-100};
  const int days[] = {1, 4, 1, 4, 1, 4};
  for (std::size_t c = 0; c < cells.size(); ++c) {
    CHECK(cells[c].cell == static_cast<int>(c) + 1);
    CHECK(cells[c].config.online.splitting_threshold == thresholds[c]);
    CHECK(cells[c].config.days == days[c]);
    CHECK(cells[c].values == std::vector<json>{thresholds[c], days[c]});
    CHECK(cells[c].document.at("online").at("splitting_threshold") == thresholds[c]);
  }
}

TEST_CASE("a grid keeps the base config's other keys and replaces a varied key as a whole") {
  const json base = {{"trials", 3}, {"online", {{"window", 10}}}, {"dataset", "nelson"}};
  const auto cells = expand_sweep(grid_spec(R"({"online.p_init": [50], "dataset": ["sine"]})", base));
  REQUIRE(cells.size() == 1);
  CHECK(cells[0].config.trials == 3);
  CHECK(cells[0].config.online.window == 10.0);
  CHECK(cells[0].config.online.p_init == 50.0);
  CHECK(cells[0].config.dataset.name == "sine");
}

TEST_CASE("random points lie in their ranges, follow the base seed and are reproducible") {
  const std::string random = R"({"samples": 200, "ranges": {
      "online.splitting_threshold": {"log_uniform": [1e-100, 1e-40]},
      "optimization.max_bound": {"uniform": [0.1, 2]},
      "days": {"int_uniform": [1, 4]},
      "online.split_test": {"choice": ["density", "mahalanobis"]}}})";
  const json base = {{"seed", 7}, {"online", {{"splitting_threshold", 1e-60}}}};
  const auto cells = expand_sweep(random_spec(random, base));
  REQUIRE(cells.size() == 200);
  std::set<int> days;
  std::set<std::string> tests;
  int below_1e70 = 0;
  for (const auto& cell : cells) {
    const double threshold = cell.values[0].get<double>();
    CHECK(threshold >= 1e-100);
    CHECK(threshold <= 1e-40);
    below_1e70 += threshold < 1e-70 ? 1 : 0;
    CHECK(cell.config.online.splitting_threshold == threshold);
    CHECK(cell.values[1].get<double>() >= 0.1);
    CHECK(cell.values[1].get<double>() < 2.0);
    CHECK(cell.values[2].is_number_integer());
    days.insert(cell.config.days.value());
    tests.insert(cell.values[3].get<std::string>());
  }
  // Log-uniform: half the mass lies below the geometric midpoint 1e-70 (200 draws: 100 ± 3σ ≈ 21).
  CHECK(below_1e70 > 79);
  CHECK(below_1e70 < 121);
  CHECK(days == std::set<int>{1, 2, 3, 4});
  CHECK(tests == std::set<std::string>{"density", "mahalanobis"});

  const auto again = expand_sweep(random_spec(random, base));
  const auto other_seed = expand_sweep(random_spec(random, {{"seed", 8}}));
  for (std::size_t c = 0; c < cells.size(); ++c) CHECK(cells[c].values == again[c].values);
  CHECK(cells[0].values != other_seed[0].values);
}

TEST_CASE("the random points are fixed on every machine") {
  // Rng is portable (xoshiro256**): these figures must not change with the compiler or the library.
  const auto cells = expand_sweep(random_spec(R"({"samples": 3, "ranges": {"seed": {"int_uniform": [0, 1000000]},
      "online.window": {"uniform": [1, 2]}}})"));
  REQUIRE(cells.size() == 3);
  const std::int64_t seeds[] = {85497, 239743, 139736};
  const double windows[] = {1.3958123703390086, 1.255371734093432, 1.4312240642248928};
  for (std::size_t c = 0; c < 3; ++c) {
    CHECK(cells[c].values[0].get<std::int64_t>() == seeds[c]);
    CHECK(cells[c].values[1].get<double>() == windows[c]);  // exact: the same bits everywhere
    CHECK(cells[c].config.seed == static_cast<std::uint64_t>(seeds[c]));
  }
}

TEST_CASE("spec errors name their field") {
  std::string message;
  CHECK(request_error(R"({"grid": {"days": [1, 0]}})", &message) == "grid.days[1]");
  CHECK(message.find("cell 2 (days=0)") != std::string::npos);
  CHECK(message.find("days must be between 1 and") != std::string::npos);
  CHECK(request_error(R"({"grid": {"online.splitting_treshold": [1]}})", &message) == "grid.online.splitting_treshold");
  CHECK(message.find("did you mean 'online.splitting_threshold'") != std::string::npos);
  CHECK(request_error(R"({"grid": {"days": []}})") == "grid.days");
  CHECK(request_error(R"({"grid": {"days": 4}})") == "grid.days");
  CHECK(request_error(R"({"grid": {}})") == "grid");
  CHECK(request_error(R"({"grid": {"online": [{}], "online.window": [5]}})") == "grid.online.window");
  CHECK(request_error(R"({"grid": {"days": [1, 2], "trials": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10],
                            "seed": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10], "epochs": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10],
                            "threads": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]}})") == "grid.threads");
  CHECK(request_error(R"({"config": {"online": {"window": 0}}, "grid": {"days": [1]}})") == "config.online.window");
  CHECK(request_error(R"({"config": {"trials": 1}})") == "");
  CHECK(request_error(R"({"grid": {"days": [1]}, "random": {}})") == "random");
  CHECK(request_error(R"({"grid": {"days": [1]}, "grids": 1})", &message) == "grids");
  CHECK(message.find("config, grid, random or rank") != std::string::npos);
  CHECK(request_error(R"({"grid": {"days": [1]}, "rank": "rmse"})", &message) == "rank");
  CHECK(message.find("rmse_avg") != std::string::npos);

  CHECK(request_error(R"({"random": {"ranges": {"days": {"int_uniform": [1, 2]}}}})") == "random.samples");
  CHECK(request_error(R"({"random": {"samples": 0, "ranges": {"days": {"int_uniform": [1, 2]}}}})") ==
        "random.samples");
  CHECK(request_error(R"({"random": {"samples": 2, "sample": 1, "ranges": {}}})") == "random.sample");
  CHECK(request_error(R"({"random": {"samples": 2, "ranges": {}}})") == "random.ranges");
  CHECK(request_error(R"({"random": {"samples": 2, "ranges": {"online.splitting_threshold": {"log_uniform": [0, 1]}}}})",
                      &message) == "random.ranges.online.splitting_threshold.log_uniform");
  CHECK(message.find("0 < low") != std::string::npos);
  CHECK(request_error(R"({"random": {"samples": 2, "ranges": {"online.window": {"uniform": [5, 1]}}}})") ==
        "random.ranges.online.window.uniform");
  CHECK(request_error(R"({"random": {"samples": 2, "ranges": {"online.window": {"uniform": [1, "a"]}}}})") ==
        "random.ranges.online.window.uniform[1]");
  CHECK(request_error(R"({"random": {"samples": 2, "ranges": {"online.window": {"gauss": [1, 2]}}}})") ==
        "random.ranges.online.window.gauss");
  CHECK(request_error(R"({"random": {"samples": 2, "ranges": {"online.window": {"uniform": [1, 2], "choice": [1]}}}})") ==
        "random.ranges.online.window");
  // A real-valued draw for an integer key is caught before anything runs.
  CHECK(request_error(R"({"random": {"samples": 2, "ranges": {"days": {"uniform": [1, 4]}}}})", &message) ==
        "random.ranges.days.uniform");
  CHECK(message.find("days must be an integer") != std::string::npos);
  // A combination at fault names the base key it breaks, and the message the cell's values.
  CHECK(request_error(R"({"config": {"profile": "thesis", "online": {"splitting_threshold": 2}},
                          "grid": {"online.split_test": ["density", "mahalanobis"]}})", &message) ==
        "config.online.splitting_threshold");
  CHECK(message.find("cell 2 (online.split_test=\"mahalanobis\")") != std::string::npos);
  CHECK(request_error(R"({"config": {"dataset": "sine"}, "grid": {"dataset.name": ["nelson"]}})") ==
        "grid.dataset.name");
}

TEST_CASE("a cell runs like run_experiment; a cell the data rejects is a failed row") {
  const json base = {{"profile", "thesis"}, {"trials", 1}, {"optimization", {{"iterations", 2}}}, {"sleep", {{"max_cycles", 1}}}};
  const SweepSpec spec = grid_spec(R"({"days": [2, 100000]})", base);
  const auto cells = expand_sweep(spec);
  REQUIRE(cells.size() == 2);
  const CellOutcome good = run_sweep_cell(cells[0], {});
  const CellOutcome bad = run_sweep_cell(cells[1], {});
  REQUIRE(good.row.status == CellStatus::finished);
  REQUIRE(good.run);
  const RunResult direct = run_experiment(cells[0].config, {});
  CHECK(good.row.summary->rmse_avg == direct.summary.rmse_avg);
  CHECK(run_file(*good.run, "curves.csv") == run_file(direct, "curves.csv"));
  CHECK(bad.row.status == CellStatus::failed);
  CHECK_FALSE(bad.run);
  CHECK(bad.row.message.find("exceeds the number of training samples") != std::string::npos);

  const auto csv = lines(sweep_csv(spec, cells, {bad.row, good.row}));
  REQUIRE(csv.size() == 3);
  CHECK(csv[0] ==
        "cell,param.days,dataset,method,days,bounds,splitting_threshold,trials,model_size_avg,ll_best,ll_avg,ll_std,"
        "rmse_best,rmse_avg,rmse_std,mse_best,mse_avg,mse_std,seconds,bwt_avg,bwt_rel_avg,learning_avg,nmse_avg,"
        "nmse_max_avg,test_set,status,message");
  CHECK(csv[1].rfind("1,2,sine,wake_sleep,2,1,1e-60,1,", 0) == 0);
  CHECK(csv[1].ends_with(",finished,"));
  CHECK(csv[2].rfind("2,100000,,,,,,,,,,,,,,,,,,,,,,,,failed,", 0) == 0);

  const auto ranked = rank_rows({bad.row, good.row}, parse_rank_metric("ll_avg"));
  REQUIRE(ranked.size() == 1);
  CHECK(ranked[0].cell == 1);
}

TEST_CASE("ranking: ascending for errors, descending for log likelihood, NaN last, ties by cell") {
  auto row = [](int cell, double rmse, double ll) {
    Summary s;
    s.rmse_avg = rmse;
    s.ll_avg = ll;
    return SweepRow{cell, CellStatus::finished, "", s};
  };
  const std::vector<SweepRow> rows{row(1, 0.3, -1.0), row(2, NAN, 2.0), row(3, 0.1, 0.5), row(4, 0.1, NAN),
                                   SweepRow{5, CellStatus::failed, "x", std::nullopt}};
  std::vector<int> by_rmse, by_ll;
  for (const auto& r : rank_rows(rows, parse_rank_metric("rmse_avg"))) by_rmse.push_back(r.cell);
  for (const auto& r : rank_rows(rows, parse_rank_metric("ll_avg"))) by_ll.push_back(r.cell);
  CHECK(by_rmse == std::vector<int>{3, 4, 1, 2});
  CHECK(by_ll == std::vector<int>{2, 3, 1, 4});
  CHECK(parse_rank_metric("ll_best").descending);
  CHECK_FALSE(parse_rank_metric("mse_best").descending);
}

TEST_CASE("rows survive JSON exactly, non-finite numbers included") {
  Summary s;
  s.dataset = "sine";
  s.method = "online";
  s.days = 4;
  s.bounds = false;
  s.splitting_threshold = 1e-100;
  s.trials = 2;
  s.ll_avg = -INFINITY;
  s.rmse_avg = 0.1 + 0.2;
  s.mse_std = NAN;
  const SweepRow row{3, CellStatus::finished, "", s};
  const SweepRow back = sweep_row_from_json(json::parse(sweep_row_to_json(row).dump()));
  CHECK(back.cell == 3);
  CHECK(back.status == CellStatus::finished);
  REQUIRE(back.summary);
  CHECK(summary_cells(*back.summary) == summary_cells(s));
  CHECK(back.summary->rmse_avg == s.rmse_avg);  // bit for bit
  const SweepRow failed = sweep_row_from_json(sweep_row_to_json({2, CellStatus::failed, "bad, \"x\"", std::nullopt}));
  CHECK(failed.status == CellStatus::failed);
  CHECK(failed.message == "bad, \"x\"");
  CHECK_FALSE(failed.summary);
}

TEST_CASE("cell folders and quoted CSV fields") {
  CHECK(cell_directory(1) == "cell-0001");
  CHECK(cell_directory(10000) == "cell-10000");
  const SweepSpec spec = grid_spec(R"({"dataset": ["sine"]})");
  const auto cells = expand_sweep(spec);
  const auto csv = lines(sweep_csv(spec, cells, {{1, CellStatus::failed, "a, \"b\"", std::nullopt}}));
  CHECK(csv.at(1).ends_with(",failed,\"a, \"\"b\"\"\""));
}
