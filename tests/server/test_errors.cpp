// Every error answer is JSON {"error": message, "field": path or null} with the
// status DESIGN.md §8 names: 400, 404, 405, 409, 413 here; 401 in test_auth,
// 429 in test_queue, 503 in test_events.
#include "server_fixture.hpp"

using namespace wsmoe::test;

namespace {

/// CHECKs the status and the error shape; returns the error's field (empty for null).
std::string expect_error(const httplib::Result& result, int status) {
  REQUIRE(result);
  INFO(result->body);
  CHECK(result->status == status);
  CHECK(result->get_header_value("Content-Type") == "application/json");
  const json body = json::parse(result->body);
  CHECK(body.at("error").is_string());
  CHECK(!body.at("error").get<std::string>().empty());
  REQUIRE(body.contains("field"));
  CHECK((body.at("field").is_null() || body.at("field").is_string()));
  return body.at("field").is_null() ? "" : body.at("field").get<std::string>();
}

}  // namespace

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

  SUBCASE("400: bodies and configs") {
    CHECK(expect_error(post("/api/runs", "{not json"), 400) == "body");
    CHECK(expect_error(post("/api/runs", "[1, 2]"), 400) == "body");
    CHECK(expect_error(post("/api/runs", R"({"trials": 0})"), 400) == "trials");
    CHECK(expect_error(post("/api/runs", R"({"online": {"windw": 3}})"), 400) == "online.windw");
    CHECK(expect_error(post("/api/runs", R"({"dataset": {"path": "/etc/passwd"}})"), 400) == "dataset.path");
    CHECK(expect_error(post("/api/runs", R"({"dataset": "no-such-data"})"), 400) == "dataset.name");
    CHECK(expect_error(post("/api/runs", R"({"dataset": {"name": "nelson", "outputs": 3}})"), 400) == "dataset");
    // Keys that only the data can check are still answered at submission, not as a failed run.
    CHECK(expect_error(post("/api/runs", R"({"dataset": "nelson", "days": 500})"), 400) == "days");
    CHECK(expect_error(post("/api/runs", R"({"dataset": "nelson", "split_column": 2})"), 400) == "split_column");
    CHECK(expect_error(post("/api/runs", R"({"method": "em", "em": {"experts": 600}})"), 400) == "em.experts");
    CHECK(expect_error(post("/api/runs", R"({"init_model": "model.json"})"), 400) == "init_model");
    CHECK(expect_error(post("/api/runs", R"({"init_model": {"run": 77}})"), 400) == "init_model.run");
    CHECK(body_of(client.Get("/api/runs")).at("total") == 0);  // nothing was queued
  }
  SUBCASE("400: query parameters and headers") {
    CHECK(expect_error(client.Get("/api/runs?limit=0"), 400) == "limit");
    CHECK(expect_error(client.Get("/api/runs?limit=abc"), 400) == "limit");
    CHECK(expect_error(client.Get("/api/runs?offset=-1"), 400) == "offset");
    CHECK(expect_error(client.Get("/api/runs?status=done"), 400) == "status");
    const std::int64_t id = start_run(client, {{"trials", 1}});
    wait_until_finished(client, id);
    const std::string run = "/api/runs/" + std::to_string(id);
    CHECK(expect_error(client.Get(run + "/curves?after=x"), 400) == "after");
    CHECK(expect_error(client.Get(run + "/model?trial=5"), 400) == "trial");
    CHECK(expect_error(client.Get(run + "/events", {{"Last-Event-ID", "abc"}}), 400) == "Last-Event-ID");
    CHECK(expect_error(post(run + "/predict", R"({"x": [[1, 2]]})"), 400) == "x[0]");
    CHECK(expect_error(post(run + "/predict", R"({"x": [["a"]]})"), 400) == "x[0][0]");
    CHECK(expect_error(post(run + "/predict", R"({"x": 3})"), 400) == "x");
    CHECK(expect_error(post(run + "/predict", R"({"trial": 0})"), 400) == "x");
    CHECK(expect_error(post(run + "/predict", R"({"x": [[1]], "y": 2})"), 400) == "y");
    CHECK(expect_error(post(run + "/predict", R"({"trial": -1, "x": [[1]]})"), 400) == "trial");
  }
  SUBCASE("404: routes, runs, datasets, files") {
    CHECK(expect_error(client.Get("/api/nothing"), 404).empty());
    CHECK(expect_error(client.Get("/api"), 404).empty());
    CHECK(expect_error(client.Get("/api/runs/12"), 404).empty());
    CHECK(expect_error(client.Get("/api/runs/abc"), 404).empty());
    CHECK(expect_error(client.Get("/api/runs/99999999999999999999999"), 404).empty());
    CHECK(expect_error(client.Get("/api/runs/1/secrets.csv"), 404).empty());
    CHECK(expect_error(client.Get("/api/runs/1/events"), 404).empty());
    CHECK(expect_error(client.Get("/api/datasets/none"), 404).empty());
    CHECK(expect_error(client.Delete("/api/datasets/none"), 404).empty());
  }
  SUBCASE("405: a known path with another method") {
    const auto put = client.Put("/api/runs", "{}", "application/json");
    expect_error(put, 405);
    CHECK(put->get_header_value("Allow").find("POST") != std::string::npos);
    expect_error(client.Delete("/api/health"), 405);
    expect_error(client.Post("/api/presets", "", "application/json"), 405);
    expect_error(client.Get("/api/runs/1/cancel"), 405);
    expect_error(client.Patch("/api/datasets/sine", "", "text/plain"), 405);
  }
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
