// Datasets: the sine task, NIST Nelson, uploads through the lookup, CSV paths and held-out tests.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include "experiment/config_json.hpp"
#include "experiment/dataset.hpp"

using namespace wsmoe;

namespace {

const std::string kUpload = "u,v,w\n1,10,100\n2,20,200\n3,30,300\n4,40,400\n";

/// A lookup holding a few uploads by name.
DatasetLookup uploads(std::map<std::string, std::string> files) {
  return [files = std::move(files)](const std::string& name) -> std::optional<std::string> {
    const auto it = files.find(name);
    if (it == files.end()) return std::nullopt;
    return it->second;
  };
}

DatasetSpec named(const std::string& name) {
  DatasetSpec spec;
  spec.name = name;
  return spec;
}

/// The field of the ConfigError that loading `spec` raises ("" if it raises none).
std::string config_error_field(const DatasetSpec& spec, const DatasetLookup& lookup, std::string* message = nullptr) {
  try {
    load_trial_data(spec, 1, lookup);
  } catch (const ConfigError& e) {
    if (message != nullptr) *message = e.what();
    return e.field();
  }
  return "";
}

/// The rows of inputs and targets side by side, sorted, for comparing sets of rows.
std::vector<std::vector<double>> sorted_rows(const Data& data) {
  std::vector<std::vector<double>> rows;
  for (Eigen::Index n = 0; n < data.size(); ++n) {
    std::vector<double> row;
    for (Eigen::Index c = 0; c < data.input_dim(); ++c) row.push_back(data.inputs(n, c));
    for (Eigen::Index c = 0; c < data.output_dim(); ++c) row.push_back(data.targets(n, c));
    rows.push_back(std::move(row));
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

/// A file in a fresh temporary directory, both removed at the end of the scope.
struct TempDir {
  std::filesystem::path path;
  TempDir()
      : path(std::filesystem::temp_directory_path() /
             ("wsmoe-test-datasets-" + std::to_string(getpid()) + "-" +
              std::to_string(reinterpret_cast<std::uintptr_t>(this)))) {
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string write(const std::string& name, const std::string& contents) const {
    std::ofstream(path / name, std::ios::binary) << contents;
    return (path / name).string();
  }
};

}  // namespace

TEST_CASE("sine: 560 noisy training points in (0, 14), 200 noise-free test points on [0, 14]") {
  const TrialData d = generated_task_data(builtin_task("sine"), 3);
  CHECK(d.name == "sine");
  CHECK(d.input_names == std::vector<std::string>{"x"});
  CHECK(d.output_names == std::vector<std::string>{"y"});
  REQUIRE(d.train.inputs.rows() == 560);
  REQUIRE(d.train.inputs.cols() == 1);
  REQUIRE(d.train.targets.rows() == 560);
  REQUIRE(d.train.targets.cols() == 1);
  CHECK(d.train.inputs.minCoeff() > 0.0);
  CHECK(d.train.inputs.maxCoeff() < 14.0);

  REQUIRE(d.test.inputs.rows() == 200);
  REQUIRE(d.test.targets.rows() == 200);
  CHECK(d.test.inputs(0, 0) == 0.0);
  CHECK(d.test.inputs(199, 0) == 14.0);
  for (Eigen::Index n = 0; n < 200; ++n) {
    CHECK(d.test.inputs(n, 0) == doctest::Approx(14.0 * static_cast<double>(n) / 199.0).epsilon(1e-14));
    CHECK(d.test.targets(n, 0) == std::sin(d.test.inputs(n, 0)));
  }
}

TEST_CASE("sine: x is uniform and the noise has variance 0.1") {
  const TrialData d = generated_task_data(builtin_task("sine"), 11);
  const Vector x = d.train.inputs.col(0);
  const Vector noise = d.train.targets.col(0) - x.array().sin().matrix();
  const double noise_mean = noise.mean();
  const double noise_variance = (noise.array() - noise_mean).square().mean();
  // Standard errors: x mean 14/sqrt(12·560) ≈ 0.17, noise mean 0.013, noise variance 0.006.
  CHECK(std::abs(x.mean() - 7.0) < 0.7);
  CHECK(std::abs(noise_mean) < 0.05);
  CHECK(std::abs(noise_variance - 0.1) < 0.025);
  // Both halves of the interval are covered about evenly.
  const auto low = (x.array() < 7.0).count();
  CHECK(low > 230);
  CHECK(low < 330);
}

TEST_CASE("sine: the same seed gives the same data, another seed other data") {
  const TrialData a = generated_task_data(builtin_task("sine"), 5);
  const TrialData b = generated_task_data(builtin_task("sine"), 5);
  const TrialData c = generated_task_data(builtin_task("sine"), 6);
  CHECK(a.train.inputs == b.train.inputs);
  CHECK(a.train.targets == b.train.targets);
  CHECK(a.train.inputs != c.train.inputs);
  CHECK(a.train.targets != c.train.targets);
  CHECK(a.test.inputs == c.test.inputs);  // the test grid does not depend on the seed
  CHECK(a.test.targets == c.test.targets);

  const TrialData loaded = load_trial_data(named("sine"), 5, nullptr);
  CHECK(loaded.train.inputs == a.train.inputs);
  CHECK(loaded.train.targets == a.train.targets);
  CHECK(loaded.test.inputs == a.test.inputs);
}

TEST_CASE("nelson: 128 rows, time and temperature in, breakdown strength out, tested on its training points") {
  const TrialData d = load_trial_data(named("nelson"), 1, nullptr);
  CHECK(d.name == "nelson");
  REQUIRE(d.train.size() == 128);
  REQUIRE(d.train.input_dim() == 2);
  REQUIRE(d.train.output_dim() == 1);
  CHECK(d.input_names == std::vector<std::string>{"time_weeks", "temperature_c"});
  CHECK(d.output_names == std::vector<std::string>{"breakdown_kv"});
  CHECK(d.train.inputs(0, 0) == 1.0);
  CHECK(d.train.inputs(0, 1) == 180.0);
  CHECK(d.train.targets(0, 0) == 15.0);
  CHECK(d.train.inputs.col(0).minCoeff() == 1.0);
  CHECK(d.train.inputs.col(0).maxCoeff() == 64.0);
  CHECK(d.test.inputs == d.train.inputs);
  CHECK(d.test.targets == d.train.targets);

  DatasetSpec two_outputs = named("nelson");
  two_outputs.outputs = 2;
  const TrialData d2 = load_trial_data(two_outputs, 1, nullptr);
  CHECK(d2.train.input_dim() == 1);
  CHECK(d2.train.output_dim() == 2);
  CHECK(d2.output_names == std::vector<std::string>{"temperature_c", "breakdown_kv"});
}

TEST_CASE("builtin_dataset_dir follows WSMOE_DATASET_DIR, else the source tree") {
  unsetenv("WSMOE_DATASET_DIR");
  const std::string source_dir = builtin_dataset_dir();
  CHECK(std::filesystem::exists(std::filesystem::path(source_dir) / "nelson.csv"));

  const TempDir dir;
  dir.write("nelson.csv", "a,b,c\n1,2,3\n");
  setenv("WSMOE_DATASET_DIR", dir.path.c_str(), 1);
  CHECK(builtin_dataset_dir() == dir.path.string());
  const TrialData d = load_trial_data(named("nelson"), 1, nullptr);
  CHECK(d.train.size() == 1);
  setenv("WSMOE_DATASET_DIR", "", 1);  // empty counts as unset
  CHECK(builtin_dataset_dir() == source_dir);
  unsetenv("WSMOE_DATASET_DIR");
}

TEST_CASE("test_fraction holds out a seeded random part of the rows") {
  DatasetSpec spec = named("nelson");
  spec.test_fraction = 0.25;
  const TrialData all = load_trial_data(named("nelson"), 1, nullptr);
  const TrialData a = load_trial_data(spec, 4, nullptr);
  CHECK(a.test.size() == 32);
  CHECK(a.train.size() == 96);
  CHECK(a.test.input_dim() == 2);
  CHECK(a.test.output_dim() == 1);

  // Together the two parts are the data set, each row once.
  Data joined;
  joined.inputs.resize(128, 2);
  joined.targets.resize(128, 1);
  joined.inputs << a.train.inputs, a.test.inputs;
  joined.targets << a.train.targets, a.test.targets;
  CHECK(sorted_rows(joined) == sorted_rows(all.train));
  // Rows keep their file order within each part (time is sorted in nelson.csv).
  const Vector train_time = a.train.inputs.col(0);
  CHECK(std::is_sorted(train_time.begin(), train_time.end()));

  const TrialData again = load_trial_data(spec, 4, nullptr);
  const TrialData other = load_trial_data(spec, 5, nullptr);
  CHECK(again.test.inputs == a.test.inputs);
  CHECK(again.test.targets == a.test.targets);
  CHECK(sorted_rows(other.test) != sorted_rows(a.test));
}

TEST_CASE("test_fraction keeps at least one row on each side, must lie in [0, 1), and 0 tests on the training set") {
  DatasetSpec spec = named("nelson");
  spec.test_fraction = 0.001;
  CHECK(load_trial_data(spec, 1, nullptr).test.size() == 1);
  spec.test_fraction = 0.999;
  const TrialData most = load_trial_data(spec, 1, nullptr);
  CHECK(most.train.size() == 1);
  CHECK(most.test.size() == 127);
  spec.test_fraction = 0.0;
  const TrialData none = load_trial_data(spec, 1, nullptr);
  CHECK(none.test_set == TestSet::train);
  CHECK(none.train.size() == 128);
  CHECK(none.test.inputs == none.train.inputs);
  for (const double bad : {1.0, -0.5, 1.5, std::nan("")}) {
    spec.test_fraction = bad;
    CHECK(config_error_field(spec, nullptr) == "dataset.test_fraction");
  }
  DatasetSpec sine = named("sine");
  sine.test_fraction = 0.5;
  const TrialData s = load_trial_data(sine, 2, nullptr);
  CHECK(s.train.size() == 280);
  CHECK(s.test.size() == 280);
}

TEST_CASE("uploaded datasets come from the lookup, tested on their training points") {
  const auto lookup = uploads({{"mine", kUpload}});
  const TrialData d = load_trial_data(named("mine"), 1, lookup);
  CHECK(d.name == "mine");
  REQUIRE(d.train.size() == 4);
  CHECK(d.train.input_dim() == 2);
  CHECK(d.input_names == std::vector<std::string>{"u", "v"});
  CHECK(d.output_names == std::vector<std::string>{"w"});
  CHECK(d.train.targets(3, 0) == 400.0);
  CHECK(d.test.inputs == d.train.inputs);

  DatasetSpec spec = named("mine");
  spec.outputs = 2;
  CHECK(load_trial_data(spec, 1, lookup).train.output_dim() == 2);
  spec.outputs = 3;
  CHECK_THROWS_AS(load_trial_data(spec, 1, lookup), CsvError);
}

TEST_CASE("an unknown name is a ConfigError on dataset.name that lists the built-ins") {
  std::string message;
  CHECK(config_error_field(named("nope"), nullptr, &message) == "dataset.name");
  CHECK(message.find("unknown dataset 'nope'") != std::string::npos);
  CHECK(message.find("sine, nelson") != std::string::npos);
  CHECK(config_error_field(named("nope"), uploads({{"mine", kUpload}}), &message) == "dataset.name");
  CHECK(message.find("uploaded") != std::string::npos);
  CHECK(config_error_field(named(""), nullptr) == "dataset");
}

TEST_CASE("a named test set comes from the lookup and must have the training columns") {
  const auto lookup = uploads({{"mine", kUpload}, {"mine-test", "u,v,w\n9,90,900\n"}, {"narrow", "u,w\n1,2\n"}});
  DatasetSpec spec = named("mine");
  spec.test_name = "mine-test";
  const TrialData d = load_trial_data(spec, 1, lookup);
  CHECK(d.train.size() == 4);
  REQUIRE(d.test.size() == 1);
  CHECK(d.test.targets(0, 0) == 900.0);

  spec.test_name = "narrow";
  try {
    load_trial_data(spec, 1, lookup);
    FAIL("a test set with other columns was accepted");
  } catch (const CsvError& e) {
    CHECK(e.source() == "upload 'narrow'");
    CHECK(e.message().find("2 columns") != std::string::npos);
  }
  spec.test_name = "missing";
  CHECK(config_error_field(spec, lookup) == "dataset.test");
  spec.test_fraction = 0.5;
  CHECK(config_error_field(spec, lookup) == "dataset");
}

TEST_CASE("a bad upload is a CsvError naming the upload") {
  const auto lookup = uploads({{"broken", "a,b\n1,x\n"}});
  try {
    load_trial_data(named("broken"), 1, lookup);
    FAIL("a bad upload was accepted");
  } catch (const CsvError& e) {
    CHECK(e.source() == "upload 'broken'");
    CHECK(e.line() == 2);
    CHECK(e.column() == 2);
  }
}

TEST_CASE("CSV paths for training and test data") {
  const TempDir dir;
  DatasetSpec spec;
  spec.name = "";
  spec.path = dir.write("train.csv", kUpload);
  const TrialData d = load_trial_data(spec, 1, nullptr);
  CHECK(d.name == spec.path);
  CHECK(d.train.size() == 4);
  CHECK(d.test.targets == d.train.targets);

  spec.test_path = dir.write("test.csv", "u,v,w\n5,50,500\n6,60,600\n");
  const TrialData t = load_trial_data(spec, 1, nullptr);
  REQUIRE(t.test.size() == 2);
  CHECK(t.test.inputs(1, 1) == 60.0);

  spec.test_path = (dir.path / "absent.csv").string();
  try {
    load_trial_data(spec, 1, nullptr);
    FAIL("a missing test file was accepted");
  } catch (const CsvError& e) {
    CHECK(e.source() == spec.test_path);
    CHECK(e.line() == 0);
  }
}

TEST_CASE("table_to_data takes the last columns as targets and needs at least one input") {
  const Table table = parse_csv(kUpload, "t.csv");
  const Data one = table_to_data(table, 1, "t.csv");
  CHECK(one.inputs.cols() == 2);
  CHECK(one.targets.cols() == 1);
  CHECK(one.inputs(2, 1) == 30.0);
  CHECK(one.targets(2, 0) == 300.0);
  const Data two = table_to_data(table, 2, "t.csv");
  CHECK(two.inputs.cols() == 1);
  CHECK(two.targets(0, 0) == 10.0);
  for (const int bad : {0, 3, -1}) {
    try {
      table_to_data(table, bad, "t.csv");
      FAIL("outputs = " << bad << " was accepted");
    } catch (const CsvError& e) {
      CHECK(e.source() == "t.csv");
      CHECK(e.line() == 0);
      CHECK(e.message().find("outputs") != std::string::npos);
    }
  }
  DatasetSpec sine = named("sine");
  sine.outputs = 2;
  CHECK(config_error_field(sine, nullptr) == "dataset.outputs");
}

TEST_CASE("select_rows picks rows in the order given") {
  const Data data = table_to_data(parse_csv(kUpload, "t.csv"), 1, "t.csv");
  const Data picked = select_rows(data, {3, 0, 3});
  REQUIRE(picked.size() == 3);
  CHECK(picked.inputs(0, 0) == 4.0);
  CHECK(picked.inputs(1, 0) == 1.0);
  CHECK(picked.targets(2, 0) == 400.0);
}
