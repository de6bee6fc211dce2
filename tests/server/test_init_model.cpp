// A run started from another run's model: init_model {"run": id, "trial": T}
// names a finished run; the new run starts from that trial's final model, as
// `wsmoe run --init-model` does with the same model.json.
#include "experiment/config_json.hpp"
#include "experiment/outputs.hpp"
#include "experiment/runner.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;

TEST_CASE("init_model: a finished run's trial as the starting model") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();

  const std::int64_t source = start_run(client, {{"trials", 2}, {"days", 2}});
  wait_until_finished(client, source);
  const json model = body_of(client.Get("/api/runs/" + std::to_string(source) + "/model?trial=1"));

  const json config = {{"trials", 1}, {"days", 1}, {"seed", 3}, {"init_model", {{"run", source}, {"trial", 1}}}};
  const std::int64_t id = start_run(client, config);
  const json run = wait_until_finished(client, id);
  CHECK(run.at("config").at("init_model") == json{{"run", source}, {"trial", 1}});

  // The same as running locally from that model.
  json local_config = config;
  local_config.erase("init_model");
  wsmoe::RunOptions options;
  options.init_model = wsmoe::model_from_json(model, 200.0);
  const wsmoe::RunResult local =
      wsmoe::run_experiment(wsmoe::parse_config(local_config, wsmoe::ConfigSource::cli), options);
  CHECK(client.Get("/api/runs/" + std::to_string(id) + "/curves.csv")->body == wsmoe::run_file(local, "curves.csv"));
  CHECK(client.Get("/api/runs/" + std::to_string(id) + "/model.json")->body == wsmoe::run_file(local, "model.json"));
  // The first curve point starts from the loaded experts, not from one.
  const json first = body_of(client.Get("/api/runs/" + std::to_string(id) + "/curves?limit=1")).at("points").at(0);
  CHECK(first.at("model_size").get<int>() >= static_cast<int>(model.at("experts").size()));

  // A trial the source does not have.
  const auto missing = client.Post(
      "/api/runs", json{{"init_model", {{"run", source}, {"trial", 5}}}}.dump(), "application/json");
  CHECK(missing->status == 400);
  CHECK(json::parse(missing->body).at("field") == "init_model.trial");
}
