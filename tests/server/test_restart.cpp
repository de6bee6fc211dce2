// Persistence across a restart: stop the server while a run runs and another
// waits, start a new server on the same data folder: the finished run is
// intact (byte-identical files, curves, models), the others are interrupted
// and can be retried. One server per data folder at a time.
#include "experiment/outputs.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;

TEST_CASE("a restart keeps finished runs and marks unfinished ones interrupted") {
  TempDir dir;
  std::int64_t finished = 0, running = 0, queued = 0;
  std::map<std::string, std::string> files;
  json finished_run, curves;
  {
    TestServer server(test_options(dir.str()));
    httplib::Client client = server.client();
    const auto upload = client.Post("/api/datasets?name=line", "x,y\n0,0\n1,1\n2,2\n3,3\n", "text/csv");
    REQUIRE(upload->status == 201);
    finished = start_run(client, {{"trials", 2}, {"days", 2}});
    finished_run = wait_until_finished(client, finished);
    for (const std::string& name : wsmoe::run_file_names())
      files[name] = client.Get("/api/runs/" + std::to_string(finished) + "/" + name)->body;
    curves = body_of(client.Get("/api/runs/" + std::to_string(finished) + "/curves"));

    running = start_run(client, slow_config());
    queued = start_run(client, slow_config());
    wait_for_status(client, running, {"running"});
    REQUIRE(eventually([&] {
      return !body_of(client.Get("/api/runs/" + std::to_string(running) + "/curves")).at("points").empty();
    }));
    // A second server on the same folder is refused while this one holds it.
    CHECK_THROWS_AS(wsmoe::server::Server{test_options(dir.str())}, wsmoe::server::ServerConfigError);
    server.stop();
  }

  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const json again = get_run(client, finished);
  CHECK(again == finished_run);
  for (const auto& file : files) {
    const std::string& name = file.first;  // not a structured binding: CAPTURE captures it (clang 14)
    const std::string& content = file.second;
    CAPTURE(name);
    CHECK(client.Get("/api/runs/" + std::to_string(finished) + "/" + name)->body == content);
  }
  CHECK(body_of(client.Get("/api/runs/" + std::to_string(finished) + "/curves")) == curves);
  CHECK(client.Get("/api/runs/" + std::to_string(finished) + "/model?trial=1")->status == 200);

  const json interrupted = get_run(client, running);
  CHECK(interrupted.at("status") == "interrupted");
  CHECK(interrupted.at("progress").at("trials").empty());
  CHECK(!body_of(client.Get("/api/runs/" + std::to_string(running) + "/curves")).at("points").empty());
  CHECK(get_run(client, queued).at("status") == "interrupted");
  // The stream of an interrupted run ends with its status.
  const StreamResult stream = read_events(server.port(), running);
  REQUIRE(!stream.events.empty());
  CHECK(json::parse(stream.events.back().data).at("status") == "interrupted");

  CHECK(body_of(client.Get("/api/datasets/line")).at("rows") == 4);

  const auto retried = client.Post("/api/runs/" + std::to_string(queued) + "/retry");
  REQUIRE(retried->status == 202);
  const std::int64_t copy = json::parse(retried->body).at("id").get<std::int64_t>();
  CHECK(copy > queued);
  wait_for_status(client, copy, {"running"});
  CHECK(client.Post("/api/runs/" + std::to_string(copy) + "/cancel")->status == 202);
  wait_for_status(client, copy, {"cancelled"});
}
