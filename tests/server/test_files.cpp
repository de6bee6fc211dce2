// A run started over REST gives the same files as `wsmoe run` (run_experiment
// + run_file) for the same config and seed, apart from the `seconds` columns.
#include "experiment/config_json.hpp"
#include "experiment/outputs.hpp"
#include "experiment/runner.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;

namespace {

void check_same_files(const json& config) {
  TempDir dir;
  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  const std::int64_t id = start_run(client, config);
  wait_until_finished(client, id);

  const wsmoe::RunResult local =
      wsmoe::run_experiment(wsmoe::parse_config(config, wsmoe::ConfigSource::cli), wsmoe::RunOptions{});
  for (const std::string& name : wsmoe::run_file_names()) {
    CAPTURE(name);
    const auto file = client.Get("/api/runs/" + std::to_string(id) + "/" + name);
    REQUIRE(file);
    REQUIRE(file->status == 200);
    const std::string expected = wsmoe::run_file(local, name);
    if (name == "summary.csv" || name == "trials.csv") {
      CHECK(without_seconds(file->body) == without_seconds(expected));
      CHECK(file->body != "");
    } else {
      CHECK(file->body == expected);
    }
  }
}

}  // namespace

TEST_CASE("REST files equal the CLI's: wake-sleep, two days") { check_same_files({{"trials", 2}, {"days", 2}, {"seed", 7}}); }

TEST_CASE("REST files equal the CLI's: Nelson with standardize, EM") {
  check_same_files({{"dataset", "nelson"}, {"trials", 2}, {"days", 2}, {"standardize", true}});
  check_same_files({{"method", "em"}, {"trials", 2}, {"em", {{"experts", 5}, {"iterations", 10}}}});
}
