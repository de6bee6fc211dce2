// The token: with one set, every /api route but /api/health needs
// `Authorization: Bearer <token>` (never from the URL); the static files need
// none. Without a token only loopback may be bound.
#include "server/router.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;

TEST_CASE("a token guards every /api route but health") {
  TempDir dir;
  auto options = test_options(dir.str());
  options.token = "s3cret-token";
  TestServer server(options);
  httplib::Client client = server.client();

  CHECK(client.Get("/api/health")->status == 200);
  for (const std::string path : {"/api/runs", "/api/datasets", "/api/presets", "/api/runs/1", "/api/nothing"}) {
    CAPTURE(path);
    const auto refused = client.Get(path);
    REQUIRE(refused);
    CHECK(refused->status == 401);
    CHECK(refused->get_header_value("WWW-Authenticate") == "Bearer");
    CHECK(json::parse(refused->body).contains("error"));
  }
  CHECK(client.Post("/api/runs", "{}", "application/json")->status == 401);
  CHECK(client.Get("/api/runs?token=s3cret-token")->status == 401);
  CHECK(client.Get("/api/runs?access_token=s3cret-token")->status == 401);
  CHECK(client.Get("/api/runs", {{"Authorization", "Bearer wrong"}})->status == 401);
  CHECK(client.Get("/api/runs", {{"Authorization", "Bearer s3cret-token-and-more"}})->status == 401);
  CHECK(client.Get("/api/runs", {{"Authorization", "Basic s3cret-token"}})->status == 401);
  CHECK(client.Get("/api/runs", {{"Authorization", "s3cret-token"}})->status == 401);

  client.set_bearer_token_auth("s3cret-token");
  CHECK(client.Get("/api/runs")->status == 200);
  CHECK(client.Get("/api/presets")->status == 200);
  CHECK(client.Get("/api/nothing")->status == 404);
  const std::int64_t id = start_run(client, {{"trials", 1}});
  wait_until_finished(client, id);
  const StreamResult stream = read_events(server.port(), id, {{"Authorization", "Bearer s3cret-token"}});
  CHECK(stream.status == 200);
  CHECK(read_events(server.port(), id).status == 401);

  // The dashboard's files need no token (it asks for one itself).
  httplib::Client anonymous = server.client();
  CHECK(anonymous.Get("/")->status != 401);
}

TEST_CASE("a host other than loopback needs a token") {
  using wsmoe::server::is_loopback_host;
  CHECK(is_loopback_host("127.0.0.1"));
  CHECK(is_loopback_host("127.1.2.3"));
  CHECK(is_loopback_host("localhost"));
  CHECK(is_loopback_host("::1"));
  CHECK(!is_loopback_host("0.0.0.0"));
  CHECK(!is_loopback_host("192.168.1.10"));
  CHECK(!is_loopback_host("::"));

  TempDir dir;
  auto options = test_options(dir.str());
  options.host = "0.0.0.0";
  CHECK_THROWS_AS(wsmoe::server::Server{options}, wsmoe::server::ServerConfigError);
  options.token = "t";
  CHECK_NOTHROW(wsmoe::server::Server{options});
}

TEST_CASE("constant-time token comparison") {
  using wsmoe::server::constant_time_equal;
  CHECK(constant_time_equal("abc", "abc"));
  CHECK(!constant_time_equal("abd", "abc"));
  CHECK(!constant_time_equal("ab", "abc"));
  CHECK(!constant_time_equal("abcd", "abc"));
  CHECK(!constant_time_equal("", "abc"));
}
