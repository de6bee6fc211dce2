// DELETE /api/runs/{id}: 204, cancelling a queued or running run first; the
// run and everything it owns are gone.
#include "server_fixture.hpp"

using namespace wsmoe::test;

TEST_CASE("deleting a finished, a running and a queued run") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();

  const std::int64_t finished = start_run(client, {{"trials", 1}});
  wait_until_finished(client, finished);
  const std::string path = "/api/runs/" + std::to_string(finished);
  const auto deleted = client.Delete(path);
  REQUIRE(deleted);
  CHECK(deleted->status == 204);
  CHECK(deleted->body.empty());
  CHECK(client.Get(path)->status == 404);
  CHECK(client.Get(path + "/curves")->status == 404);
  CHECK(client.Get(path + "/summary.csv")->status == 404);
  CHECK(client.Delete(path)->status == 404);

  const std::int64_t running = start_run(client, slow_config());
  const std::int64_t queued = start_run(client, slow_config());
  wait_for_status(client, running, {"running"});
  CHECK(client.Delete("/api/runs/" + std::to_string(queued))->status == 204);
  CHECK(client.Get("/api/runs/" + std::to_string(queued))->status == 404);
  CHECK(client.Delete("/api/runs/" + std::to_string(running))->status == 204);
  CHECK(client.Get("/api/runs/" + std::to_string(running))->status == 404);
  CHECK(body_of(client.Get("/api/runs")).at("total") == 0);

  // Ids are not reused.
  const std::int64_t next = start_run(client, {{"trials", 1}});
  CHECK(next > queued);
  wait_until_finished(client, next);
}
