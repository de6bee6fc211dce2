// The executor's queue: runs wait their turn (max_concurrent_runs), a full
// queue answers 429, and several runs may run at once when allowed.
#include "server_fixture.hpp"

using namespace wsmoe::test;

TEST_CASE("with one run at a time the second run stays queued while the first runs") {
  TempDir dir;
  auto options = test_options(dir.str());
  options.executor.max_concurrent_runs = 1;
  options.executor.max_queue = 2;
  TestServer server(options);
  httplib::Client client = server.client();

  const std::int64_t first = start_run(client, slow_config());
  const std::int64_t second = start_run(client, {{"trials", 1}});
  wait_for_status(client, first, {"running"});
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const json waiting = get_run(client, second);
  CHECK(waiting.at("status") == "queued");
  CHECK(waiting.at("started").is_null());
  CHECK(waiting.at("progress").at("fraction") == 0.0);
  CHECK(body_of(client.Get("/api/health")).at("runs") == json{{"queued", 1}, {"running", 1}});

  // Two waiting is the limit here: the next one is a 429.
  start_run(client, {{"trials", 1}});
  const auto refused = client.Post("/api/runs", json{{"trials", 1}}.dump(), "application/json");
  REQUIRE(refused);
  CHECK(refused->status == 429);
  CHECK(json::parse(refused->body).at("error").get<std::string>().find("queue") != std::string::npos);

  CHECK(client.Post("/api/runs/" + std::to_string(first) + "/cancel")->status == 202);
  wait_until_finished(client, second);
  const json listed = body_of(client.Get("/api/runs?status=queued"));
  CHECK(listed.at("total").get<int>() <= 1);
}

TEST_CASE("two runs at a time") {
  TempDir dir;
  auto options = test_options(dir.str());
  options.executor.max_concurrent_runs = 2;
  TestServer server(options);
  httplib::Client client = server.client();
  const std::int64_t a = start_run(client, slow_config());
  const std::int64_t b = start_run(client, slow_config());
  wait_for_status(client, a, {"running"});
  wait_for_status(client, b, {"running"});
  CHECK(client.Post("/api/runs/" + std::to_string(a) + "/cancel")->status == 202);
  CHECK(client.Post("/api/runs/" + std::to_string(b) + "/cancel")->status == 202);
  wait_for_status(client, a, {"cancelled"});
  wait_for_status(client, b, {"cancelled"});
}
