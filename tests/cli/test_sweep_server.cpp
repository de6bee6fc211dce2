// The same sweep from `wsmoe sweep` and from the server: GET /api/sweeps/{id}/sweep.csv is the
// sweep.csv the command writes, and each finished cell's run files over REST are its cell-NNNN/ files,
// apart from the `seconds` columns — for a grid with failing cells and for a random search.
#include <doctest/doctest.h>

#include <string>

#include "cli/cli_harness.hpp"
#include "experiment/outputs.hpp"
#include "experiment/sweep.hpp"
#include "server/server_fixture.hpp"

using wsmoe::test::json;
using wsmoe::test::without_seconds;
using wsmoe_test::run_wsmoe;
using wsmoe_test::slurp;
using wsmoe_test::write_text;

namespace {

// Tiny cells: one trial, two days, two EM iterations, one sleep cycle.
const char* const kBase =
    R"({"trials": 1, "threads": 1, "days": 2, "seed": 11, "optimization": {"iterations": 2}, "sleep": {"max_cycles": 1}})";

/// Runs `spec` (the text of a `kind` spec, "grid" or "random", over kBase) through `wsmoe sweep --out`
/// and through POST /api/sweeps, and compares what both give. Returns the server's sweep.
json check_same_sweep(const std::string& kind, const std::string& spec) {
  wsmoe_test::TempDir dir("sweep-server-" + kind);
  write_text(dir / "base.json", kBase);
  write_text(dir / "spec.json", spec);
  const auto cli = run_wsmoe("sweep --config " + dir / "base.json" + " --" + kind + " " + dir / "spec.json" +
                             " --out " + dir / "out");
  REQUIRE_MESSAGE(cli.status == 0, cli.err);

  const wsmoe::test::TempDir data;
  wsmoe::test::TestServer server(wsmoe::test::test_options(data.str()));
  httplib::Client client = server.client();
  // Built as text: the spec's key order is the grid's order.
  const std::string body = std::string(R"({"config": )") + kBase + R"(, ")" + kind + R"(": )" + spec + "}";
  const auto created = client.Post("/api/sweeps", body, "application/json");
  REQUIRE(created);
  INFO(created->body);
  REQUIRE(created->status == 202);
  const std::string path = "/api/sweeps/" + std::to_string(json::parse(created->body).at("id").get<std::int64_t>());
  json sweep;
  REQUIRE(wsmoe::test::eventually([&] {
    sweep = wsmoe::test::body_of(client.Get(path));
    return sweep.at("status") != "queued" && sweep.at("status") != "running";
  }, std::chrono::seconds(120)));
  REQUIRE(sweep.at("status") == "finished");

  const auto csv = client.Get(path + "/sweep.csv");
  REQUIRE(csv);
  REQUIRE(csv->status == 200);
  const std::string written = slurp(dir.path() / "out/sweep.csv");
  CHECK(without_seconds(csv->body) == without_seconds(written));
  CHECK(csv->body != without_seconds(csv->body));  // the seconds are there, and the only difference

  for (const json& cell : sweep.at("cells")) {
    const auto folder = dir.path() / "out" / wsmoe::cell_directory(cell.at("cell").get<int>());
    CAPTURE(folder);
    if (cell.at("status") != "finished") {
      CHECK_FALSE(std::filesystem::exists(folder));
      continue;
    }
    for (const std::string& name : wsmoe::run_file_names()) {
      CAPTURE(name);
      const auto file = client.Get("/api/runs/" + std::to_string(cell.at("run").get<std::int64_t>()) + "/" + name);
      REQUIRE(file);
      REQUIRE(file->status == 200);
      CHECK(without_seconds(file->body) == without_seconds(slurp(folder / name)));
    }
  }
  return sweep;
}

}  // namespace

TEST_CASE("a grid with failing cells: the server's sweep.csv and cells are the command's") {
  // online.enabled false fails when the cell runs (the night has no model); the last key varies fastest.
  const json sweep = check_same_sweep("grid", R"({"online.splitting_threshold": [1e-50, 1e-100], "online.enabled": [true, false]})");
  REQUIRE(sweep.at("cells").size() == 4);
  CHECK(sweep.at("progress").at("finished") == 2);
  CHECK(sweep.at("progress").at("failed") == 2);
  CHECK(sweep.at("cells")[1].at("status") == "failed");
}

TEST_CASE("a random search over every kind of range: the server's sweep.csv and cells are the command's") {
  const json sweep = check_same_sweep("random", R"({"samples": 4, "ranges": {
      "online.splitting_threshold": {"log_uniform": [1e-100, 1e-40]},
      "optimization.max_bound": {"uniform": [0.1, 2]},
      "days": {"int_uniform": [1, 3]},
      "online.split_covariance": {"choice": ["initial", "gate"]}}})");
  REQUIRE(sweep.at("cells").size() == 4);
  CHECK(sweep.at("progress").at("finished") == 4);
}
