// POST /api/runs/{id}/retry: a failed, cancelled or interrupted run starts
// again as a new run with the same config; other states are a 409.
#include "server_fixture.hpp"

using namespace wsmoe::test;

TEST_CASE("retrying a cancelled run and a failed run; a finished run cannot be retried") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();

  // Cancelled → retried with the same config, a new id.
  json config = {{"trials", 1}, {"days", 3}, {"seed", 5}};
  const std::int64_t first = start_run(client, slow_config());
  const std::int64_t quick = start_run(client, config);
  CHECK(client.Post("/api/runs/" + std::to_string(quick) + "/cancel")->status == 200);
  const auto retried = client.Post("/api/runs/" + std::to_string(quick) + "/retry");
  REQUIRE(retried);
  CHECK(retried->status == 202);
  const json answer = json::parse(retried->body);
  const std::int64_t copy = answer.at("id").get<std::int64_t>();
  CHECK(copy != quick);
  CHECK(answer.at("retry_of") == quick);
  CHECK(client.Post("/api/runs/" + std::to_string(first) + "/cancel")->status == 202);
  const json done = wait_until_finished(client, copy);
  CHECK(done.at("retry_of") == quick);
  CHECK(done.at("config") == get_run(client, quick).at("config"));

  // Finished (and running or queued): 409.
  const auto again = client.Post("/api/runs/" + std::to_string(copy) + "/retry");
  CHECK(again->status == 409);
  CHECK(json::parse(again->body).at("error").get<std::string>().find("finished") != std::string::npos);

  // Failed: a night with online learning off and no starting model has nothing to work on, which only
  // the runner finds; the retry fails the same way.
  const std::int64_t failing = start_run(client, {{"trials", 1}, {"online", {{"enabled", false}}}});
  const json failed = wait_for_status(client, failing, {"failed"});
  CHECK(failed.at("error").get<std::string>().find("online learning is off") != std::string::npos);
  const auto retry_failed = client.Post("/api/runs/" + std::to_string(failing) + "/retry");
  CHECK(retry_failed->status == 202);
  wait_for_status(client, json::parse(retry_failed->body).at("id").get<std::int64_t>(), {"failed"});
  CHECK(client.Post("/api/runs/12345/retry")->status == 404);
}
