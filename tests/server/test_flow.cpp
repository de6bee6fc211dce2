// The full flow over REST: start a run, follow its event stream to the end,
// read it back, its curves, its model, predictions and every output file.
#include <algorithm>
#include <thread>

#include "experiment/outputs.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;

TEST_CASE("a run from POST to its files, followed through its event stream") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();

  const std::int64_t id = start_run(client, {{"trials", 2}, {"days", 2}});
  const StreamResult stream = read_events(server.port(), id);
  CHECK(stream.status == 200);
  CHECK(stream.content_type == "text/event-stream");

  // Curve events: ids = seq, 1, 2, 3, … in order, with the columns of curves.csv.
  const auto curves = named(stream.events, "curve");
  REQUIRE(!curves.empty());
  for (std::size_t i = 0; i < curves.size(); ++i) {
    CHECK(curves[i].id == std::to_string(i + 1));
    const json point = json::parse(curves[i].data);
    CHECK(point.at("seq") == static_cast<std::int64_t>(i + 1));
    for (const char* key : {"trial", "step", "day", "phase", "iteration", "model_size", "ll", "rmse", "accepted"})
      CHECK(point.contains(key));
  }
  // The stream ends after the final status event.
  REQUIRE(!stream.events.empty());
  const SseEvent& last = stream.events.back();
  CHECK(last.name == "status");
  const json final_status = json::parse(last.data);
  CHECK(final_status.at("id") == id);
  CHECK(final_status.at("status") == "finished");
  CHECK(final_status.at("error").is_null());
  CHECK(!named(stream.events, "model").empty());
  for (const auto& e : named(stream.events, "model")) {
    const json model = json::parse(e.data);
    CHECK(model.contains("trial"));
    CHECK(model.at("model").contains("gates"));
    CHECK(model.at("model").contains("experts"));
  }

  const json run = wait_until_finished(client, id);
  CHECK(run.at("config").at("trials") == 2);
  CHECK(run.at("config").at("days") == 2);
  CHECK(run.at("progress").at("fraction") == 1.0);
  CHECK(run.at("error").is_null());
  CHECK(!run.at("created").is_null());
  CHECK(!run.at("started").is_null());
  CHECK(!run.at("finished").is_null());
  CHECK(run.at("summary").at("trials") == 2);
  CHECK(run.at("trials").size() == 2);

  // The polling twin of the stream: the same points.
  const json polled = body_of(client.Get("/api/runs/" + std::to_string(id) + "/curves?after=0"));
  CHECK(polled.at("points").size() == curves.size());
  CHECK(polled.at("last_seq") == static_cast<std::int64_t>(curves.size()));
  const json tail = body_of(client.Get("/api/runs/" + std::to_string(id) + "/curves?after=3&limit=2"));
  CHECK(tail.at("points").size() == 2);
  CHECK(tail.at("points")[0].at("seq") == 4);
  CHECK(tail.at("more") == true);

  // Every output file.
  for (const std::string& name : wsmoe::run_file_names()) {
    const auto file = client.Get("/api/runs/" + std::to_string(id) + "/" + name);
    REQUIRE(file);
    CHECK(file->status == 200);
    CHECK(!file->body.empty());
    CHECK(file->get_header_value("Content-Type") ==
          (name.ends_with(".json") ? "application/json" : "text/csv; charset=utf-8"));
  }
  const auto curves_csv = client.Get("/api/runs/" + std::to_string(id) + "/curves.csv");
  CHECK(std::count(curves_csv->body.begin(), curves_csv->body.end(), '\n') ==
        static_cast<std::ptrdiff_t>(curves.size()) + 1);

  // The model of a trial, and predictions with it.
  const json model = body_of(client.Get("/api/runs/" + std::to_string(id) + "/model?trial=1"));
  CHECK(model.at("input_dim") == 1);
  CHECK(model.at("gates").size() == model.at("experts").size());
  const json best = body_of(client.Get("/api/runs/" + std::to_string(id) + "/model"));
  CHECK(best == json::parse(client.Get("/api/runs/" + std::to_string(id) + "/model.json")->body));
  const auto predicted = client.Post("/api/runs/" + std::to_string(id) + "/predict",
                                     json{{"trial", 0}, {"x", {{1.0}, {2.0}, {3.0}}}}.dump(), "application/json");
  REQUIRE(predicted);
  CHECK(predicted->status == 200);
  const json y = json::parse(predicted->body).at("y");
  REQUIRE(y.size() == 3);
  CHECK(std::abs(y[0][0].get<double>() - std::sin(1.0)) < 0.3);

  // Listed, newest first.
  const std::int64_t second = start_run(client, {{"trials", 1}, {"days", 1}});
  wait_until_finished(client, second);
  const json list = body_of(client.Get("/api/runs?limit=10"));
  CHECK(list.at("total") == 2);
  REQUIRE(list.at("runs").size() == 2);
  CHECK(list.at("runs")[0].at("id") == second);
  CHECK(list.at("runs")[1].at("id") == id);
  const json page = body_of(client.Get("/api/runs?limit=1&offset=1&status=finished"));
  REQUIRE(page.at("runs").size() == 1);
  CHECK(page.at("runs")[0].at("id") == id);
}

TEST_CASE("while a run runs: progress, live model and predictions") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const std::int64_t id = start_run(client, slow_config());
  const std::string path = "/api/runs/" + std::to_string(id);

  json run;
  REQUIRE(eventually([&] {
    run = get_run(client, id);
    return run.at("status") == "running" && !run.at("progress").at("trials").empty() &&
           client.Get(path + "/model?trial=0")->status == 200;
  }));
  const json& trial = run.at("progress").at("trials")[0];
  CHECK(trial.at("trial") == 0);
  CHECK(trial.at("day").get<int>() >= 1);
  CHECK(trial.contains("phase"));
  CHECK(run.at("progress").at("fraction").get<double>() < 1.0);
  CHECK(!run.contains("summary"));

  const json live = body_of(client.Get(path + "/model?trial=0"));
  CHECK(live.at("gates").size() >= 1);
  const auto predicted = client.Post(path + "/predict", R"({"x": [[1.5]]})", "application/json");
  CHECK(predicted->status == 200);
  CHECK(json::parse(predicted->body).at("y").size() == 1);

  // Files only once it has finished.
  const auto file = client.Get(path + "/summary.csv");
  CHECK(file->status == 409);

  // The stream of a running run starts with its status and progress.
  const StreamResult head = read_events(server.port(), id, {}, [](const std::vector<SseEvent>& events) {
    return std::any_of(events.begin(), events.end(), [](const SseEvent& e) { return e.name == "curve"; });
  });
  REQUIRE(head.events.size() >= 2);
  CHECK(head.events[0].name == "status");
  CHECK(json::parse(head.events[0].data).at("status") == "running");
  CHECK(head.events[1].name == "progress");

  CHECK(client.Post(path + "/cancel")->status == 202);
  const json ended = wait_for_status(client, id, {"cancelled"});
  CHECK(ended.at("progress").at("trials").empty());
}
