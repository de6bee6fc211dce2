// /api/sweeps: a grid and a random sweep from POST to sweep.csv (the same as the sweep module writes
// for the spec, apart from the seconds column), each cell an ordinary run; a failing cell; bad specs
// naming their field; listing and the runs' sweep filter; the queue's turns; cancel and delete;
// a restart; and the migration of a version-1 store.
#include <algorithm>

#include "experiment/sweep.hpp"
#include "server/sqlite.hpp"
#include "server/store.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;
using nlohmann::ordered_json;

namespace {

/// POST /api/sweeps; REQUIREs 202 and returns the new id.
std::int64_t start_sweep(httplib::Client& client, const std::string& body) {
  const auto result = client.Post("/api/sweeps", body, "application/json");
  REQUIRE(result);
  INFO(result->body);
  REQUIRE(result->status == 202);
  return json::parse(result->body).at("id").get<std::int64_t>();
}

json get_sweep(httplib::Client& client, std::int64_t id) {
  const auto result = client.Get("/api/sweeps/" + std::to_string(id));
  REQUIRE(result);
  REQUIRE(result->status == 200);
  return json::parse(result->body);
}

/// Polls until the sweep's status is one of `statuses`.
json wait_for_sweep(httplib::Client& client, std::int64_t id, const std::set<std::string>& statuses) {
  json sweep;
  CHECK(eventually([&] {
    sweep = get_sweep(client, id);
    return statuses.contains(sweep.at("status").get<std::string>());
  }, std::chrono::seconds(120)));
  return sweep;
}

std::string sweep_csv_of(httplib::Client& client, std::int64_t id) {
  const auto result = client.Get("/api/sweeps/" + std::to_string(id) + "/sweep.csv");
  REQUIRE(result);
  REQUIRE(result->status == 200);
  CHECK(result->get_header_value("Content-Type") == "text/csv; charset=utf-8");
  return result->body;
}

/// What the sweep module writes for the same spec run in this process: expand, run each cell, sweep.csv.
std::string module_sweep_csv(const std::string& body) {
  const wsmoe::SweepSpec spec = wsmoe::parse_sweep_request(ordered_json::parse(body), wsmoe::ConfigSource::rest);
  const std::vector<wsmoe::SweepCell> cells = wsmoe::expand_sweep(spec);
  std::vector<wsmoe::SweepRow> rows;
  for (const wsmoe::SweepCell& cell : cells) rows.push_back(wsmoe::run_sweep_cell(cell, {}).row);
  return wsmoe::sweep_csv(spec, cells, rows);
}

/// The error of a POST /api/sweeps that must fail with `status`.
json refused(httplib::Client& client, const std::string& body, int status = 400) {
  const auto result = client.Post("/api/sweeps", body, "application/json");
  REQUIRE(result);
  INFO(body << " → " << result->body);
  CHECK(result->status == status);
  return json::parse(result->body);
}

json slow_cells(int cells) {
  json seeds = json::array();
  for (int s = 1; s <= cells; ++s) seeds.push_back(s);
  return {{"config", slow_config()}, {"grid", {{"seed", seeds}}}};
}

}  // namespace

TEST_CASE("a grid sweep: cells in the spec's key order, each an ordinary run, and its sweep.csv") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  // "online.splitting_threshold" sorts after "days": the spec's order must be kept, the last key fastest.
  const std::string body =
      R"({"config": {"trials": 1, "days": 2, "seed": 3},
          "grid": {"online.splitting_threshold": [1e-50, 1e-100], "days": [1, 2]}})";
  const std::int64_t id = start_sweep(client, body);
  const json sweep = wait_for_sweep(client, id, {"finished", "failed", "cancelled", "interrupted"});
  INFO(sweep.dump());
  REQUIRE(sweep.at("status") == "finished");
  CHECK(sweep.at("kind") == "grid");
  CHECK(sweep.at("keys") == json::array({"online.splitting_threshold", "days"}));
  CHECK(sweep.at("rank") == "rmse_avg");
  CHECK(sweep.at("rank_order") == "ascending");
  CHECK(sweep.at("parameters") == json::parse(R"([{"key": "online.splitting_threshold", "values": [1e-50, 1e-100]},
                                                   {"key": "days", "values": [1, 2]}])"));
  CHECK(sweep.at("spec").at("config").at("seed") == 3);
  CHECK(sweep.at("progress").at("fraction") == 1.0);
  CHECK(sweep.at("progress").at("cells") == 4);
  CHECK(sweep.at("progress").at("finished") == 4);
  CHECK(sweep.at("progress").at("failed") == 0);
  CHECK(!sweep.at("started").is_null());
  CHECK(!sweep.at("finished").is_null());

  const json& cells = sweep.at("cells");
  REQUIRE(cells.size() == 4);
  const double thresholds[] = {1e-50, 1e-50, 1e-100, 1e-100};
  const int days[] = {1, 2, 1, 2};
  std::vector<std::pair<double, int>> by_rmse;
  for (std::size_t c = 0; c < 4; ++c) {
    const json& cell = cells[c];
    CAPTURE(c);
    CHECK(cell.at("cell") == static_cast<int>(c) + 1);
    CHECK(cell.at("status") == "finished");
    CHECK(cell.at("values").at("online.splitting_threshold") == thresholds[c]);
    CHECK(cell.at("values").at("days") == days[c]);
    CHECK(cell.at("summary").at("days") == days[c]);
    CHECK(cell.at("summary").at("splitting_threshold") == thresholds[c]);
    by_rmse.emplace_back(cell.at("summary").at("rmse_avg").get<double>(), cell.at("cell").get<int>());
    // The cell is an ordinary run: its record, curves and files.
    const std::int64_t run = cell.at("run");
    const json record = get_run(client, run);
    CHECK(record.at("sweep") == json{{"id", id}, {"cell", c + 1}});
    CHECK(record.at("config").at("days") == days[c]);
    CHECK(record.at("summary") == cell.at("summary"));
    CHECK(!body_of(client.Get("/api/runs/" + std::to_string(run) + "/curves")).at("points").empty());
    CHECK(client.Get("/api/runs/" + std::to_string(run) + "/summary.csv")->status == 200);
  }
  std::sort(by_rmse.begin(), by_rmse.end());
  json ranked = json::array();
  for (const auto& [rmse, cell] : by_rmse) ranked.push_back(cell);
  CHECK(sweep.at("ranked") == ranked);
  CHECK(sweep.at("best").at("cell") == ranked.front());
  CHECK(sweep.at("best").at("run") == cells.at(ranked.front().get<std::size_t>() - 1).at("run"));
  CHECK(sweep.at("best").at("value") == by_rmse.front().first);

  // sweep.csv: what the sweep module (and so `wsmoe sweep`) writes for the same spec, but the seconds.
  const std::string csv = sweep_csv_of(client, id);
  CHECK(csv.rfind("cell,param.online.splitting_threshold,param.days,dataset,", 0) == 0);
  CHECK(without_seconds(csv) == without_seconds(module_sweep_csv(body)));
}

TEST_CASE("a random sweep draws the module's points from the base seed; a rank metric that is a log likelihood") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const std::string body =
      R"({"config": {"trials": 1, "seed": 7}, "rank": "ll_avg",
          "random": {"samples": 3, "ranges": {"online.splitting_threshold": {"log_uniform": [1e-100, 1e-40]}}}})";
  const std::int64_t id = start_sweep(client, body);
  const json sweep = wait_for_sweep(client, id, {"finished", "failed", "cancelled", "interrupted"});
  REQUIRE(sweep.at("status") == "finished");
  CHECK(sweep.at("kind") == "random");
  CHECK(sweep.at("rank_order") == "descending");
  CHECK(sweep.at("parameters") ==
        json::parse(R"([{"key": "online.splitting_threshold", "range": {"log_uniform": [1e-100, 1e-40]}}])"));
  const auto expected =
      wsmoe::expand_sweep(wsmoe::parse_sweep_request(ordered_json::parse(body), wsmoe::ConfigSource::rest));
  REQUIRE(sweep.at("cells").size() == 3);
  for (std::size_t c = 0; c < 3; ++c) {
    const double value = sweep.at("cells")[c].at("values").at("online.splitting_threshold");
    CHECK(value == expected[c].config.online.splitting_threshold);
    CHECK(value >= 1e-100);
    CHECK(value <= 1e-40);
  }
  // Best by ll_avg, descending.
  double best = -std::numeric_limits<double>::infinity();
  for (const json& cell : sweep.at("cells")) best = std::max(best, cell.at("summary").at("ll_avg").get<double>());
  CHECK(sweep.at("best").at("value") == best);
  CHECK(without_seconds(sweep_csv_of(client, id)) == without_seconds(module_sweep_csv(body)));
}

TEST_CASE("a failing cell is a failed row; the sweep still finishes") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const std::string body = R"({"config": {"trials": 1}, "grid": {"online.enabled": [true, false]}})";
  const std::int64_t id = start_sweep(client, body);
  const json sweep = wait_for_sweep(client, id, {"finished", "failed", "cancelled", "interrupted"});
  INFO(sweep.dump());
  CHECK(sweep.at("status") == "finished");
  CHECK(sweep.at("progress").at("finished") == 1);
  CHECK(sweep.at("progress").at("failed") == 1);
  const json& failed = sweep.at("cells").at(1);
  CHECK(failed.at("status") == "failed");
  CHECK(failed.at("summary").is_null());
  CHECK(failed.at("error").get<std::string>().find("online learning is off") != std::string::npos);
  CHECK(sweep.at("ranked") == json::array({1}));
  const std::string csv = sweep_csv_of(client, id);
  CHECK(csv.find("\n2,false,,") != std::string::npos);
  CHECK(csv.find(",failed,") != std::string::npos);
  CHECK(without_seconds(csv) == without_seconds(module_sweep_csv(body)));
}

TEST_CASE("a bad spec is a 400 naming the field, before anything runs") {
  TempDir dir;
  auto options = test_options(dir.str());
  options.api.max_sweep_cells = 6;
  TestServer server(options);
  httplib::Client client = server.client();
  struct Case {
    std::string body;
    json field;
  };
  const std::vector<Case> cases{
      {R"({"config": {}})", nullptr},
      {R"({"grid": {"days": [1, -3]}})", "grid.days[1]"},
      {R"({"grid": {"online.windw": [1]}})", "grid.online.windw"},
      {R"({"config": {"online": {"windw": 3}}, "grid": {"days": [1]}})", "config.online.windw"},
      {R"({"config": {"dataset": "nothing-here"}, "grid": {"days": [1]}})", "config.dataset.name"},
      {R"({"config": {"init_model": {"run": 99, "trial": 0}}, "grid": {"days": [1]}})", "config.init_model.run"},
      {R"({"grid": {"days": [1, 2, 3], "trials": [1, 2, 3]}})", "grid"},
      {R"({"random": {"samples": 7, "ranges": {"days": {"int_uniform": [1, 3]}}}})", "random.samples"},
      {R"({"random": {"samples": 2, "ranges": {"online.splitting_threshold": {"log_uniform": [0, 1]}}}})",
       "random.ranges.online.splitting_threshold.log_uniform"},
      {R"({"grid": {"days": [1]}, "rank": "speed"})", "rank"},
      {R"({"grid": {"days": [1]}, "extra": 1})", "extra"},
      {R"({"grid": )", "body"},
  };
  for (const Case& c : cases) {
    const json error = refused(client, c.body);
    CHECK(error.at("field") == c.field);
    CHECK(!error.at("error").get<std::string>().empty());
  }
  CHECK(body_of(client.Get("/api/sweeps")).at("total") == 0);
  CHECK(body_of(client.Get("/api/runs")).at("total") == 0);
  CHECK(client.Get("/api/sweeps/1")->status == 404);
  CHECK(client.Get("/api/sweeps/x")->status == 404);
  CHECK(client.Put("/api/sweeps/1", "{}", "application/json")->status == 405);
}

TEST_CASE("listing sweeps, the runs' sweep filter, and a sweep's place in the queue") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const std::int64_t sweep = start_sweep(client, slow_cells(3).dump());
  const json cells = get_sweep(client, sweep).at("cells");
  const std::int64_t first = cells[0].at("run"), second = cells[1].at("run"), third = cells[2].at("run");
  wait_for_status(client, first, {"running"});
  const std::int64_t run = start_run(client, slow_config());

  const json listed = body_of(client.Get("/api/sweeps"));
  CHECK(listed.at("total") == 1);
  REQUIRE(listed.at("sweeps").size() == 1);
  CHECK(listed.at("sweeps")[0].at("id") == sweep);
  CHECK(listed.at("sweeps")[0].at("status") == "running");
  CHECK(!listed.at("sweeps")[0].contains("cells"));
  CHECK(body_of(client.Get("/api/runs")).at("total") == 4);
  const json standalone = body_of(client.Get("/api/runs?sweep=none"));
  CHECK(standalone.at("total") == 1);
  CHECK(standalone.at("runs")[0].at("id") == run);
  CHECK(standalone.at("runs")[0].at("sweep").is_null());
  const json members = body_of(client.Get("/api/runs?sweep=" + std::to_string(sweep)));
  CHECK(members.at("total") == 3);
  CHECK(client.Get("/api/runs?sweep=x")->status == 400);
  CHECK(json::parse(client.Get("/api/runs?sweep=0")->body).at("field") == "sweep");

  // One place in the queue: the run queued behind the sweep comes after the sweep's next cell,
  // before the one after it.
  CHECK(client.Post("/api/runs/" + std::to_string(first) + "/cancel")->status == 202);
  wait_for_status(client, second, {"running"});
  CHECK(get_run(client, run).at("status") == "queued");
  CHECK(get_run(client, third).at("status") == "queued");
  CHECK(client.Post("/api/runs/" + std::to_string(second) + "/cancel")->status == 202);
  wait_for_status(client, run, {"running"});
  CHECK(get_run(client, third).at("status") == "queued");
  CHECK(client.Post("/api/runs/" + std::to_string(run) + "/cancel")->status == 202);
  wait_for_status(client, third, {"running"});
  CHECK(client.Post("/api/runs/" + std::to_string(third) + "/cancel")->status == 202);
  const json ended = wait_for_sweep(client, sweep, {"cancelled"});
  CHECK(ended.at("progress").at("cancelled") == 3);
  CHECK(ended.at("best").is_null());
}

TEST_CASE("cancelling and deleting a sweep") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const std::int64_t sweep = start_sweep(client, slow_cells(3).dump());
  const json cells = get_sweep(client, sweep).at("cells");
  wait_for_status(client, cells[0].at("run"), {"running"});

  const auto cancelled = client.Post("/api/sweeps/" + std::to_string(sweep) + "/cancel");
  REQUIRE(cancelled);
  CHECK(cancelled->status == 202);
  const json ended = wait_for_sweep(client, sweep, {"cancelled"});
  for (const json& cell : ended.at("cells")) CHECK(cell.at("status") == "cancelled");
  CHECK(sweep_csv_of(client, sweep).find('\n') == sweep_csv_of(client, sweep).size() - 1);  // the header only
  const auto again = client.Post("/api/sweeps/" + std::to_string(sweep) + "/cancel");
  CHECK(again->status == 409);
  CHECK(json::parse(again->body).at("error").get<std::string>().find("cancelled") != std::string::npos);

  // A cell cannot be deleted on its own; the sweep goes with its cells, also while one runs.
  const std::int64_t cell_run = cells[0].at("run");
  const auto refused_delete = client.Delete("/api/runs/" + std::to_string(cell_run));
  CHECK(refused_delete->status == 409);
  CHECK(json::parse(refused_delete->body).at("error").get<std::string>().find("sweep") != std::string::npos);
  CHECK(client.Delete("/api/sweeps/" + std::to_string(sweep))->status == 204);
  CHECK(client.Get("/api/sweeps/" + std::to_string(sweep))->status == 404);
  CHECK(client.Get("/api/runs/" + std::to_string(cell_run))->status == 404);

  const std::int64_t running = start_sweep(client, slow_cells(2).dump());
  wait_for_status(client, get_sweep(client, running).at("cells")[0].at("run"), {"running"});
  CHECK(client.Delete("/api/sweeps/" + std::to_string(running))->status == 204);
  CHECK(client.Get("/api/sweeps/" + std::to_string(running))->status == 404);
  CHECK(body_of(client.Get("/api/runs")).at("total") == 0);
  CHECK(client.Delete("/api/sweeps/" + std::to_string(running))->status == 404);
}

TEST_CASE("a restart keeps finished cells and marks the others interrupted") {
  TempDir dir;
  std::int64_t sweep = 0;
  std::string csv;
  {
    TestServer server(test_options(dir.str()));
    httplib::Client client = server.client();
    json body = slow_cells(2);
    body["grid"] = {{"days", {1, 500}}};
    body["config"]["days"] = 1;
    sweep = start_sweep(client, body.dump());
    const json cells = get_sweep(client, sweep).at("cells");
    wait_for_status(client, cells[1].at("run"), {"running"});
    csv = sweep_csv_of(client, sweep);
    server.stop();
  }
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const json sweep_json = get_sweep(client, sweep);
  CHECK(sweep_json.at("status") == "interrupted");
  CHECK(sweep_json.at("cells")[0].at("status") == "finished");
  CHECK(sweep_json.at("cells")[1].at("status") == "interrupted");
  CHECK(sweep_csv_of(client, sweep) == csv);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 2);  // the header and cell 1
}

TEST_CASE("a version-1 store is migrated: its runs kept, sweeps added") {
  TempDir dir;
  {
    wsmoe::server::Database db((dir.path() / "wsmoe.sqlite").string());
    db.exec(R"sql(
      CREATE TABLE runs (id INTEGER PRIMARY KEY AUTOINCREMENT, config TEXT NOT NULL, status TEXT NOT NULL,
        error TEXT NOT NULL DEFAULT '', created TEXT NOT NULL, started TEXT NOT NULL DEFAULT '',
        finished TEXT NOT NULL DEFAULT '', retry_of INTEGER, progress REAL NOT NULL DEFAULT 0, results TEXT);
      INSERT INTO runs (config, status, created) VALUES ('{"trials":1}', 'cancelled', '2024-01-01T00:00:00.000Z');
      PRAGMA user_version = 1;
    )sql");
  }
  wsmoe::server::Store store(dir.str());
  const auto old = store.run(1);
  REQUIRE(old);
  CHECK(old->config == json{{"trials", 1}});
  CHECK(!old->sweep_id);
  const auto [sweep, runs] = store.create_sweep("{}", json::array({json::array({1})}), {json{{"days", 1}}});
  CHECK(store.run(runs.at(0))->sweep_id == sweep);
  CHECK(store.run(runs.at(0))->cell == 1);
  CHECK(store.count_runs(std::nullopt, 0) == 1);
  CHECK(store.count_runs(std::nullopt, sweep) == 1);
  CHECK(store.delete_sweep(sweep));
  CHECK(!store.run(runs.at(0)));
  CHECK(store.run(1));
}
