// POST /api/runs/{id}/cancel: a running run stops (cancelled), a queued one is
// cancelled at once, and anything else is a 409.
#include "server_fixture.hpp"

using namespace wsmoe::test;

TEST_CASE("cancelling a running run, a queued run and a finished run") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();

  const std::int64_t running = start_run(client, slow_config());
  const std::int64_t queued = start_run(client, slow_config());
  wait_for_status(client, running, {"running"});
  CHECK(get_run(client, queued).at("status") == "queued");

  // Queued: cancelled at once, with its final status on its stream.
  const auto dequeued = client.Post("/api/runs/" + std::to_string(queued) + "/cancel");
  REQUIRE(dequeued);
  CHECK(dequeued->status == 200);
  CHECK(json::parse(dequeued->body).at("status") == "cancelled");
  CHECK(get_run(client, queued).at("status") == "cancelled");
  const StreamResult queued_stream = read_events(server.port(), queued);
  REQUIRE(!queued_stream.events.empty());
  CHECK(json::parse(queued_stream.events.back().data).at("status") == "cancelled");

  // Running: asked to stop; the stream ends with `cancelled`.
  std::thread cancel([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    httplib::Client other = server.client();
    const auto stopping = other.Post("/api/runs/" + std::to_string(running) + "/cancel");
    REQUIRE(stopping);
    CHECK(stopping->status == 202);
  });
  const StreamResult stream = read_events(server.port(), running);
  cancel.join();
  REQUIRE(!stream.events.empty());
  CHECK(stream.events.back().name == "status");
  CHECK(json::parse(stream.events.back().data).at("status") == "cancelled");
  const json run = wait_for_status(client, running, {"cancelled"});
  CHECK(run.at("error").is_null());
  CHECK(!run.at("finished").is_null());
  // Its points so far are kept; its files do not exist.
  CHECK(!body_of(client.Get("/api/runs/" + std::to_string(running) + "/curves")).at("points").empty());
  CHECK(client.Get("/api/runs/" + std::to_string(running) + "/curves.csv")->status == 409);

  // Neither queued nor running: 409, in the error shape.
  const auto again = client.Post("/api/runs/" + std::to_string(running) + "/cancel");
  CHECK(again->status == 409);
  const json error = json::parse(again->body);
  CHECK(error.at("error").get<std::string>().find("cancelled") != std::string::npos);
  CHECK(error.contains("field"));
  CHECK(client.Post("/api/runs/999/cancel")->status == 404);

  // The server goes on serving.
  const std::int64_t next = start_run(client, {{"trials", 1}});
  wait_until_finished(client, next);
}
