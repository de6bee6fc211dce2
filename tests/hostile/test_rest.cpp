// Hostile requests over REST: the tables of cases/rest.json, config.json (POST /api/runs) and csv.json
// (POST /api/datasets), each answered with its status and, for an error, {"error", "field"} naming the
// field (a CSV's line and column too). Nothing a refused request carries is queued or stored.
#include "experiment/tasks.hpp"
#include "hostile_cases.hpp"
#include "server/server_fixture.hpp"

using namespace wsmoe::test;
using namespace wsmoe::hostile;

namespace {

constexpr const char* kToken = "hostile-token-5f1c0a";

/// Sends a request exactly as the case spells it (the path already URL-encoded).
httplib::Result send(httplib::Client& client, const std::string& method, const std::string& path,
                     const std::string& body, const std::string& content_type, const httplib::Headers& headers) {
  httplib::Request request;
  request.method = method;
  request.path = path;
  request.headers = headers;
  if (!content_type.empty()) request.set_header("Content-Type", content_type);
  request.body = body;
  return client.send(request);
}

httplib::Client raw_client(const TestServer& server) {
  httplib::Client client = server.client();
  client.set_url_encode(false);
  client.set_write_timeout(std::chrono::seconds(60));
  return client;
}

/// The runs a server holds.
std::int64_t total_runs(httplib::Client& client) {
  return body_of(client.Get("/api/runs")).at("total").get<std::int64_t>();
}

}  // namespace

TEST_CASE("every hostile request of rest.json is answered with its status and field") {
  TempDir dir, auth_dir;
  TestServer server(test_options(dir.str()));
  auto auth_options = test_options(auth_dir.str());
  auth_options.token = kToken;
  TestServer guarded(auth_options);
  httplib::Client open_client = raw_client(server), auth_client = raw_client(guarded);
  const std::int64_t run = start_run(open_client, {{"trials", 1}});
  wait_until_finished(open_client, run);
  const std::string run_text = std::to_string(run);

  const std::vector<json> cases = cases_of(read_table("rest.json"));
  CHECK(cases.size() >= 130);
  for (const json& c : cases) {
    INFO(describe(c));
    httplib::Client& client = c.value("auth", false) ? auth_client : open_client;
    const json request_headers = c.value("headers", json::object());
    httplib::Headers headers;
    for (const auto& [name, value] : request_headers.items()) headers.emplace(name, value.get<std::string>());
    const std::string body = c.contains("body") ? replace_all(text_of(c.at("body")), "{run}", run_text) : "";
    const auto result = send(client, c.at("method").get<std::string>(),
                             replace_all(c.at("path").get<std::string>(), "{run}", run_text), body,
                             c.value("type", std::string()), headers);
    REQUIRE(result);
    const int status = c.at("status").get<int>();
    if (status >= 400) {
      const std::string field = expect_error(result, status);
      CHECK(field == (c.at("field").is_null() ? "" : c.at("field").get<std::string>()));
      if (c.contains("message")) CHECK(contains(result->body, c.at("message").get<std::string>()));
    } else {
      CHECK(result->status == status);
    }
    const json present = c.value("present_headers", json::object()), absent = c.value("absent_headers", json::array());
    for (const auto& item : present.items())  // not a structured binding: CHECK_MESSAGE captures it
      CHECK_MESSAGE(contains(result->get_header_value(item.key()), item.value().get<std::string>()), item.key());
    for (const json& name : absent) CHECK_MESSAGE(!result->has_header(name.get<std::string>()), name);
  }
  CHECK(total_runs(open_client) == 1);  // none of them started a run
  CHECK(body_of(open_client.Get("/api/datasets")).size() == wsmoe::builtin_datasets().size());  // nor stored a dataset
}

TEST_CASE("every hostile config of config.json is a 400 at POST /api/runs naming its key") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = raw_client(server);
  int checked = 0;
  for (const json& c : cases_of(read_table("config.json"))) {
    if (!applies_to(c, "rest")) continue;
    INFO(describe(c));
    const auto result = client.Post("/api/runs", c.at("config").dump(), "application/json");
    const std::string field = expect_error(result, 400);
    // A document that is not an object: the request's body is at fault.
    const std::string expected = c.at("field").get<std::string>();
    CHECK(field == (c.at("config").is_object() ? expected : "body"));
    if (!expected.empty())
      CHECK(contains(json::parse(result->body).at("error").get<std::string>(), c.at("message").get<std::string>()));
    ++checked;
  }
  CHECK(checked >= 180);
  CHECK(total_runs(client) == 0);
}

TEST_CASE("every hostile CSV of csv.json is refused at upload with its line and column, or stored") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = raw_client(server);
  int index = 0, stored = 0;
  for (const json& c : cases_of(read_table("csv.json"))) {
    INFO(describe(c));
    const std::string name = "hostile" + std::to_string(index++);
    const auto result = client.Post("/api/datasets?name=" + name, text_of(c.at("csv")), "text/csv");
    REQUIRE(result);
    if (accepted(c)) {
      REQUIRE(result->status == 201);
      const json body = json::parse(result->body);
      CHECK(body.at("rows") == c.at("rows"));
      CHECK(body.at("columns") == c.at("columns"));
      ++stored;
      continue;
    }
    const bool too_large = contains(c.at("message").get<std::string>(), "larger than");
    CHECK(expect_error(result, too_large ? 413 : 400) == "body");
    if (too_large) continue;
    const json body = json::parse(result->body);
    const auto [line, column] = location_of(c);
    CHECK(body.at("line") == line);
    CHECK(body.at("column") == column);
    const std::string error = body.at("error").get<std::string>();
    CHECK(error.starts_with(located("upload '" + name + "'", c)));
    CHECK(contains(error, c.at("message").get<std::string>()));
  }
  CHECK(body_of(client.Get("/api/datasets")).size() == wsmoe::builtin_datasets().size() + static_cast<std::size_t>(stored));
}
