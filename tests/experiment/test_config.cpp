// The run config of docs/config.md: defaults, JSON round trip, accepted edges of the ranges, non-finite
// numbers built in code, the CLI and REST forms, --set overrides and the mapping onto the core's options.
// The rejected configs are the table tests/hostile/cases/config.json (tests/hostile/test_config.cpp).
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <doctest/doctest.h>

#include "core/learner.hpp"
#include "experiment/config.hpp"
#include "experiment/config_json.hpp"

using nlohmann::json;
using wsmoe::ConfigError;
using wsmoe::ConfigSource;

namespace {

struct Failure {
  std::string field;
  std::string message;
};

/// The ConfigError that parsing `document` raises, if any.
std::optional<Failure> failure_of(const json& document, ConfigSource source = ConfigSource::cli) {
  try {
    (void)wsmoe::parse_config(document, source);
  } catch (const ConfigError& error) {
    return Failure{error.field(), error.what()};
  }
  return std::nullopt;
}

void check_accepted(const std::vector<const char*>& documents, ConfigSource source = ConfigSource::cli) {
  for (const char* document : documents) {
    INFO("document: " << std::string(document));
    const auto failure = failure_of(json::parse(document), source);
    CHECK_MESSAGE(!failure.has_value(), (failure ? failure->field + ": " + failure->message : ""));
  }
}

wsmoe::RunConfig parse(const char* document, ConfigSource source = ConfigSource::cli) {
  return wsmoe::parse_config(json::parse(document), source);
}

/// The thesis profile's defaults (docs/config.md: the thesis' sine set-up) plus the extension keys.
const char* const kDefaults = R"({
  "profile": "thesis", "dataset": "sine", "method": "wake_sleep", "trials": 10, "seed": 1, "threads": 0,
  "days": 1, "split": "contiguous", "split_column": 0, "epochs": 1, "order": "shuffled",
  "standardize": false, "archiving": false, "init_model": null,
  "online": { "enabled": true, "splitting_threshold": 1e-60, "split_test": "density",
              "split_covariance": "initial",
              "forgetting_factor": 0.95, "window": 25.0, "p_init": 200.0, "gate_variance": 0.001,
              "expert_variance": 0.1, "init_experts": 1, "gate_adaptation": "fixed",
              "new_expert": "own_point", "forgetting": "weighted", "rls_centre": "origin",
              "active_threshold": 1e-10 },
  "pruning": { "enabled": true, "threshold": 1e-6, "rule": "protected", "merge_level": 0.2 },
  "optimization": { "enabled": true, "bounds": true, "max_bound": 1.0, "bound_share": "activity", "iterations": 40,
                    "time_consolidation": true, "bound_priors": false, "expert_kl": "data", "keep_underdetermined": false,
                    "keep_undetermined_directions": false, "covariance_floor": 0.0,
                    "learn_expert_variance": false, "evidence": "today", "evidence_decay": 1.0 },
  "sleep": { "max_cycles": 3 },
  "validation": { "enabled": true, "tolerance": 0.05, "rule": "relative", "data": "test",
                  "rmse_tolerance": 0.05, "holdout_fraction": 0.1, "replay": 0.0 },
  "em": { "experts": 20, "iterations": 40, "init": "even", "gate_variance": "auto",
          "expert_init_range": 1.0, "first_step": "gating" } })";

/// Every key away from its default.
const char* const kEverythingChanged = R"({
  "profile": "thesis",
  "dataset": { "name": "nelson", "test_fraction": 0.25, "outputs": 2 },
  "method": "online", "trials": 3, "seed": 9223372036854775807, "threads": 2,
  "days": 4, "split": "random", "split_column": 1, "epochs": 5, "order": "sorted",
  "standardize": true, "archiving": true, "init_model": "runs/model.json",
  "online": { "enabled": false, "splitting_threshold": 0.01, "split_test": "mahalanobis",
              "split_covariance": "gate",
              "forgetting_factor": 0.5, "window": 7.5, "p_init": 10.0, "gate_variance": 0.02,
              "expert_variance": 0.3, "init_experts": 0, "gate_adaptation": "full",
              "new_expert": "random", "forgetting": "literal", "rls_centre": "gate", "active_threshold": 0.0 },
  "pruning": { "enabled": false, "threshold": 0.5, "rule": "swa", "merge_level": 0.5 },
  "optimization": { "enabled": false, "bounds": false, "max_bound": 2.5, "bound_share": "evidence", "iterations": 0,
                    "time_consolidation": false, "bound_priors": true, "expert_kl": "gate", "keep_underdetermined": true,
                    "keep_undetermined_directions": true, "covariance_floor": 0.25,
                    "learn_expert_variance": true, "evidence": "remembered", "evidence_decay": 0.5 },
  "sleep": { "max_cycles": 7 },
  "validation": { "enabled": false, "tolerance": 0.0, "rule": "per_point", "data": "day",
                  "rmse_tolerance": 0.25, "holdout_fraction": 0.3, "replay": 0.5 },
  "em": { "experts": 5, "iterations": 12, "init": "kmeans++", "gate_variance": 0.125,
          "expert_init_range": 0.5, "first_step": "joint" } })";

}  // namespace

TEST_CASE("a config naming the thesis profile and nothing else resolves to the thesis defaults") {
  const json expected = json::parse(kDefaults);
  const json thesis = {{"profile", "thesis"}};
  for (const ConfigSource source : {ConfigSource::cli, ConfigSource::rest}) {
    CHECK(wsmoe::config_to_json(wsmoe::parse_config(thesis, source)) == expected);
  }
  CHECK(wsmoe::config_to_json(wsmoe::RunConfig{}) == expected);

  const wsmoe::RunConfig config = wsmoe::parse_config(thesis, ConfigSource::cli);
  CHECK(config.dataset.name == "sine");
  CHECK(config.dataset.outputs == 1);
  CHECK_FALSE(config.dataset.test_fraction.has_value());
  CHECK_FALSE(config.init_model.has_value());
  CHECK(config.online.splitting_threshold == 1e-60);
  CHECK(config.online.forgetting_factor == 0.95);
  CHECK(config.online.window == 25.0);
  CHECK(config.online.p_init == 200.0);
  CHECK(config.online.gate_variance == 0.001);
  CHECK(config.pruning.threshold == 1e-6);
  CHECK(config.optimization.iterations == 40);
  CHECK(config.sleep.max_cycles == 3);
  CHECK(config.em.experts == 20);
  CHECK(std::get<wsmoe::GateVarianceRule>(config.em.gate_variance) == wsmoe::GateVarianceRule::auto_);
}

TEST_CASE("config_to_json writes integers as integers and reals as doubles") {
  const json document = wsmoe::config_to_json(wsmoe::RunConfig{});
  CHECK(document["trials"].is_number_integer());
  CHECK(document["seed"].is_number_unsigned());
  CHECK(document["em"]["experts"].is_number_integer());
  CHECK(document["online"]["window"].is_number_float());
  CHECK(document["online"]["splitting_threshold"].is_number_float());
  CHECK(document["online"]["splitting_threshold"].dump() == "1e-60");
}

TEST_CASE("every key is read into its own field and written back") {
  // Output equal to the input means no key was dropped, misrouted or rewritten.
  const json input = json::parse(kEverythingChanged);
  const wsmoe::RunConfig config = wsmoe::parse_config(input, ConfigSource::cli);
  CHECK(wsmoe::config_to_json(config) == input);
  CHECK(config.seed == 9223372036854775807ULL);
  CHECK(config.online_enabled == false);
  CHECK(config.init_model->path == "runs/model.json");
  CHECK(std::get<double>(config.em.gate_variance) == 0.125);
}

TEST_CASE("parse_config(config_to_json(c)) round-trips") {
  struct Case {
    const char* document;
    ConfigSource source;
  };
  const std::vector<Case> cases = {
      {kDefaults, ConfigSource::cli},
      {kEverythingChanged, ConfigSource::cli},
      {R"({"dataset": "nelson", "em": {"gate_variance": "per_input"}})", ConfigSource::rest},
      {R"({"dataset": "data/train.csv"})", ConfigSource::cli},
      {R"({"dataset": {"path": "train.csv", "test_path": "test.csv", "outputs": 3}})", ConfigSource::cli},
      {R"({"dataset": {"name": "odd/name"}})", ConfigSource::cli},
      {R"({"dataset": {"name": "up", "test": "up-test"}})", ConfigSource::rest},
      {R"({"init_model": {"run": 17, "trial": 4}})", ConfigSource::rest},
      {R"({"online": {"splitting_threshold": 1e-300, "window": 1}})", ConfigSource::rest},
  };
  for (const Case& item : cases) {
    INFO("document: " << std::string(item.document));
    const json first = wsmoe::config_to_json(parse(item.document, item.source));
    const json second = wsmoe::config_to_json(wsmoe::parse_config(first, item.source));
    CHECK(first == second);
    CHECK(first.dump() == second.dump());
  }
}

TEST_CASE("values on the edges of their ranges are accepted") {
  check_accepted({
      R"({"online": {"window": 1, "forgetting_factor": 1, "init_experts": 0, "active_threshold": 0}})",
      R"({"online": {"init_experts": 10000, "split_test": "density", "splitting_threshold": 1e300}})",
      R"({"online": {"split_test": "mahalanobis", "splitting_threshold": 0.999999}})",
      R"({"online": {"split_test": "density", "splitting_threshold": 5}})",
      R"({"trials": 1, "threads": 0, "days": 1, "epochs": 1})",
      R"({"trials": 1000, "threads": 1024, "days": 100000, "epochs": 10000})",
      R"({"optimization": {"iterations": 0, "max_bound": 0}, "em": {"iterations": 0, "experts": 1}})",
      R"({"optimization": {"iterations": 100000}, "em": {"iterations": 100000, "experts": 10000}})",
      R"({"sleep": {"max_cycles": 1}, "validation": {"tolerance": 0}, "pruning": {"threshold": 0}})",
      R"({"sleep": {"max_cycles": 1000}, "em": {"expert_init_range": 0, "gate_variance": 1e-300}})",
      R"({"seed": 0, "split_column": 2147483647})",
      R"({"seed": 9223372036854775807})",
      R"({"dataset": {"name": "nelson", "test_fraction": 0.999, "outputs": 4}})",
      R"({"init_model": null})",
  });
}

TEST_CASE("non-finite numbers are rejected") {
  // JSON text cannot hold them, but a document built in code can.
  for (const double bad : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()}) {
    json document = json::object();
    document["online"]["splitting_threshold"] = bad;
    const auto failure = failure_of(document);
    REQUIRE(failure.has_value());
    CHECK(failure->field == "online.splitting_threshold");
    CHECK(failure->message.find("finite") != std::string::npos);

    json fraction = json::object();
    fraction["dataset"] = {{"name", "nelson"}, {"test_fraction", bad}};
    const auto fraction_failure = failure_of(fraction);
    REQUIRE(fraction_failure.has_value());
    CHECK(fraction_failure->field == "dataset.test_fraction");
  }
}

TEST_CASE("dataset: names, CLI paths and the object form") {
  struct Case {
    const char* document;
    ConfigSource source;
    const char* name;
    const char* path;
  };
  const std::vector<Case> cases = {
      {R"({"dataset": "nelson"})", ConfigSource::cli, "nelson", ""},
      {R"({"dataset": "nelson"})", ConfigSource::rest, "nelson", ""},
      {R"({"dataset": "train.csv"})", ConfigSource::cli, "", "train.csv"},
      {R"({"dataset": "data/train"})", ConfigSource::cli, "", "data/train"},
      {R"({"dataset": "train.csv"})", ConfigSource::rest, "train.csv", ""},  // over REST always a name
      {R"({"dataset": {"path": "a/b.csv"}})", ConfigSource::cli, "", "a/b.csv"},
      {R"({"dataset": {"outputs": 2}})", ConfigSource::rest, "sine", ""},
  };
  for (const Case& item : cases) {
    INFO("document: " << std::string(item.document));
    const wsmoe::DatasetSpec spec = parse(item.document, item.source).dataset;
    CHECK(spec.name == item.name);
    CHECK(spec.path == item.path);
  }

  const wsmoe::DatasetSpec split = parse(R"({"dataset": {"name": "n", "test_fraction": 0.25, "outputs": 2}})").dataset;
  CHECK(split.test_fraction == 0.25);
  CHECK(split.outputs == 2);
  CHECK(parse(R"({"dataset": {"name": "n", "test": "t"}})", ConfigSource::rest).dataset.test_name == "t");
  CHECK(parse(R"({"dataset": {"path": "a.csv", "test_path": "b.csv"}})").dataset.test_path == "b.csv");
}

TEST_CASE("init_model: a path on the CLI, a run and trial over REST") {
  const wsmoe::RunConfig cli = parse(R"({"init_model": "out/model.json"})");
  REQUIRE(cli.init_model.has_value());
  CHECK(cli.init_model->path == "out/model.json");
  CHECK_FALSE(cli.init_model->run.has_value());

  const wsmoe::RunConfig rest = parse(R"({"init_model": {"run": 12, "trial": 3}})", ConfigSource::rest);
  REQUIRE(rest.init_model.has_value());
  CHECK(rest.init_model->run == 12);
  CHECK(rest.init_model->trial == 3);
  CHECK(rest.init_model->path.empty());
  CHECK(parse(R"({"init_model": {"run": 5}})", ConfigSource::rest).init_model->trial == 0);

  for (const ConfigSource source : {ConfigSource::cli, ConfigSource::rest}) {
    CHECK_FALSE(parse(R"({"init_model": null})", source).init_model.has_value());
  }
}

TEST_CASE("apply_override sets a value at a key path") {
  json document = json::parse(R"({"dataset": "nelson", "online": {"window": 25}})");
  wsmoe::apply_override(document, "online.splitting_threshold=1e-50");
  wsmoe::apply_override(document, "online.window=3");
  wsmoe::apply_override(document, "method=em");
  wsmoe::apply_override(document, "standardize=true");
  wsmoe::apply_override(document, "em.gate_variance=per_input");
  wsmoe::apply_override(document, "sleep.max_cycles=5");
  wsmoe::apply_override(document, R"(init_model="a=b.json")");

  CHECK(document["online"]["splitting_threshold"].is_number_float());
  CHECK(document["online"]["splitting_threshold"].get<double>() == 1e-50);
  CHECK(document["online"]["window"] == 3);
  CHECK(document["method"] == "em");
  CHECK(document["standardize"] == true);
  CHECK(document["em"]["gate_variance"] == "per_input");
  CHECK(document["sleep"]["max_cycles"] == 5);
  CHECK(document["init_model"] == "a=b.json");

  const wsmoe::RunConfig config = wsmoe::parse_config(document, ConfigSource::cli);
  CHECK(config.online.splitting_threshold == 1e-50);
  CHECK(config.method == wsmoe::MethodKind::em);
  CHECK(config.sleep.max_cycles == 5);
}

TEST_CASE("apply_override parses the value as JSON, else takes it as a string") {
  struct Case {
    const char* assignment;
    json expected;
  };
  const std::vector<Case> cases = {
      {"k=3", 3},
      {"k=-2.5", -2.5},
      {"k=1e-60", 1e-60},
      {"k=false", false},
      {"k=null", nullptr},
      {"k=nelson", "nelson"},
      {"k=\"3\"", "3"},
      {"k=", ""},
      {"k=a=b", "a=b"},
      {"k=data/train.csv", "data/train.csv"},
      {"k=1e999", "1e999"},  // not a finite JSON number: kept as text, so parse_config reports a type error
      {"k=[1, 2]", json::array({1, 2})},
      {R"(k={"name": "nelson", "outputs": 2})", json{{"name", "nelson"}, {"outputs", 2}}},
  };
  for (const Case& item : cases) {
    INFO("assignment: " << std::string(item.assignment));
    json document = json::object();
    wsmoe::apply_override(document, item.assignment);
    CHECK(document == json{{"k", item.expected}});
    // json's == compares numbers by value; the kind must match too (3 stays an integer, 1e-60 a double).
    CHECK(document["k"].is_number_float() == item.expected.is_number_float());
    CHECK(document["k"].is_string() == item.expected.is_string());
  }
}

TEST_CASE("apply_override creates the objects on the path") {
  json document;  // null: an empty config
  wsmoe::apply_override(document, "online.window=2");
  wsmoe::apply_override(document, "init_model.run=4");
  CHECK(document == json::parse(R"({"online": {"window": 2}, "init_model": {"run": 4}})"));

  json existing = json::parse(R"({"init_model": null, "em": {"experts": 3}})");
  wsmoe::apply_override(existing, "init_model.trial=1");
  wsmoe::apply_override(existing, "em.iterations=9");
  CHECK(existing == json::parse(R"({"init_model": {"trial": 1}, "em": {"experts": 3, "iterations": 9}})"));
}

TEST_CASE("apply_override rejects malformed assignments as --set") {
  const json original = json::parse(R"({"dataset": "nelson", "online": {"window": 25}})");
  for (const char* assignment : {"online.window", "", "=3", ".window=3", "online.=3", "online..window=3",
                                 "dataset.name=x", "online.window.min=1"}) {
    INFO("assignment: " << std::string(assignment));
    json document = original;
    try {
      wsmoe::apply_override(document, assignment);
      FAIL("accepted");
    } catch (const ConfigError& error) {
      CHECK(error.field() == "--set");
    }
    CHECK(document == original);
  }
}

TEST_CASE("enum values have their config names") {
  using namespace wsmoe;
  const std::vector<std::pair<std::string, std::string>> names = {
      {to_string(MethodKind::wake_sleep), "wake_sleep"}, {to_string(MethodKind::online), "online"},
      {to_string(MethodKind::em), "em"},                 {to_string(SplitMode::contiguous), "contiguous"},
      {to_string(SplitMode::random), "random"},          {to_string(Order::shuffled), "shuffled"},
      {to_string(Order::sorted), "sorted"},              {to_string(SplitTest::density), "density"},
      {to_string(SplitTest::mahalanobis), "mahalanobis"}, {to_string(GateAdaptation::fixed), "fixed"},
      {to_string(GateAdaptation::mean), "mean"},         {to_string(GateAdaptation::full), "full"},
      {to_string(NewExpert::own_point), "own_point"},    {to_string(NewExpert::nearest), "nearest"},
      {to_string(NewExpert::random), "random"},          {to_string(Forgetting::weighted), "weighted"},
      {to_string(Forgetting::literal), "literal"},       {to_string(RlsCentre::origin), "origin"},
      {to_string(RlsCentre::gate), "gate"},              {to_string(PruneRule::protected_), "protected"},
      {to_string(PruneRule::swa), "swa"},                {to_string(ValidationRule::relative), "relative"},
      {to_string(ValidationRule::per_point), "per_point"}, {to_string(ValidationData::test), "test"},
      {to_string(ValidationData::day), "day"},           {to_string(EmInit::even), "even"},
      {to_string(EmInit::kmeanspp), "kmeans++"},         {to_string(EmInit::random), "random"},
      {to_string(GateVarianceRule::auto_), "auto"},      {to_string(GateVarianceRule::per_input), "per_input"},
  };
  for (const auto& [actual, expected] : names) CHECK(actual == expected);
}

TEST_CASE("learner_options and em_options follow the config") {
  const wsmoe::RunConfig defaults;
  const wsmoe::LearnerOptions standard = wsmoe::learner_options(defaults);
  CHECK(standard.wake_enabled);
  CHECK(standard.sleep_enabled);

  const wsmoe::RunConfig config = parse(kEverythingChanged);
  const wsmoe::LearnerOptions options = wsmoe::learner_options(config);
  CHECK_FALSE(options.wake_enabled);   // online.enabled = false
  CHECK_FALSE(options.sleep_enabled);  // method = online
  CHECK(wsmoe::learner_options(parse(R"({"method": "em"})")).sleep_enabled == false);
  CHECK(options.epochs == 5);
  CHECK(options.order == wsmoe::Order::sorted);
  CHECK(options.split_column == 1);
  CHECK(options.archiving);
  CHECK(options.online.window == 7.5);
  CHECK(options.online.expert_init_range == 0.5);  // from em.expert_init_range
  CHECK(options.pruning.rule == wsmoe::PruneRule::swa);
  CHECK(options.pruning.merge_level == 0.5);
  CHECK(options.optimization.max_bound == 2.5);
  CHECK(options.optimization.bound_share == wsmoe::BoundShare::evidence);
  CHECK(options.optimization.expert_kl == wsmoe::ExpertKl::gate);
  CHECK(options.optimization.bound_priors);
  CHECK(options.optimization.keep_underdetermined);
  CHECK(options.optimization.keep_undetermined_directions);
  CHECK(options.optimization.covariance_floor == 0.25);
  CHECK(options.optimization.evidence == wsmoe::Evidence::remembered);
  CHECK(options.optimization.evidence_decay == 0.5);
  CHECK(options.sleep.max_cycles == 7);
  CHECK(options.validation.data == wsmoe::ValidationData::day);
  CHECK(options.validation.replay == 0.5);

  const wsmoe::EmOptions em = wsmoe::em_options(config);
  CHECK(em.experts == 5);
  CHECK(em.iterations == 12);
  CHECK(em.init == wsmoe::EmInit::kmeanspp);
  CHECK(std::get<double>(em.gate_variance) == 0.125);
  CHECK(em.expert_init_range == 0.5);
  CHECK(em.expert_variance == 0.3);  // from online.expert_variance
  CHECK(em.learn_expert_variance);   // from optimization.learn_expert_variance
}
