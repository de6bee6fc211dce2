// Numerical faults are handled, not propagated: degenerate data (all inputs identical, constant outputs,
// a day of one sample, inputs of magnitude 1e12, collinear inputs whose covariances are singular, two
// points under ten EM experts whose weights reach 0) runs to the end with every output finite, under the
// default config of each method and under the literal pitfall options; and whatever cannot go on ends
// with a NumericalFault naming the trial and the day, never with a NaN or an infinity in a file.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "experiment/config_json.hpp"
#include "experiment/outputs.hpp"
#include "experiment/runner.hpp"

using namespace wsmoe;
using nlohmann::json;

namespace {

/// A CSV "x,y" (or "x1,x2,y") of `rows` rows from `row(n)`.
std::string csv(const std::string& header, int rows, const std::function<std::vector<double>(int)>& row) {
  std::string text = header + "\n";
  for (int n = 0; n < rows; ++n) {
    const std::vector<double> values = row(n);
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i > 0) text += ',';
      text += format_number(values[i]);
    }
    text += '\n';
  }
  return text;
}

/// The degenerate datasets, by name, with the days each runs over.
struct Degenerate {
  std::string csv;
  int days;
};

const std::map<std::string, Degenerate>& degenerate_data() {
  static const std::map<std::string, Degenerate> data{
      {"identical_inputs", {csv("x,y", 40, [](int n) { return std::vector{1.0, std::sin(n)}; }), 3}},
      {"constant_outputs", {csv("x,y", 40, [](int n) { return std::vector{n / 4.0, 3.0}; }), 3}},
      {"all_identical", {csv("x,y", 40, [](int) { return std::vector{1.0, 1.0}; }), 3}},
      {"one_sample_days", {csv("x,y", 6, [](int n) { return std::vector{1.0 * n, std::sin(n)}; }), 6}},
      {"one_row", {csv("x,y", 1, [](int) { return std::vector{1.0, 2.0}; }), 1}},
      {"inputs_1e12", {csv("x,y", 40, [](int n) { return std::vector{1e12 + n * 1e9, std::sin(n)}; }), 3}},
      {"all_1e12", {csv("x,y", 40, [](int n) { return std::vector{1e12 * n, 1e12 * std::sin(n)}; }), 3}},
      {"collinear", {csv("x1,x2,y", 40, [](int n) { return std::vector{n / 4.0, n / 2.0, std::sin(n / 4.0)}; }), 3}},
      {"two_points", {csv("x,y", 40, [](int n) { return std::vector{1.0 * (n % 2), 1.0 * (n % 2)}; }), 2}},
      {"tiny", {csv("x,y", 40, [](int n) { return std::vector{n * 1e-12, std::sin(n) * 1e-12}; }), 3}},
  };
  return data;
}

/// A run of `dataset` with `overrides` on top of 2 trials over its days (and, for em, 10 experts or
/// one per row when there are fewer rows).
RunConfig config_for(const std::string& dataset, const json& overrides) {
  const Degenerate& data = degenerate_data().at(dataset);
  const auto rows = static_cast<int>(std::count(data.csv.begin(), data.csv.end(), '\n')) - 1;
  // Every row is learned (test_fraction 0: tested on the training points), so each case's days fit its rows.
  json document = {{"dataset", {{"name", dataset}, {"test_fraction", 0}}}, {"trials", 2}, {"threads", 1}, {"days", data.days},
                   {"em", {{"experts", std::min(10, rows)}}}};
  document.merge_patch(overrides);
  return parse_config(document, ConfigSource::rest);
}

RunOptions options() {
  RunOptions o;
  o.lookup = [](const std::string& name) -> std::optional<std::string> {
    const auto found = degenerate_data().find(name);
    if (found == degenerate_data().end()) return std::nullopt;
    return found->second.csv;
  };
  return o;
}

/// CHECKs that no output file of `run` holds a NaN or an infinity (JSON: a null other than init_model).
void check_files_finite(const RunResult& run) {
  for (const std::string& name : run_file_names()) {
    const std::string text = run_file(run, name);
    INFO(name << ":\n" << text.substr(0, 400));
    if (name.ends_with(".json")) {
      json document = json::parse(text);
      if (document.contains("config")) document["config"].erase("init_model");
      CHECK(document.dump().find("null") == std::string::npos);
    } else {
      CHECK(text.find("nan") == std::string::npos);
      CHECK(text.find("inf") == std::string::npos);
    }
  }
}

/// Runs `config`; true when it finished (with every file finite), false when it ended with a
/// NumericalFault that names the trial and says the run cannot go on.
bool finishes(const RunConfig& config) {
  try {
    const RunResult run = run_experiment(config, options());
    check_files_finite(run);
    for (const TrialResult& trial : run.trials)
      for (const CurveRow& row : trial.curves) CHECK((std::isfinite(row.point.ll) && std::isfinite(row.point.rmse)));
    return true;
  } catch (const NumericalFault& fault) {
    const std::string message = fault.what();
    INFO(message);
    CHECK(message.starts_with("trial "));
    CHECK(message.ends_with("; the run cannot go on"));
    return false;
  }
}

}  // namespace

TEST_CASE("degenerate data runs to the end with finite outputs under each method's defaults") {
  for (const auto& entry : degenerate_data()) {
    const std::string& name = entry.first;  // not a structured binding: INFO captures it
    for (const char* method : {"wake_sleep", "online", "em"}) {
      for (const bool standardize : {false, true}) {
        INFO(name << ", " << method << (standardize ? ", standardized" : ""));
        CHECK(finishes(config_for(name, {{"method", method}, {"standardize", standardize}})));
      }
    }
  }
}

TEST_CASE("under the literal pitfall options degenerate data finishes finite or fails with a NumericalFault") {
  const std::vector<json> variants{
      {{"online", {{"gate_adaptation", "full"}, {"split_covariance", "gate"}}}},
      {{"online", {{"forgetting", "literal"}, {"forgetting_factor", 0.5}, {"new_expert", "random"}}},
       {"pruning", {{"rule", "swa"}}}},
      {{"online", {{"split_test", "mahalanobis"}, {"splitting_threshold", 0.01}}}, {"order", "sorted"}},
      {{"optimization", {{"bounds", false}, {"learn_expert_variance", true}}}},
      {{"method", "em"}, {"optimization", {{"learn_expert_variance", true}}}},
      {{"method", "em"}, {"em", {{"init", "random"}, {"gate_variance", 1e-300}}}},
      {{"method", "em"}, {"em", {{"init", "kmeans++"}, {"first_step", "joint"}}}},
  };
  int finished = 0, faulted = 0;
  for (const auto& entry : degenerate_data()) {
    const std::string& name = entry.first;  // not a structured binding: INFO captures it
    for (const json& variant : variants) {
      INFO(name << ", " << variant.dump());
      (finishes(config_for(name, variant)) ? finished : faulted) += 1;
    }
  }
  MESSAGE(finished << " runs finished, " << faulted << " ended with a NumericalFault");
  CHECK(finished + faulted == static_cast<int>(degenerate_data().size() * variants.size()));
}

TEST_CASE("figures that overflow end the run with a NumericalFault before any file is written") {
  // Targets of ±1e300: the squares of the first day overflow.
  const std::string text = csv("x,y", 20, [](int n) { return std::vector{n / 2.0, (n % 2 ? 1e300 : -1e300)}; });
  RunOptions o;
  o.lookup = [&](const std::string&) -> std::optional<std::string> { return text; };
  const RunConfig config = parse_config({{"dataset", "huge"}, {"trials", 1}}, ConfigSource::rest);
  try {
    (void)run_experiment(config, o);
    FAIL("the run finished");
  } catch (const NumericalFault& fault) {
    const std::string message = fault.what();
    INFO(message);
    // The model (its RLS state overflows) or its figures, whichever breaks first, at the first curve point.
    CHECK(message.starts_with("trial 0, day 1, wake 1: "));
    CHECK(message.ends_with(" is not finite; the run cannot go on"));
  }
}

TEST_CASE("non_finite_part names the first parameter that is not finite") {
  Model model(1, 1);
  Expert e;
  e.gate = Gaussian(Vector::Zero(1), Matrix::Identity(1, 1));
  e.beta = Matrix::Zero(2, 1);
  e.rls_p = Matrix::Identity(2, 2);
  model.add_expert(e);
  model.add_expert(e);
  CHECK_FALSE(non_finite_part(model).has_value());
  model.expert(1).beta(1, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK(non_finite_part(model) == "expert 1's beta");
  model.expert(0).variance = 0.0;
  CHECK(non_finite_part(model) == "expert 0's variance");
  model.expert(0).variance = 0.1;
  model.expert(0).alpha = std::numeric_limits<double>::infinity();
  CHECK(non_finite_part(model) == "expert 0's prior");
}

TEST_CASE("non_finite_part tells every infinity and NaN from the finite extremes, in every part") {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double negative_nan = -std::numeric_limits<double>::quiet_NaN();
  Model model(2, 1);
  Expert e;
  e.gate = Gaussian(Vector::Zero(2), Matrix::Identity(2, 2));
  e.beta = Matrix::Zero(3, 1);
  e.rls_p = Matrix::Identity(3, 3);
  e.evidence.gram = Matrix::Zero(3, 3);
  e.evidence.cross = Matrix::Zero(3, 1);
  model.add_expert(e);
  // The largest, the smallest normal and a subnormal magnitude of either sign are finite.
  Expert& x = model.expert(0);
  x.beta << std::numeric_limits<double>::max(), -std::numeric_limits<double>::min(),
      -std::numeric_limits<double>::denorm_min();
  x.rls_p(2, 1) = -std::numeric_limits<double>::max();
  CHECK_FALSE(non_finite_part(model).has_value());
  x.rls_p(2, 1) = -kInf;
  CHECK(non_finite_part(model) == "expert 0's RLS state");
  x.rls_p(2, 1) = 0.0;
  x.evidence.gram(1, 2) = negative_nan;
  CHECK(non_finite_part(model) == "expert 0's remembered evidence");
  x.evidence.gram(1, 2) = 0.0;
  x.evidence.cross(2, 0) = kInf;
  CHECK(non_finite_part(model) == "expert 0's remembered evidence");
  x.evidence.cross(2, 0) = 0.0;
  x.gate = Gaussian(Vector::Constant(2, 1.0), Matrix::Identity(2, 2));
  CHECK_FALSE(non_finite_part(model).has_value());
  x.gate = Gaussian(Vector::Constant(2, negative_nan), Matrix::Identity(2, 2));
  CHECK(non_finite_part(model) == "expert 0's gate mean");
}
