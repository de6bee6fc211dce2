// GET /api/summary/fields: the summary's field table as the dashboard builds its summary table and metric
// menus from it; the dashboard's unit tests read the same list from a committed copy, checked here.
#include <fstream>
#include <sstream>

#include "experiment/summary_fields.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;

TEST_CASE("GET /api/summary/fields serves the summary's fields, behind the token like every /api route") {
  TempDir dir;
  auto options = test_options(dir.str());
  options.token = "fields-token";
  TestServer server(options);
  httplib::Client client = server.client();
  const httplib::Headers auth{{"Authorization", "Bearer fields-token"}};
  CHECK(client.Get("/api/summary/fields")->status == 401);
  const auto answer = client.Get("/api/summary/fields", auth);
  REQUIRE(answer);
  CHECK(answer->status == 200);
  CHECK(answer->get_header_value("Content-Type").starts_with("application/json"));
  const json list = json::parse(answer->body);
  CHECK(list == wsmoe::summary_fields_json());
  CHECK(client.Post("/api/summary/fields", auth, "", "application/json")->status == 405);
}

TEST_CASE("the dashboard's unit tests use the served list as it is") {
  std::ifstream in("frontend/test/fixtures/summary-fields.json");
  REQUIRE_MESSAGE(in, "run from the repository root");
  std::ostringstream text;
  text << in.rdbuf();
  CHECK_MESSAGE(json::parse(text.str()) == wsmoe::summary_fields_json(),
                "frontend/test/fixtures/summary-fields.json differs from the table: "
                "write summary_fields_json().dump(2) into it");
}
