// Every error answer is JSON {"error": message, "field": path or null} with the
// status docs/api.md names: 409 and 413 (with small limits) here, and that a CSV's error carries its
// line and column whichever route met it; 400, 401, 404 and 405 in the hostile-input tables
// (tests/hostile), 429 in test_queue, 503 in test_events.
#include "server_fixture.hpp"

using namespace wsmoe::test;

TEST_CASE("error statuses and shapes") {
  TempDir dir;
  auto options = test_options(dir.str());
  options.api.max_body_bytes = 4096;
  options.api.max_upload_bytes = 8192;
  TestServer server(options);
  httplib::Client client = server.client();
  const auto post = [&](const std::string& path, const std::string& body) {
    return client.Post(path, body, "application/json");
  };

  SUBCASE("409: state conflicts") {
    const std::int64_t running = start_run(client, slow_config());
    wait_for_status(client, running, {"running"});
    const std::string run = "/api/runs/" + std::to_string(running);
    expect_error(client.Get(run + "/trials.csv"), 409);
    expect_error(client.Post(run + "/retry"), 409);
    CHECK(expect_error(post("/api/runs", json{{"init_model", {{"run", running}}}}.dump()), 409) == "init_model.run");
    CHECK(expect_error(client.Delete("/api/datasets/sine"), 409) == "name");
    CHECK(expect_error(client.Post("/api/datasets?name=nelson", "a,b\n1,2\n", "text/csv"), 409) == "name");
    CHECK(client.Post(run + "/cancel")->status == 202);
    wait_for_status(client, running, {"cancelled"});
    expect_error(client.Post(run + "/cancel"), 409);
    expect_error(client.Get(run + "/model.json"), 409);
  }
  SUBCASE("400: a CSV's error names its field, line and column at every route") {
    const auto csv_error = [](const httplib::Result& result, const std::string& field, int line, int column) {
      CHECK(expect_error(result, 400) == field);
      const json body = json::parse(result->body);
      CHECK(body.at("line") == line);
      CHECK(body.at("column") == column);
    };
    csv_error(client.Post("/api/datasets?name=ragged", "a,b\n1,2\n3\n", "text/csv"), "body", 3, 2);
    csv_error(client.Post("/api/datasets?name=wide&outputs=2", "a,b\n1,2\n", "text/csv"), "outputs", 0, 0);
    const json nelson_outputs = {{"dataset", {{"name", "nelson"}, {"outputs", 3}}}};
    csv_error(post("/api/runs", nelson_outputs.dump()), "dataset", 0, 0);
    csv_error(post("/api/runs", json{{"dataset", {{"name", "sine"}, {"test", "nelson"}}}}.dump()), "dataset", 1, 0);
    csv_error(post("/api/sweeps", json{{"config", nelson_outputs}, {"grid", {{"days", {1}}}}}.dump()),
              "config.dataset", 0, 0);
  }
  SUBCASE("413: bodies over the limits") {
    const std::string big_json = R"({"seed": 1, "pad": ")" + std::string(5000, 'x') + R"("})";
    CHECK(expect_error(post("/api/runs", big_json), 413) == "body");
    std::string csv = "x,y\n";
    while (csv.size() <= 8192) csv += "1,2\n";
    CHECK(expect_error(client.Post("/api/datasets?name=big", csv, "text/csv"), 413) == "body");
    // Beyond every limit httplib refuses it itself, still in our shape.
    expect_error(client.Post("/api/datasets?name=huge", std::string(20000, 'a'), "text/csv"), 413);
  }
}
