// GET /api/runs/{id}/events: resumable with Last-Event-ID, every point once and
// in order even for a client whose queue overflows, heartbeats, and the cap on
// concurrent streams (503 beyond it).
#include <atomic>

#include "server_fixture.hpp"

using namespace wsmoe::test;

namespace {

std::vector<std::int64_t> curve_ids(const std::vector<SseEvent>& events) {
  std::vector<std::int64_t> ids;
  for (const auto& e : named(events, "curve")) ids.push_back(std::stoll(e.id));
  return ids;
}

/// 1, 2, …, n
std::vector<std::int64_t> one_to(std::int64_t n) {
  std::vector<std::int64_t> ids;
  for (std::int64_t i = 1; i <= n; ++i) ids.push_back(i);
  return ids;
}

std::int64_t point_count(httplib::Client& client, std::int64_t id) {
  return static_cast<std::int64_t>(
      body_of(client.Get("/api/runs/" + std::to_string(id) + "/curves")).at("points").size());
}

}  // namespace

TEST_CASE("Last-Event-ID resumes after that point, for a finished and a running run") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();

  const std::int64_t done = start_run(client, {{"trials", 2}, {"days", 2}});
  wait_until_finished(client, done);
  const std::int64_t total = point_count(client, done);
  REQUIRE(total > 10);
  const StreamResult full = read_events(server.port(), done);
  CHECK(curve_ids(full.events) == one_to(total));
  CHECK(named(full.events, "model").size() == 2);  // each trial's final model
  CHECK(full.events.back().name == "status");

  const StreamResult resumed = read_events(server.port(), done, {{"Last-Event-ID", "7"}});
  const auto ids = curve_ids(resumed.events);
  REQUIRE(!ids.empty());
  CHECK(ids.front() == 8);
  CHECK(ids.back() == total);
  CHECK(ids.size() == static_cast<std::size_t>(total - 7));
  CHECK(json::parse(resumed.events.back().data).at("status") == "finished");

  // Running: disconnect after a few points, reconnect with the last id: no gap, no repeat.
  const std::int64_t running = start_run(client, slow_config());
  const StreamResult head = read_events(server.port(), running, {}, [](const std::vector<SseEvent>& events) {
    return named(events, "curve").size() >= 3;
  });
  const auto first_ids = curve_ids(head.events);
  REQUIRE(first_ids.size() >= 3);
  std::atomic<bool> cancelled{false};
  std::thread cancel([&] {
    REQUIRE(eventually([&] { return point_count(client, running) > first_ids.back() + 5; }));
    httplib::Client other = server.client();
    CHECK(other.Post("/api/runs/" + std::to_string(running) + "/cancel")->status == 202);
    cancelled = true;
  });
  const StreamResult rest =
      read_events(server.port(), running, {{"Last-Event-ID", std::to_string(first_ids.back())}});
  cancel.join();
  std::vector<std::int64_t> all = first_ids;
  const auto rest_ids = curve_ids(rest.events);
  all.insert(all.end(), rest_ids.begin(), rest_ids.end());
  CHECK(all == one_to(point_count(client, running)));
  CHECK(json::parse(rest.events.back().data).at("status") == "cancelled");
}

TEST_CASE("a client whose queue overflows still gets every point once, in order") {
  TempDir dir;
  auto options = test_options(dir.str());
  options.events.client_queue = 4;  // bursts of a batch overflow it at once
  TestServer server(options);
  httplib::Client client = server.client();
  const std::int64_t id = start_run(client, {{"trials", 2}, {"days", 20}});
  const StreamResult stream = read_events(server.port(), id);
  wait_until_finished(client, id);
  CHECK(curve_ids(stream.events) == one_to(point_count(client, id)));
  CHECK(json::parse(stream.events.back().data).at("status") == "finished");
}

TEST_CASE("heartbeats on an idle stream; the cap on concurrent streams") {
  TempDir dir;
  auto options = test_options(dir.str());
  options.events.max_streams = 2;
  TestServer server(options);
  httplib::Client client = server.client();
  const std::int64_t running = start_run(client, slow_config());
  const std::int64_t queued = start_run(client, {{"trials", 1}});  // waits behind the slow run: an idle stream

  std::atomic<bool> release{false};
  std::atomic<int> open{0};
  StreamResult idle;
  std::vector<std::thread> holders;
  holders.emplace_back([&] {
    idle = read_events(server.port(), queued, {}, [&](const std::vector<SseEvent>&) {
      return release.load();
    });
  });
  holders.emplace_back([&] {
    read_events(server.port(), running, {}, [&](const std::vector<SseEvent>& events) {
      if (!events.empty() && events.size() < 2) ++open;
      return release.load();
    });
  });
  REQUIRE(eventually([&] { return body_of(client.Get("/api/health")).at("event_streams") == 2; }));

  const auto refused = client.Get("/api/runs/" + std::to_string(running) + "/events");
  REQUIRE(refused);
  CHECK(refused->status == 503);
  CHECK(json::parse(refused->body).at("error").get<std::string>().find("streams") != std::string::npos);

  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // a few heartbeats of 300 ms
  release = true;
  for (auto& holder : holders) holder.join();
  CHECK(idle.comments >= 2);
  REQUIRE(!idle.events.empty());
  CHECK(json::parse(idle.events.front().data).at("status") == "queued");

  // Closed streams free their places.
  REQUIRE(eventually([&] { return body_of(client.Get("/api/health")).at("event_streams") == 0; }));
  CHECK(client.Post("/api/runs/" + std::to_string(running) + "/cancel")->status == 202);
  const StreamResult after = read_events(server.port(), running);
  CHECK(after.status == 200);
  wait_until_finished(client, queued);
}
