// The SQLite store on its own: runs and their states, curve batches, files,
// models, datasets, and runs left unfinished by a previous process.
#include <cmath>
#include <limits>

#include "server/store.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;
using wsmoe::server::RunStatus;
using wsmoe::server::Store;

TEST_CASE("runs: create, states, listing, delete") {
  TempDir dir;
  Store store(dir.str());
  const json config = {{"trials", 1}};
  const auto a = store.create_run(config, std::nullopt);
  const auto b = store.create_run(config, a);
  CHECK(b > a);
  auto run = store.run(a);
  REQUIRE(run);
  CHECK(run->status == RunStatus::queued);
  CHECK(run->config == config);
  CHECK(run->created.size() == 24);  // 2024-05-01T12:00:00.123Z
  CHECK(run->started.empty());
  CHECK(store.run(b)->retry_of == a);

  store.mark_running(a);
  CHECK(store.run(a)->status == RunStatus::running);
  CHECK(!store.run(a)->started.empty());
  wsmoe::server::RunOutputs outputs;
  outputs.results = {{"best_trial", 0}};
  outputs.files["summary.csv"] = std::string("a,b\n1,2\n\0x", 10);
  outputs.models = {{0, R"({"k": 1})"}};
  store.finish_run(a, outputs);
  run = store.run(a);
  CHECK(run->status == RunStatus::finished);
  CHECK(run->progress == 1.0);
  CHECK(run->results == outputs.results);
  CHECK(store.run_file(a, "summary.csv") == outputs.files["summary.csv"]);  // byte for byte
  CHECK(!store.run_file(a, "trials.csv"));
  CHECK(store.model(a, 0) == R"({"k": 1})");

  store.end_run(b, RunStatus::failed, "boom", 0.5);
  CHECK(store.run(b)->error == "boom");
  CHECK(store.run(b)->progress == 0.5);
  CHECK(store.count_runs(std::nullopt) == 2);
  CHECK(store.count_runs(RunStatus::failed) == 1);
  const auto listed = store.runs(10, 0, std::nullopt);
  REQUIRE(listed.size() == 2);
  CHECK(listed[0].id == b);
  CHECK(store.runs(10, 1, std::nullopt).at(0).id == a);

  CHECK(store.delete_run(a));
  CHECK(!store.run(a));
  CHECK(!store.run_file(a, "summary.csv"));
  CHECK(!store.model(a, 0));
  CHECK(!store.delete_run(a));
}

TEST_CASE("curve points keep NaN, accepted and order") {
  TempDir dir;
  Store store(dir.str());
  const auto id = store.create_run(json::object(), std::nullopt);
  std::vector<wsmoe::server::CurveRecord> batch;
  for (int i = 1; i <= 5; ++i) {
    wsmoe::server::CurveRecord point;
    point.seq = i;
    point.row.trial = i % 2;
    point.row.step = i;
    point.row.point.phase = i == 3 ? wsmoe::Phase::validate : wsmoe::Phase::optimize;
    point.row.point.accepted = i == 3 ? 1 : -1;
    point.row.point.ll = i == 4 ? std::numeric_limits<double>::quiet_NaN() : -1.5 * i;
    point.row.point.rmse = 0.25;
    batch.push_back(point);
  }
  store.add_curves(id, batch);
  const auto all = store.curves(id, 0, 100);
  REQUIRE(all.size() == 5);
  CHECK(all[2].row.point.phase == wsmoe::Phase::validate);
  CHECK(all[2].row.point.accepted == 1);
  CHECK(all[0].row.point.accepted == -1);
  CHECK(std::isnan(all[3].row.point.ll));
  CHECK(all[4].row.point.ll == -7.5);
  const auto after = store.curves(id, 3, 1);
  REQUIRE(after.size() == 1);
  CHECK(after[0].seq == 4);
}

TEST_CASE("datasets and runs left unfinished") {
  TempDir dir;
  {
    Store store(dir.str());
    wsmoe::server::DatasetRecord dataset;
    dataset.name = "d";
    dataset.outputs = 1;
    dataset.rows = 2;
    dataset.columns = {"a", "b"};
    dataset.csv = "a,b\n1,2\n3,4\n";
    CHECK(store.add_dataset(dataset));
    CHECK(!store.add_dataset(dataset));
    const auto queued = store.create_run(json::object(), std::nullopt);
    const auto running = store.create_run(json::object(), std::nullopt);
    store.mark_running(running);
    const auto done = store.create_run(json::object(), std::nullopt);
    store.end_run(done, RunStatus::cancelled, "", 0.0);
    (void)queued;
  }
  Store store(dir.str());
  CHECK(store.interrupt_unfinished() == 2);
  CHECK(store.count_runs(RunStatus::interrupted) == 2);
  CHECK(store.count_runs(RunStatus::cancelled) == 1);
  CHECK(store.interrupt_unfinished() == 0);
  CHECK(store.dataset_csv("d") == "a,b\n1,2\n3,4\n");
  const auto listed = store.datasets();
  REQUIRE(listed.size() == 1);
  CHECK(listed[0].columns == std::vector<std::string>{"a", "b"});
  CHECK(listed[0].bytes == 12);
  CHECK(listed[0].csv.empty());
  CHECK(store.delete_dataset("d"));
  CHECK(!store.dataset("d", false));
}
