// Defaults that fit any data (issue 16): the "auto" values and their rules, the statistics from the first
// day only, a continued run keeping its model's values, invariance to the inputs' scale, and the test set
// a CSV without one gets.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <string>

#include "core/rng.hpp"
#include "experiment/auto_values.hpp"
#include "experiment/config_json.hpp"
#include "experiment/model_json.hpp"
#include "experiment/number_text.hpp"
#include "experiment/runner.hpp"
#include "experiment/splits.hpp"

using namespace wsmoe;
using nlohmann::json;

namespace {

DatasetLookup uploads(std::map<std::string, std::string> files) {
  return [files = std::move(files)](const std::string& name) -> std::optional<std::string> {
    const auto it = files.find(name);
    if (it == files.end()) return std::nullopt;
    return it->second;
  };
}

/// x1, x2, y = sin(3 x1) + x1 x2 + noise on `rows` rows (fixed seed), the inputs times `scale`.
std::string scaled_csv(int rows, double scale) {
  Rng rng(7);
  std::string csv = "x1,x2,y\n";
  for (int i = 0; i < rows; ++i) {
    const double x1 = rng.uniform() * 2.0 - 1.0, x2 = rng.uniform() * 2.0 - 1.0;
    const double y = std::sin(3.0 * x1) + x1 * x2 + 0.05 * rng.normal();
    csv += format_number(x1 * scale) + "," + format_number(x2 * scale) + "," + format_number(y) + "\n";
  }
  return csv;
}

RunResult run_on(const std::string& csv, const json& keys) {
  json document = {{"dataset", "data"}, {"trials", 2}};
  document.merge_patch(keys);
  RunOptions options;
  options.lookup = uploads({{"data", csv}});
  return run_experiment(parse_config(document, ConfigSource::rest), options);
}

Data evenly_spaced(int n) {
  Data data{Matrix(n, 1), Matrix(n, 1)};
  for (int i = 0; i < n; ++i) data.inputs(i, 0) = i, data.targets(i, 0) = i % 2 == 0 ? 1.0 : -1.0;
  return data;
}

}  // namespace

TEST_CASE("\"auto\" or a number: parsed, written back, and named in the error of anything else") {
  for (const AutoKey& key : auto_keys()) {
    CAPTURE(key.path);
    const std::string section = "online", leaf = std::string(key.path.substr(key.path.find('.') + 1));
    RunConfig config = parse_config({{"profile", "thesis"}, {section, {{leaf, "auto"}}}}, ConfigSource::rest);
    CHECK(config.online_auto.*key.automatic);
    CHECK(config_to_json(config).at(section).at(leaf) == "auto");
    config = parse_config({{section, {{leaf, 3.5}}}}, ConfigSource::rest);
    CHECK_FALSE(config.online_auto.*key.automatic);
    CHECK(config.online.*key.value == 3.5);
    CHECK(config_to_json(config).at(section).at(leaf) == 3.5);
    try {
      (void)parse_config({{section, {{leaf, "automatic"}}}}, ConfigSource::rest);
      FAIL("\"automatic\" was accepted");
    } catch (const ConfigError& e) {
      CHECK(e.field() == key.path);
      CHECK(std::string(e.what()).find("must be \"auto\" or a number") != std::string::npos);
    }
  }
}

TEST_CASE("the default profile derives the four values; the thesis profile keeps the thesis' numbers") {
  const RunConfig& defaults = profile_defaults(Profile::default_);
  const RunConfig& thesis = profile_defaults(Profile::thesis);
  for (const AutoKey& key : auto_keys()) {
    CAPTURE(key.path);
    CHECK(defaults.online_auto.*key.automatic);
    CHECK_FALSE(thesis.online_auto.*key.automatic);
  }
  CHECK(thesis.online.gate_variance == 0.001);
  CHECK(thesis.online.expert_variance == 0.1);
  CHECK(thesis.online.p_init == 200.0);
  CHECK(thesis.online.window == 25.0);
  CHECK(defaults.standardize);
  CHECK_FALSE(thesis.standardize);
}

TEST_CASE("the rules on a day whose neighbours are known") {
  // 0, 1, …, 99: m = 3·(D+1) = 6, and an inner point's 6th neighbour is 3 away, so r² = 9 and
  // v = r²/(D+2) = 3, p_init = 1/(0.1·v). The targets ±1 have variance 1.
  const Data day = evenly_spaced(100);
  RunConfig config = profile_defaults(Profile::default_);
  const OnlineOptions online = resolve_online(config, {day, 4});
  CHECK(online.gate_variance == doctest::Approx(3.0).epsilon(1e-15));
  CHECK(online.expert_variance == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(online.p_init == doctest::Approx(10.0 / 3.0).epsilon(1e-15));  // a prior worth 0.1 point
  CHECK(online.window == 400.0);  // 100 points × 4 days
  // A key set to a number keeps it; a continued run's values take the place of the rules.
  config.online_auto.expert_variance = false;
  config.online.expert_variance = 0.5;
  OnlineOptions carried;
  carried.gate_variance = 0.25, carried.p_init = 8.0, carried.window = 77.0;
  const OnlineOptions continued = resolve_online(config, {day, 4}, &carried);
  CHECK(continued.gate_variance == 0.25);
  CHECK(continued.expert_variance == 0.5);
  CHECK(continued.p_init == 8.0);
  CHECK(continued.window == 77.0);
}

TEST_CASE("the standardisation statistics come from the first day, never from the days after it") {
  const std::string csv = scaled_csv(300, 1.0);
  const RunResult result =
      run_on(csv, {{"method", "online"}, {"days", 3}, {"dataset", {{"name", "data"}, {"test_fraction", 0}}}});
  REQUIRE(result.trials[0].standardizer);
  DatasetSpec spec;
  spec.name = "data";
  const TrialData data = load_trial_data(spec, 1, uploads({{"data", csv}}));
  const DaySplit split = split_days(data.train, 3, SplitMode::contiguous, 0, 0, {});
  const Standardizer first = Standardizer::fit(split.days.front());
  const Standardizer& used = *result.trials[0].standardizer;
  CHECK(used.input_mean == first.input_mean);
  CHECK(used.input_std == first.input_std);
  CHECK(used.output_mean == first.output_mean);
  CHECK(used.output_std == first.output_std);
  // The first day is the lowest third of x1: its mean is far below the whole set's.
  CHECK(used.input_mean(0) < data.train.inputs.col(0).mean() - 0.3);
}

TEST_CASE("multiplying the inputs by 1024 or by 2^-10 changes nothing in the default profile") {
  for (const char* method : {"online", "wake_sleep"}) {
    CAPTURE(method);
    const json keys = {{"method", method}, {"days", 2}};
    const RunResult unit = run_on(scaled_csv(300, 1.0), keys);
    for (const double scale : {1024.0, 1.0 / 1024.0}) {
      CAPTURE(scale);
      const RunResult scaled = run_on(scaled_csv(300, scale), keys);
      for (std::size_t t = 0; t < unit.trials.size(); ++t) {
        CHECK(scaled.trials[t].model_size == unit.trials[t].model_size);
        CHECK(scaled.trials[t].evaluation.rmse == doctest::Approx(unit.trials[t].evaluation.rmse).epsilon(1e-12));
        CHECK(scaled.trials[t].online.gate_variance == unit.trials[t].online.gate_variance);
      }
    }
    // More than one expert: the invariance is not that of a model too small to notice.
    CHECK(unit.trials[0].model_size > 3);
  }
}

TEST_CASE("a CSV without a test set is tested on a holdout in the default profile, on itself in the thesis'") {
  const std::string csv = scaled_csv(200, 1.0);
  const RunResult held = run_on(csv, {{"method", "online"}});
  CHECK(held.summary.test_set == "holdout");
  CHECK(held.trials[0].test.size() == 40);  // round(0.2 · 200)
  const RunResult own = run_on(csv, {{"method", "online"}, {"profile", "thesis"}});
  CHECK(own.summary.test_set == "train");
  CHECK(own.trials[0].test.size() == 200);
  const RunResult zero = run_on(csv, {{"method", "online"}, {"dataset", {{"name", "data"}, {"test_fraction", 0}}}});
  CHECK(zero.summary.test_set == "train");
  CHECK(zero.trials[0].test.size() == 200);
  const RunResult sine = run_experiment(parse_config({{"trials", 1}, {"method", "online"}}, ConfigSource::rest), {});
  CHECK(sine.summary.test_set == "given");
}

TEST_CASE("model.json keeps the values a model learned with, and a run continued from it takes them") {
  const std::string csv = scaled_csv(200, 1.0);
  const RunResult first = run_on(csv, {{"method", "online"}, {"trials", 1}});
  const TrialResult& trial = first.trials[0];
  const SavedModel saved = model_from_json(model_to_json(trial.model, trial.standardizer, trial.online), 1.0);
  REQUIRE(saved.online);
  for (const AutoKey& key : auto_keys()) CHECK((*saved.online).*key.value == trial.online.*key.value);
  // All four or none: a model without one of them would hand a continued run a thesis value for an "auto" key.
  json partial = model_to_json(trial.model, trial.standardizer, trial.online);
  partial["online"].erase("window");
  try {
    (void)model_from_json(partial, 1.0);
    FAIL("a partial \"online\" was accepted");
  } catch (const ModelFormatError& e) {
    CHECK(e.field() == "online.window");
  }

  // Continued on data of another scale: its own first day would give other values; the model's are kept.
  RunOptions options;
  options.lookup = uploads({{"data", scaled_csv(200, 3.0)}});
  options.init_model = saved;
  const RunConfig config = parse_config({{"dataset", "data"}, {"trials", 1}, {"method", "online"}}, ConfigSource::rest);
  const RunResult continued = run_experiment(config, options);
  for (const AutoKey& key : auto_keys()) {
    CAPTURE(key.path);
    CHECK(continued.trials[0].online.*key.value == trial.online.*key.value);
  }
  CHECK(continued.trials[0].standardizer->input_std == trial.standardizer->input_std);
}
