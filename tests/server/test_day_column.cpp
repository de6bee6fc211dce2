// Days given by the data over REST (issue 13 item 1): an upload stored with its day column, its day
// labels, runs and sweep cells that take it (the config's dataset.day_column winning), the bad input
// as 400s naming their field, and the migration of a version-2 store.
#include "experiment/tasks.hpp"
#include "server/sqlite.hpp"
#include "server/store.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;

namespace {

/// x, day, y = 2x + 1 on 30 rows, the days 20, 10, 30 in turn.
std::string day_csv() {
  std::string csv = "x,day,y\n";
  for (int i = 0; i < 30; ++i) {
    const double x = i / 10.0;
    csv += std::to_string(x) + "," + std::to_string(std::vector<int>{20, 10, 30}[static_cast<std::size_t>(i % 3)]) +
           "," + std::to_string(2 * x + 1) + "\n";
  }
  return csv;
}

httplib::Result upload(httplib::Client& client, const std::string& query, const std::string& csv) {
  return client.Post("/api/datasets" + query, csv, "text/csv");
}

std::string run_file(httplib::Client& client, std::int64_t id, const std::string& name) {
  const auto result = client.Get("/api/runs/" + std::to_string(id) + "/" + name);
  REQUIRE(result);
  REQUIRE(result->status == 200);
  return result->body;
}

}  // namespace

TEST_CASE("an upload keeps its day column; its description gives the day labels") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const auto created = upload(client, "?name=days&day_column=day", day_csv());
  REQUIRE(created);
  INFO(created->body);
  REQUIRE(created->status == 201);
  const json description = json::parse(created->body);
  CHECK(description.at("day_column") == "day");
  CHECK(description.at("columns") == json{"x", "day", "y"});
  CHECK(description.at("rows") == 30);

  const json list = body_of(client.Get("/api/datasets"));
  const auto builtins = static_cast<std::size_t>(wsmoe::builtin_datasets().size());
  REQUIRE(list.size() == builtins + 1);
  CHECK(list[0].at("day_column").is_null());  // sine has none
  for (std::size_t i = 0; i < builtins; ++i)
    CHECK(list[i].at("day_column") == (wsmoe::builtin_datasets()[i]->day_column.empty()
                                           ? json(nullptr) : json(wsmoe::builtin_datasets()[i]->day_column)));
  CHECK(list[builtins].at("day_column") == "day");

  const json points = body_of(client.Get("/api/datasets/days"));
  CHECK(points.at("day_column") == "day");
  CHECK(points.at("days") == json{10, 20, 30});
  CHECK(points.at("input_names") == json{"x"});
  CHECK(points.at("train").at("inputs")[1] == json{0.1});
  CHECK(points.at("train").at("days")[0] == 20);
  CHECK(points.at("train").at("days")[1] == 10);
  CHECK(points.at("test").at("days").size() == 30);
  const json sine = body_of(client.Get("/api/datasets/sine"));
  CHECK(sine.at("day_column").is_null());
  CHECK(sine.at("days") == json::array());
  CHECK(!sine.at("train").contains("days"));

  // Without the parameter an upload has no day column, and its day values are an input.
  REQUIRE(upload(client, "?name=plain", day_csv())->status == 201);
  const json plain = body_of(client.Get("/api/datasets/plain"));
  CHECK(plain.at("day_column").is_null());
  CHECK(plain.at("input_names") == json{"x", "day"});
}

TEST_CASE("uploads with a day column that are refused name day_column") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  CHECK(expect_error(upload(client, "?name=d&day_column=episode", day_csv()), 400) == "day_column");
  CHECK(expect_error(upload(client, "?name=d&day_column=", day_csv()), 400) == "day_column");
  CHECK(expect_error(upload(client, "?name=d&day_column=y", day_csv()), 400) == "day_column");
  CHECK(expect_error(upload(client, "?name=d&day_column=day", "day,y\n1,2\n"), 400) == "day_column");
  const auto monday = upload(client, "?name=d&day_column=day", "x,day,y\n1,1,2\n2,monday,3\n");
  CHECK(expect_error(monday, 400) == "day_column");
  const json error = json::parse(monday->body);
  CHECK(error.at("line") == 3);
  CHECK(error.at("column") == 2);
  CHECK(error.at("error").get<std::string>().find("must hold a number") != std::string::npos);
  // A bad cell elsewhere is the body's; too many outputs is the outputs'.
  CHECK(expect_error(upload(client, "?name=d&day_column=day", "x,day,y\nz,1,2\n"), 400) == "body");
  CHECK(expect_error(upload(client, "?name=d&day_column=day&outputs=3", day_csv()), 400) == "outputs");
  CHECK(body_of(client.Get("/api/datasets")).size() == wsmoe::builtin_datasets().size());  // nothing stored
}

TEST_CASE("a run on an upload with a day column splits by it; the config's day column wins") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  REQUIRE(upload(client, "?name=days&day_column=day", day_csv())->status == 201);

  const std::int64_t id = start_run(client, {{"dataset", "days"}, {"split", "column"}, {"trials", 1}});
  const json run = wait_until_finished(client, id);
  CHECK(run.at("status") == "finished");
  CHECK(run.at("config").at("dataset") == json{{"name", "days"}, {"outputs", 1}, {"day_column", "day"}});
  CHECK(run.at("config").at("days") == 3);  // stored resolved, as config.json
  CHECK(json::parse(run_file(client, id, "config.json")).at("config").at("days") == 3);
  CHECK(run_file(client, id, "retention.csv").find("0,3,3,") != std::string::npos);
  // The stored config reads back (the model route parses it).
  CHECK(body_of(client.Get("/api/runs/" + std::to_string(id) + "/model")).at("input_dim") == 1);

  // The config's day column wins: by x, the data has 30 days.
  const json by_x = {{"dataset", {{"name", "days"}, {"day_column", "x"}}}, {"split", "column"}, {"days", 3}};
  CHECK(expect_error(client.Post("/api/runs", by_x.dump(), "application/json"), 400) == "days");
  const json four = {{"dataset", "days"}, {"split", "column"}, {"days", 4}};
  CHECK(expect_error(client.Post("/api/runs", four.dump(), "application/json"), 400) == "days");
  const json missing = {{"dataset", {{"name", "days"}, {"day_column", "episode"}}}};
  CHECK(expect_error(client.Post("/api/runs", missing.dump(), "application/json"), 400) == "dataset.day_column");
  const json sine = {{"split", "column"}};
  CHECK(expect_error(client.Post("/api/runs", sine.dump(), "application/json"), 400) == "split");
}

TEST_CASE("a sweep's cells on a day column store the days their data gives") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  REQUIRE(upload(client, "?name=days&day_column=day", day_csv())->status == 201);
  const json spec = {{"config", {{"dataset", "days"}, {"split", "column"}, {"trials", 1}, {"method", "online"}}},
                     {"grid", {{"epochs", {1, 2}}}}};
  const auto started = client.Post("/api/sweeps", spec.dump(), "application/json");
  REQUIRE(started);
  INFO(started->body);
  REQUIRE(started->status == 202);
  const std::int64_t sweep = json::parse(started->body).at("id").get<std::int64_t>();
  json cells;
  CHECK(eventually([&] {
    cells = body_of(client.Get("/api/sweeps/" + std::to_string(sweep))).at("cells");
    return cells.size() == 2 && cells[0].at("status") == "finished" && cells[1].at("status") == "finished";
  }, std::chrono::seconds(120)));
  for (const json& cell : cells) {
    const json run = get_run(client, cell.at("run").get<std::int64_t>());
    CHECK(run.at("config").at("days") == 3);
    CHECK(run.at("config").at("dataset").at("day_column") == "day");
  }
}

TEST_CASE("a version-2 store is migrated: its uploads kept, without a day column") {
  TempDir dir;
  { const wsmoe::server::Store current(dir.str()); }
  {
    // The store as version 2 left it: version 3's without the day column.
    wsmoe::server::Database db((dir.path() / "wsmoe.sqlite").string());
    db.exec(kToSchemaVersion3);
    db.exec(R"sql(
      ALTER TABLE datasets DROP COLUMN day_column;
      INSERT INTO datasets VALUES ('old', 1, 1, '["a","b"]', 8, '2024-01-01T00:00:00.000Z', 'a,b
1,2
');
      PRAGMA user_version = 2;
    )sql");
  }
  wsmoe::server::Store store(dir.str());
  const auto old = store.dataset("old", true);
  REQUIRE(old);
  CHECK(old->day_column.empty());
  CHECK(old->csv == "a,b\n1,2\n");
  wsmoe::server::DatasetRecord record;
  record.name = "new";
  record.day_column = "a";
  record.columns = {"a", "b"};
  record.csv = "a,b\n1,2\n";
  CHECK(store.add_dataset(record));
  CHECK(store.dataset("new", false)->day_column == "a");
}
