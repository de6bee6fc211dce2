// /api/datasets: built-ins, uploads (validated like the CLI's loader), their
// points, deletion, and runs on an uploaded dataset.
#include "experiment/tasks.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;

namespace {

/// y = 2x + 1 and z = −x on 40 points: two outputs.
std::string two_output_csv() {
  std::string csv = "x,y,z\n";
  for (int i = 0; i < 40; ++i) {
    const double x = i / 10.0;
    csv += std::to_string(x) + "," + std::to_string(2 * x + 1) + "," + std::to_string(-x) + "\n";
  }
  return csv;
}

}  // namespace

TEST_CASE("built-in datasets") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const json list = body_of(client.Get("/api/datasets"));
  REQUIRE(list.size() == 6);
  std::vector<std::string> names;
  for (const json& builtin : list) names.push_back(builtin.at("name"));
  CHECK(names == std::vector<std::string>{"sine", "nelson", "cross", "arm2", "arm3", "d8"});
  CHECK(list[0].at("name") == "sine");
  CHECK(list[0].at("builtin") == true);
  CHECK(list[0].at("rows") == 560);
  CHECK(list[1].at("name") == "nelson");
  CHECK(list[1].at("columns") == json{"time_weeks", "temperature_c", "breakdown_kv"});
  // Each built-in's title and description come from the task table, for the dashboard's menu.
  for (const json& builtin : list) {
    const wsmoe::BuiltinTask& task = wsmoe::builtin_task(builtin.at("name").get<std::string>());
    CHECK(builtin.at("title") == task.title);
    CHECK(builtin.at("description") == task.description);
    CHECK(!builtin.contains("error"));
    if (task.generate != nullptr) {
      CHECK(builtin.at("outputs") == task.output_names.size());
      CHECK(builtin.at("rows") == task.train_rows);
    }
  }
  CHECK(list[0].at("title") == "sine — sin(x) + noise (thesis §6)");
  const json arm2 = body_of(client.Get("/api/datasets/arm2"));  // two outputs without being told
  CHECK(arm2.at("output_names") == json{"tau1", "tau2"});
  CHECK(arm2.at("train").at("targets").size() == 2000);
  CHECK(arm2.at("train").at("targets")[0].size() == 2);
  CHECK(arm2.at("test").at("targets").size() == 1000);

  const json sine = body_of(client.Get("/api/datasets/sine"));
  CHECK(sine.at("seed") == 1);
  CHECK(sine.at("train").at("inputs").size() == 560);
  CHECK(sine.at("test").at("inputs").size() == 200);
  const json other = body_of(client.Get("/api/datasets/sine?seed=2"));
  CHECK(other.at("train").at("inputs") != sine.at("train").at("inputs"));
  CHECK(other.at("test") == sine.at("test"));
  const json nelson = body_of(client.Get("/api/datasets/nelson"));
  CHECK(nelson.at("train").at("inputs")[0].size() == 2);
  CHECK(nelson.at("input_names") == json{"time_weeks", "temperature_c"});
  CHECK(client.Delete("/api/datasets/nelson")->status == 409);
}

TEST_CASE("uploading, listing, reading and deleting a dataset") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();

  const auto created = client.Post("/api/datasets?name=lines.v1&outputs=2", two_output_csv(), "text/csv");
  REQUIRE(created);
  INFO(created->body);
  CHECK(created->status == 201);
  const json description = json::parse(created->body);
  CHECK(description.at("name") == "lines.v1");
  CHECK(description.at("outputs") == 2);
  CHECK(description.at("rows") == 40);
  CHECK(description.at("columns") == json{"x", "y", "z"});
  CHECK(description.at("builtin") == false);

  CHECK(client.Post("/api/datasets?name=lines.v1&outputs=2", two_output_csv(), "text/csv")->status == 409);
  const json list = body_of(client.Get("/api/datasets"));
  REQUIRE(list.size() == 7);
  CHECK(list[6].at("name") == "lines.v1");

  const json points = body_of(client.Get("/api/datasets/lines.v1"));
  CHECK(points.at("output_names") == json{"y", "z"});
  CHECK(points.at("train").at("targets")[1] == json{1.2, -0.1});
  CHECK(points.at("train").at("truncated") == false);

  // A run on it takes its two outputs without being told.
  const std::int64_t id = start_run(client, {{"dataset", "lines.v1"}, {"trials", 1}, {"days", 2}});
  const json run = wait_until_finished(client, id);
  CHECK(run.at("config").at("dataset") == json{{"name", "lines.v1"}, {"outputs", 2}});
  CHECK(body_of(client.Get("/api/runs/" + std::to_string(id) + "/model")).at("output_dim") == 2);

  CHECK(client.Delete("/api/datasets/lines.v1")->status == 204);
  CHECK(client.Get("/api/datasets/lines.v1")->status == 404);
  CHECK(body_of(client.Get("/api/datasets")).size() == 6);
  // The run keeps its results; a retry would now name a missing dataset.
  CHECK(client.Get("/api/runs/" + std::to_string(id) + "/summary.csv")->status == 200);
}

TEST_CASE("uploads that are refused") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const auto upload = [&](const std::string& query, const std::string& csv) {
    return client.Post("/api/datasets" + query, csv, "text/csv");
  };
  const auto field = [](const httplib::Result& result) {
    const json body = json::parse(result->body);
    return body.at("field").is_null() ? std::string() : body.at("field").get<std::string>();
  };
  const std::string ok = "a,b\n1,2\n3,4\n";

  CHECK(upload("", ok)->status == 400);
  CHECK(field(upload("", ok)) == "name");
  for (const std::string& bad : std::vector<std::string>{"", "a/b", "a%20b", "..", std::string(65, 'n'), "x:y"}) {
    CAPTURE(bad);
    const auto result = upload("?name=" + bad, ok);
    CHECK(result->status == 400);
    CHECK(field(result) == "name");
  }
  CHECK(upload("?name=sine", ok)->status == 409);
  CHECK(field(upload("?name=d&outputs=0", ok)) == "outputs");
  CHECK(field(upload("?name=d&outputs=two", ok)) == "outputs");
  CHECK(field(upload("?name=d&outputs=2", ok)) == "outputs");  // no input column left

  const auto ragged = upload("?name=d", "a,b\n1,2\n3\n");
  CHECK(ragged->status == 400);
  const json error = json::parse(ragged->body);
  CHECK(error.at("field") == "body");
  CHECK(error.at("line") == 3);
  CHECK(error.at("error").get<std::string>().find("upload 'd'") != std::string::npos);
  CHECK(field(upload("?name=d", "")) == "body");
  CHECK(field(upload("?name=d", "a,b\n")) == "body");
  CHECK(field(upload("?name=d", "a,b\n1,nan\n")) == "body");
  CHECK(body_of(client.Get("/api/datasets")).size() == 6);

  // Accepted: BOM, CRLF, quoted fields.
  CHECK(upload("?name=crlf", "\xEF\xBB\xBF\"a\",b\r\n1,2\r\n3,4\r\n")->status == 201);
}

TEST_CASE("a dataset in use by a queued or running run cannot be deleted") {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  std::string csv = "x,y\n";
  for (int i = 0; i < 600; ++i) csv += std::to_string(i * 0.02) + "," + std::to_string(i % 7) + "\n";
  REQUIRE(client.Post("/api/datasets?name=busy", csv, "text/csv")->status == 201);
  json config = slow_config();
  config["dataset"] = "busy";
  const std::int64_t id = start_run(client, config);
  wait_for_status(client, id, {"running"});
  CHECK(client.Delete("/api/datasets/busy")->status == 409);
  CHECK(client.Post("/api/runs/" + std::to_string(id) + "/cancel")->status == 202);
  wait_for_status(client, id, {"cancelled"});
  CHECK(client.Delete("/api/datasets/busy")->status == 204);
}
