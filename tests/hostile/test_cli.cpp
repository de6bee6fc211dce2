// Hostile input on the command line: the tables of cases/cli.json, config.json (`wsmoe run --config`),
// csv.json (`wsmoe run --set dataset=FILE`) and model.json (`wsmoe predict --model`, `wsmoe run
// --init-model`), each exiting with its status (2 for bad input) and a message naming the key, or the file,
// line and column. What the CLI accepts runs to the end and writes no NaN or infinity.
#include <doctest/doctest.h>

#include "cli/cli_harness.hpp"
#include "hostile_cases.hpp"

using namespace wsmoe::hostile;
using wsmoe_test::run_wsmoe;
using wsmoe_test::slurp;
using wsmoe_test::TempDir;
using wsmoe_test::write_text;

namespace {

/// A valid input file for the models of model.json (2 inputs, 2 outputs) and a run on it.
constexpr const char* kInputs = "a,b,c,d\n1,2,3,4\n2,3,4,5\n3,4,5,6\n";

/// CHECKs that no CSV or JSON file under `folder` holds a NaN or an infinity.
void check_all_finite(const std::filesystem::path& folder) {
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    const std::string text = slurp(entry.path());
    INFO(entry.path().string());
    if (entry.path().extension() == ".json") {
      // nlohmann writes a non-finite number as null; no field of these files is null but init_model.
      const auto document = json::parse(text);
      CHECK_FALSE(contains(replace_all(document.dump(), "\"init_model\":null", ""), "null"));
    } else {
      for (const char* bad : {"nan", "inf"}) CHECK_FALSE(contains(text, bad));
    }
  }
}

/// CHECKs an outcome: the exit status and the fragments stderr must hold.
void check_outcome(const wsmoe_test::Outcome& outcome, int status, const std::vector<std::string>& fragments) {
  INFO("stderr: " << outcome.err);
  CHECK(outcome.status == status);
  for (const std::string& fragment : fragments) CHECK_MESSAGE(contains(outcome.err, fragment), fragment);
}

}  // namespace

TEST_CASE("every hostile command line of cli.json exits with its status and message") {
  const json model_table = read_table("model.json");
  const std::vector<json> cases = cases_of(read_table("cli.json"));
  CHECK(cases.size() >= 50);
  for (const json& c : cases) {
    INFO(describe(c));
    TempDir dir("hostile-cli");
    write_text(dir.path() / "model.json", model_table.at("base").dump());
    write_text(dir.path() / "x.csv", kInputs);
    const json files = c.value("files", json::object());
    for (const auto& [name, text] : files.items()) write_text(dir.path() / name, text_of(text));
    const std::string args = replace_all(c.at("args").get<std::string>(), "{dir}", dir.path().string());
    check_outcome(run_wsmoe(args), c.at("exit").get<int>(),
                  {replace_all(c.at("stderr").get<std::string>(), "{dir}", dir.path().string())});
  }
}

TEST_CASE("every hostile config of config.json exits 2 from wsmoe run --config naming its key") {
  TempDir dir("hostile-config");
  int checked = 0;
  for (const json& c : cases_of(read_table("config.json"))) {
    if (!applies_to(c, "cli")) continue;
    INFO(describe(c));
    const std::string path = dir / "config.json";
    write_text(path, c.at("config").dump());
    // The key is named, or (for a CSV at fault) the file.
    const std::string field = c.at("field").get<std::string>();
    std::vector<std::string> fragments{c.at("message").get<std::string>()};
    if (c.contains("file")) fragments.push_back(c.at("file").get<std::string>() + ":");
    else if (!field.empty()) fragments.push_back("error: config key '" + field + "'");
    check_outcome(run_wsmoe("run --config " + path), 2, fragments);
    ++checked;
  }
  CHECK(checked >= 180);
}

TEST_CASE("every hostile CSV of csv.json exits 2 from wsmoe run naming file, line and column; the rest run") {
  TempDir dir("hostile-csv");
  for (const json& c : cases_of(read_table("csv.json"))) {
    INFO(describe(c));
    const std::string path = dir / "data.csv";
    write_text(path, text_of(c.at("csv")));
    if (!accepted(c)) {
      check_outcome(run_wsmoe("run --set dataset=" + path), 2,
                    {"error: " + located(path, c), c.at("message").get<std::string>()});
      continue;
    }
    const std::string out = dir / "out";
    std::filesystem::remove_all(out);
    const auto outcome = run_wsmoe("run --set dataset=" + path + " --set trials=2 --out " + out);
    // A CSV whose figures overflow is read, and its run fails rather than write a NaN.
    if (c.contains("run_error")) {
      check_outcome(outcome, 1, {c.at("run_error").get<std::string>()});
      CHECK_FALSE(std::filesystem::exists(out));
      continue;
    }
    check_outcome(outcome, 0, {});
    check_all_finite(out);
  }
}

TEST_CASE("every hostile model of model.json exits 2 from predict and run --init-model naming its field") {
  const json table = read_table("model.json");
  TempDir dir("hostile-model");
  const std::string inputs = dir / "x.csv";
  write_text(inputs, kInputs);
  const std::string on_inputs = " --set dataset.path=" + inputs + " --set dataset.outputs=2 --set trials=1";
  for (const json& c : cases_of(table.at("cases"))) {
    INFO(describe(c));
    const std::string path = dir / "model.json";
    write_text(path, model_document(table, c).dump());
    const std::string predict = "predict --model " + path + " --input " + inputs;
    const std::string init = "run --init-model " + path + on_inputs;
    if (accepted(c)) {
      const std::string out = dir / "out";
      std::filesystem::remove_all(out);
      std::filesystem::create_directories(out);
      check_outcome(run_wsmoe(predict + " --out " + out + "/predictions.csv"), 0, {});
      check_outcome(run_wsmoe(init + " --out " + out + "/run"), 0, {});
      check_all_finite(out);
      continue;
    }
    const std::string field = c.at("field").get<std::string>();
    const std::vector<std::string> fragments{path + ": " + (field.empty() ? "" : "field '" + field + "': "),
                                             c.at("message").get<std::string>()};
    check_outcome(run_wsmoe(predict), 2, fragments);
    check_outcome(run_wsmoe(init), 2, fragments);
  }
}
