/// The run config's schema table (see config_schema.hpp). Each key is one entry below, in the order of
/// the config document; the builders turn a field accessor, a range and the key's texts into its reader
/// and its value. This file is long because it is the table: one entry per key.
#include "experiment/config_schema.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "experiment/auto_values.hpp"
#include "experiment/config_json.hpp"
#include "experiment/number_text.hpp"
#include "experiment/tasks.hpp"

// The entries name only the members they set (designated initializers); the others keep their member
// defaults on purpose, which GCC's -Wmissing-field-initializers would report for every entry.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace wsmoe {
namespace {

using nlohmann::json;

constexpr std::int64_t kMaxSeed = std::numeric_limits<std::int64_t>::max();  // 2^63 − 1, a signed 64-bit column
constexpr auto kDayMethods = {MethodKind::online, MethodKind::wake_sleep};
constexpr auto kNightMethods = {MethodKind::wake_sleep};

std::string leaf_of(const std::string& path) { return path.substr(path.rfind('.') + 1); }

// ---- builders -------------------------------------------------------------------
// `get` is a generic lambda returning the field of a (const or not) RunConfig: [](auto& c) -> auto& {...}.

template <class Get>
ConfigKey boolean(std::string path, Get get, std::string meaning, std::optional<KeyUi> ui = std::nullopt) {
  ConfigKey key{.path = std::move(path), .type = KeyType::boolean, .meaning = std::move(meaning), .ui = std::move(ui)};
  key.read = [get, leaf = key.leaf()](JsonReader& parent, RunConfig& config, ConfigSource) {
    parent.read_bool(leaf, get(config));
  };
  key.value = [get](const RunConfig& config) -> json { return get(config); };
  return key;
}

template <class Get>
ConfigKey number(std::string path, Get get, Range range, std::string meaning, std::optional<KeyUi> ui = std::nullopt) {
  ConfigKey key{.path = std::move(path), .type = KeyType::number, .meaning = std::move(meaning), .range = range,
                .ui = std::move(ui)};
  key.read = [get, range, leaf = key.leaf()](JsonReader& parent, RunConfig& config, ConfigSource) {
    parent.read_number(leaf, get(config), range);
  };
  key.value = [get](const RunConfig& config) -> json { return get(config); };
  return key;
}

template <class Get>
ConfigKey integer(std::string path, Get get, IntRange range, std::string meaning,
                  std::optional<KeyUi> ui = std::nullopt) {
  ConfigKey key{.path = std::move(path), .type = KeyType::integer, .meaning = std::move(meaning),
                .integer_range = range, .ui = std::move(ui)};
  key.read = [get, range, leaf = key.leaf()](JsonReader& parent, RunConfig& config, ConfigSource) {
    parent.read_integer(leaf, get(config), range);
  };
  key.value = [get](const RunConfig& config) -> json { return get(config); };
  return key;
}

template <class Get>
ConfigKey enumeration(std::string path, Get get, std::string meaning, std::optional<KeyUi> ui = std::nullopt) {
  using Enum = std::remove_cvref_t<decltype(get(std::declval<RunConfig&>()))>;
  ConfigKey key{.path = std::move(path), .type = KeyType::enumeration, .meaning = std::move(meaning),
                .values = enum_name_list<Enum>(), .ui = std::move(ui)};
  key.read = [get, leaf = key.leaf()](JsonReader& parent, RunConfig& config, ConfigSource) {
    parent.read_enum(leaf, get(config));
  };
  key.value = [get](const RunConfig& config) -> json { return to_string(get(config)); };
  return key;
}

/// A key read and written by its parent (dataset.*, init_model.*): `read` reads it from the parent's object.
ConfigKey child(ConfigKey key) {
  key.written_by_parent = true;
  return key;
}

KeyUi ui(std::string label, std::string group, std::string control, std::string help = "") {
  return KeyUi{.label = std::move(label), .group = std::move(group), .control = std::move(control),
               .help = std::move(help)};
}

KeyUi with_testid(KeyUi ui, std::string testid) {
  ui.testid = std::move(testid);
  return ui;
}

KeyUi for_methods(KeyUi ui, std::initializer_list<MethodKind> methods) {
  ui.methods.assign(methods.begin(), methods.end());
  return ui;
}

KeyUi labelled(KeyUi ui, std::vector<std::pair<std::string, std::string>> value_labels) {
  ui.value_labels = std::move(value_labels);
  return ui;
}

KeyUi sci(std::string label, std::string group, int slider_low, int slider_high, std::string help = "") {
  KeyUi result = ui(std::move(label), std::move(group), "sci", std::move(help));
  result.slider = {slider_low, slider_high};
  return result;
}

// ---- the special keys -------------------------------------------------------------

/// A string in the dataset position is a CSV path (CLI only) when it names a file.
bool looks_like_path(const std::string& text) {
  return text.ends_with(".csv") || text.find('/') != std::string::npos;
}

/// dataset.path / dataset.test_path: CLI only.
void read_path(JsonReader& reader, const std::string& key, ConfigSource source, std::string& out) {
  if (source == ConfigSource::rest && reader.find(key) != nullptr) {
    reader.raise(FieldErrorKind::invalid, reader.path(key),
                 reader.path(key) + " is not accepted over REST; upload the CSV and use its name");
  }
  reader.read_string(key, out);
}

void read_children(JsonReader& reader, const std::string& parent, RunConfig& config, ConfigSource source) {
  for (const ConfigKey& key : config_keys())
    if (key.written_by_parent && key.section() == parent) key.read(reader, config, source);
}

void read_dataset(JsonReader& top, RunConfig& config, ConfigSource source) {
  const json* value = top.find("dataset");
  if (value == nullptr) return;
  DatasetSpec& spec = config.dataset;
  if (value->is_string()) {
    std::string text = top.string(*value, "dataset");
    if (source == ConfigSource::cli && looks_like_path(text)) {
      spec.name.clear();
      spec.path = std::move(text);
    } else {
      spec.name = std::move(text);
    }
    spec.outputs = default_output_count(spec.name);
    return;
  }
  if (!value->is_object()) top.fail("dataset", "a name or an object", *value);
  JsonReader reader(*value, "dataset", top.raiser());
  reader.exclusive({"name", "path"});
  reader.exclusive({"test", "test_path", "test_fraction"});
  read_children(reader, "dataset", config, source);
  if (!spec.path.empty()) spec.name.clear();
  if (!reader.has("outputs")) spec.outputs = default_output_count(spec.name);
  reader.finish();
}

json dataset_to_json(const DatasetSpec& spec) {
  const bool name_only = spec.path.empty() && spec.test_name.empty() && spec.test_path.empty() &&
                         !spec.test_fraction && spec.outputs == default_output_count(spec.name) &&
                         spec.day_column.empty();
  // A name that reads as a path on the command line keeps the object form.
  if (name_only && !looks_like_path(spec.name)) return spec.name;
  json object = json::object();
  if (!spec.name.empty()) object["name"] = spec.name;
  if (!spec.path.empty()) object["path"] = spec.path;
  if (!spec.test_name.empty()) object["test"] = spec.test_name;
  if (!spec.test_path.empty()) object["test_path"] = spec.test_path;
  if (spec.test_fraction) object["test_fraction"] = *spec.test_fraction;
  object["outputs"] = spec.outputs;
  if (!spec.day_column.empty()) object["day_column"] = spec.day_column;
  return object;
}

json text_or_null(const std::string& text) { return text.empty() ? json(nullptr) : json(text); }

void read_init_model(JsonReader& top, RunConfig& config, ConfigSource source) {
  const json* value = top.find("init_model");
  if (value == nullptr || value->is_null()) return;
  config.init_model = InitModelRef{};
  if (source == ConfigSource::cli) {
    if (!value->is_string()) top.fail("init_model", "a model.json path or null on the command line", *value);
    config.init_model->path = top.string(*value, "init_model");
    return;
  }
  if (!value->is_object()) {
    top.fail("init_model", R"({"run": id, "trial": T} or null over REST (paths are not accepted))", *value);
  }
  JsonReader reader(*value, "init_model", top.raiser());
  if (!reader.has("run")) {
    reader.raise(FieldErrorKind::missing, "init_model.run", "init_model.run is required (the id of a run)");
  }
  read_children(reader, "init_model", config, source);
  reader.finish();
}

json init_model_to_json(const std::optional<InitModelRef>& ref) {
  if (!ref) return nullptr;
  if (ref->run) return {{"run", *ref->run}, {"trial", ref->trial}};
  return ref->path;
}

/// em.gate_variance: "auto", "per_input" or a positive number.
ConfigKey em_gate_variance() {
  ConfigKey key{.path = "em.gate_variance",
                .type = KeyType::number,
                .meaning = "each input's variance / K, each input's variance / D, or that number",
                .range = positive(),
                .alternatives = enum_name_list<GateVarianceRule>(),
                .ui = labelled(ui("Gate variance", "em", "number_or_rule",
                                  "auto: variance/K, per_input: variance/D, or a number"),
                               {{"auto", "auto (input variance / K)"}, {"per_input", "per_input (input variance / D)"}})};
  key.read = [](JsonReader& parent, RunConfig& config, ConfigSource) {
    const json* value = parent.find("gate_variance");
    if (value == nullptr) return;
    const std::string path = parent.path("gate_variance");
    if (value->is_number()) {
      config.em.gate_variance = parent.number(*value, path, positive());
    } else {
      config.em.gate_variance = parent.enumeration<GateVarianceRule>(*value, path, "a positive number");
    }
  };
  key.value = [](const RunConfig& config) -> json {
    if (const auto* rule = std::get_if<GateVarianceRule>(&config.em.gate_variance)) return to_string(*rule);
    return std::get<double>(config.em.gate_variance);
  };
  return key;
}

/// An `online` number that may also be "auto" (auto_values.hpp): the rule joins its meaning.
ConfigKey number_or_auto(std::string_view path, Range range, const std::string& meaning, KeyUi key_ui) {
  const auto found = std::find_if(auto_keys().begin(), auto_keys().end(), [&](const AutoKey& k) { return k.path == path; });
  if (found == auto_keys().end()) throw std::logic_error("no auto rule for " + std::string(path));
  const AutoKey& rule = *found;
  key_ui.control = "number_or_rule";
  key_ui.value_labels = {{"auto", "auto (from the data)"}};
  ConfigKey key{.path = std::string(path),
                .type = KeyType::number,
                .meaning = meaning + "; `auto`: " + rule.rule + " (see *Automatic values*)",
                .range = range,
                .alternatives = {"auto"},
                .ui = std::move(key_ui)};
  key.read = [&rule, range, leaf = key.leaf()](JsonReader& parent, RunConfig& config, ConfigSource) {
    const json* value = parent.find(leaf);
    if (value == nullptr) return;
    const std::string where = parent.path(leaf);
    if (value->is_string() && value->get<std::string>() == "auto") {
      config.online_auto.*rule.automatic = true;
      return;
    }
    if (!value->is_number()) parent.fail(where, "\"auto\" or a number " + range.text(), *value);
    config.online.*rule.value = parent.number(*value, where, range);
    config.online_auto.*rule.automatic = false;
  };
  key.value = [&rule](const RunConfig& config) -> json {
    if (config.online_auto.*rule.automatic) return "auto";
    return config.online.*rule.value;
  };
  return key;
}

/// The number a `days` value gives; raises unless it is an integer in range.
int read_days(const JsonReader& top, const json& value) {
  return static_cast<int>(top.integer(value, "days", between(1, ConfigLimits::max_days), ConfigLimits::max_days));
}

/// days: an integer; with `split: column` also absent or null, left to the data (config.hpp's
/// RunConfig::days). The `split` key, read after it, decides what a null means.
ConfigKey days_key() {
  ConfigKey key{.path = "days",
                .type = KeyType::integer,
                .meaning = "day-night cycles (`online`, `wake_sleep`); at most the number of training samples; with "
                           "`split: column` absent (as many as the day column has values) or that number",
                .integer_range = between(1, ConfigLimits::max_days),
                .ui = with_testid(for_methods(ui("Days", "common", "int", "Day-night cycles"), kDayMethods), "days")};
  key.read = [](JsonReader& top, RunConfig& config, ConfigSource) {
    const json* value = top.find("days");
    if (value != nullptr && !value->is_null()) config.days = read_days(top, *value);
  };
  key.value = [](const RunConfig& config) { return config.days ? json(*config.days) : json(); };
  return key;
}

/// split: `column` without `days` (absent or null) takes as many days as the data has; any other split
/// refuses a null `days`.
ConfigKey split_key() {
  ConfigKey key = enumeration(
      "split", [](auto& c) -> auto& { return c.split; },
      "how training data is cut into days: sorted along `split_column`, at random, or one day per value of "
      "`dataset.day_column` in ascending order",
      with_testid(for_methods(labelled(ui("Split into days", "common", "enum"),
                                       {{"contiguous", "Contiguous"}, {"random", "Random"}, {"column", "By the day column"}}),
                              kDayMethods),
                  "split"));
  key.read = [](JsonReader& top, RunConfig& config, ConfigSource) {
    top.read_enum("split", config.split);
    const json* days = top.find("days");
    const bool null_days = days != nullptr && days->is_null();
    if (config.split == SplitMode::column && (days == nullptr || null_days)) config.days.reset();
    if (config.split != SplitMode::column && null_days) (void)read_days(top, *days);  // raises: not an integer
  };
  return key;
}

/// online.split_test, which also checks the threshold: the Mahalanobis test compares a χ² tail
/// probability with it, so it must be below 1 (whichever of the two keys the config sets).
ConfigKey online_split_test() {
  ConfigKey key = enumeration(
      "online.split_test", [](auto& c) -> auto& { return c.online.split_test; },
      "`density`: no gate has p_j(x) ≥ threshold (the thesis); `mahalanobis`: for every gate P(χ²_D > d_j²(x)) < "
      "threshold (scale-free)",
      labelled(ui("Split test", "online", "enum"), {{"density", "Density (thesis)"}, {"mahalanobis", "Mahalanobis (χ² tail)"}}));
  key.check = [](JsonReader& section, const RunConfig& config) {
    if (config.online.split_test == SplitTest::mahalanobis && !(config.online.splitting_threshold < 1.0)) {
      const std::string path = section.path("splitting_threshold");
      section.raise(FieldErrorKind::invalid, path,
                    path + R"( must be in (0, 1) when online.split_test is "mahalanobis" (got )" +
                        format_number(config.online.splitting_threshold) + ")");
    }
  };
  return key;
}

// ---- the table --------------------------------------------------------------------

std::vector<ConfigKey> build_keys() {
  std::vector<ConfigKey> keys;
  keys.push_back(enumeration(
      "profile", [](auto& c) -> auto& { return c.profile; },
      "the defaults the other keys take: `default` (this version's) or `thesis` (the thesis' sine set-up, "
      "frozen; every preset of Tables 6.1–6.5 uses it)",
      with_testid(labelled(ui("Profile", "common", "enum", "Which defaults the keys you do not set take"),
                           {{"default", "Default"}, {"thesis", "Thesis (frozen)"}}),
                  "profile")));

  ConfigKey dataset{.path = "dataset",
                    .type = KeyType::dataset,
                    .meaning = "a built-in task (" + builtin_dataset_names() +
                               ") or an uploaded name; CLI also a CSV path",
                    .allowed = "name, or object (below)",
                    .ui = with_testid(ui("Dataset", "common", "dataset", "A built-in task or an uploaded CSV"),
                                      "dataset")};
  dataset.read = read_dataset;
  dataset.value = [](const RunConfig& c) -> json { return dataset_to_json(c.dataset); };
  keys.push_back(std::move(dataset));
  ConfigKey dataset_name{.path = "dataset.name", .type = KeyType::string,
                         .meaning = "the built-in or uploaded dataset; excludes `path`", .allowed = "a name"};
  dataset_name.read = [](JsonReader& r, RunConfig& c, ConfigSource) { r.read_string("name", c.dataset.name); };
  dataset_name.value = [](const RunConfig& c) { return text_or_null(c.dataset.name); };
  keys.push_back(child(std::move(dataset_name)));
  ConfigKey dataset_path{.path = "dataset.path", .type = KeyType::string,
                         .meaning = "CLI only: a training CSV; excludes `name`", .allowed = "a file path"};
  dataset_path.read = [](JsonReader& r, RunConfig& c, ConfigSource s) { read_path(r, "path", s, c.dataset.path); };
  dataset_path.value = [](const RunConfig& c) { return text_or_null(c.dataset.path); };
  keys.push_back(child(std::move(dataset_path)));
  ConfigKey dataset_test{
      .path = "dataset.test", .type = KeyType::string,
      .meaning = "an uploaded dataset used as the test set; excludes `test_path` and `test_fraction`",
      .allowed = "a name",
      .ui = ui("Test set", "data", "dataset_test",
               "The dataset’s own test set (sine), its training points, a fraction held out, or an uploaded CSV")};
  dataset_test.ui->initial = "default";
  dataset_test.read = [](JsonReader& r, RunConfig& c, ConfigSource) { r.read_string("test", c.dataset.test_name); };
  dataset_test.value = [](const RunConfig& c) { return text_or_null(c.dataset.test_name); };
  keys.push_back(child(std::move(dataset_test)));
  ConfigKey dataset_test_path{.path = "dataset.test_path", .type = KeyType::string,
                              .meaning = "CLI only: a test CSV", .allowed = "a file path"};
  dataset_test_path.read = [](JsonReader& r, RunConfig& c, ConfigSource s) {
    read_path(r, "test_path", s, c.dataset.test_path);
  };
  dataset_test_path.value = [](const RunConfig& c) { return text_or_null(c.dataset.test_path); };
  keys.push_back(child(std::move(dataset_test_path)));
  ConfigKey test_fraction{.path = "dataset.test_fraction", .type = KeyType::number,
                          .meaning = "hold out this fraction of the training rows as the test set; 0 tests on the "
                                     "training points. Absent, a dataset without a test set of its own is tested "
                                     "on a holdout of " + format_number(kDefaultHoldoutFraction) +
                                     " of its rows in the `default` profile and on its training points in `thesis`",
                          .range = right_open_interval(0.0, 1.0),
                          .ui = ui("Test fraction", "data", "number", "In [0, 1), held out when chosen above; 0: the training points")};
  test_fraction.ui->initial = 0.25;
  test_fraction.read = [](JsonReader& r, RunConfig& c, ConfigSource) {
    if (const json* value = r.find("test_fraction"))
      c.dataset.test_fraction = r.number(*value, r.path("test_fraction"), right_open_interval(0.0, 1.0));
  };
  test_fraction.value = [](const RunConfig& c) { return c.dataset.test_fraction ? json(*c.dataset.test_fraction) : json(); };
  keys.push_back(child(std::move(test_fraction)));
  keys.push_back(child(integer(
      "dataset.outputs", [](auto& c) -> auto& { return c.dataset.outputs; }, from(1),
      "the number of target columns, the last ones of the CSV (a generated task: its own number)",
      ui("Outputs", "data", "int", "Target columns: the last ones of the CSV"))));
  ConfigKey day_column{.path = "dataset.day_column", .type = KeyType::string,
                       .meaning = "the header name of the column that labels each row's day, neither input nor "
                                  "output (default: the built-in task's own, if any); the days of `split: column`",
                       .allowed = "a column name"};
  day_column.read = [](JsonReader& r, RunConfig& c, ConfigSource) { r.read_string("day_column", c.dataset.day_column); };
  day_column.value = [](const RunConfig& c) { return text_or_null(c.dataset.day_column); };
  keys.push_back(child(std::move(day_column)));

  keys.push_back(enumeration(
      "method", [](auto& c) -> auto& { return c.method; }, "docs/design.md §5",
      with_testid(labelled(ui("Method", "common", "enum"),
                           {{"wake_sleep", "Wake-sleep"}, {"online", "Online only"}, {"em", "EM (batch)"}}),
                  "method")));
  keys.push_back(integer(
      "trials", [](auto& c) -> auto& { return c.trials; }, between(1, ConfigLimits::max_trials),
      "trials with seeds `seed` … `seed+trials−1`",
      with_testid(ui("Trials", "common", "int", "Seeds seed, seed+1, …"), "trials")));
  keys.push_back(integer(
      "seed", [](auto& c) -> auto& { return c.seed; }, between(0, kMaxSeed), "the first trial's seed",
      with_testid(ui("Seed", "common", "int", "Of the first trial"), "seed")));
  keys.push_back(integer(
      "threads", [](auto& c) -> auto& { return c.threads; }, between(0, ConfigLimits::max_threads),
      "OpenMP threads across trials (0 = all cores); results do not depend on it",
      ui("Threads", "data", "int", "0 = all cores; results do not depend on it")));
  keys.push_back(days_key());
  keys.push_back(split_key());
  keys.push_back(integer(
      "split_column", [](auto& c) -> auto& { return c.split_column; }, from(0),
      "the input column that `contiguous`, `order: sorted` and retention use",
      with_testid(ui("Split column", "common", "column", "For contiguous days"), "split-column")));
  keys.push_back(integer(
      "epochs", [](auto& c) -> auto& { return c.epochs; }, between(1, ConfigLimits::max_epochs),
      "passes over each day's data", ui("Epochs", "data", "int", "Passes over each day’s data")));
  keys.push_back(enumeration(
      "order", [](auto& c) -> auto& { return c.order; },
      "presentation order by day (a new random order each epoch, or sorted along `split_column`)",
      labelled(ui("Order", "data", "enum"),
               {{"shuffled", "Shuffled each epoch"}, {"sorted", "Sorted along the split column"}})));
  keys.push_back(boolean(
      "standardize", [](auto& c) -> auto& { return c.standardize; },
      "z-score inputs and outputs with training statistics; results are reported in the original units",
      ui("Standardize (z-scores)", "data", "bool", "Inputs and outputs from training statistics; metrics in original units")));
  keys.push_back(boolean(
      "archiving", [](auto& c) -> auto& { return c.archiving; },
      "keep all days' data and sleep on all of it (off: only today's data is ever held)",
      ui("Archiving", "data", "bool", "Keep all days’ data and sleep on all of it")));

  ConfigKey init_model{.path = "init_model",
                       .type = KeyType::init_model,
                       .meaning = "start from a saved model; its days, ages and slow wave state carry on",
                       .allowed = "CLI: a model.json path; REST: `{\"run\": id, \"trial\": T}`; null",
                       .ui = ui("Initial model", "init", "init_model",
                                "A finished run’s model; its days, ages and slow wave state carry on")};
  init_model.read = read_init_model;
  init_model.value = [](const RunConfig& c) { return init_model_to_json(c.init_model); };
  keys.push_back(std::move(init_model));
  ConfigKey init_run{.path = "init_model.run", .type = KeyType::integer, .meaning = "REST: the id of a finished run",
                     .integer_range = from(0)};
  init_run.read = [](JsonReader& r, RunConfig& c, ConfigSource) {
    std::int64_t run = -1;  // stays below the range when absent
    r.read_integer("run", run, from(0));
    if (run >= 0) c.init_model->run = run;
  };
  init_run.value = [](const RunConfig& c) { return c.init_model && c.init_model->run ? json(*c.init_model->run) : json(); };
  keys.push_back(child(std::move(init_run)));
  ConfigKey init_trial{.path = "init_model.trial", .type = KeyType::integer,
                       .meaning = "REST: which trial's model of that run", .integer_range = between(0, ConfigLimits::max_trials - 1)};
  init_trial.read = [](JsonReader& r, RunConfig& c, ConfigSource) {
    r.read_integer("trial", c.init_model->trial, between(0, ConfigLimits::max_trials - 1));
  };
  init_trial.value = [](const RunConfig& c) { return c.init_model ? c.init_model->trial : InitModelRef{}.trial; };
  keys.push_back(child(std::move(init_trial)));

  // online — learning by day (docs/design.md §3)
  keys.push_back(boolean(
      "online.enabled", [](auto& c) -> auto& { return c.online_enabled; }, "the wake phase switch",
      ui("Wake phase enabled", "online", "bool")));
  keys.push_back(number(
      "online.splitting_threshold", [](auto& c) -> auto& { return c.online.splitting_threshold; }, positive(),
      "a new expert when no gate reaches it (below 1 for `mahalanobis`)",
      with_testid(for_methods(sci("Splitting threshold", "common", -200, 2, "A new expert where no gate’s density reaches it"),
                              kDayMethods),
                  "splitting-threshold")));
  keys.push_back(online_split_test());
  keys.push_back(enumeration(
      "online.split_covariance", [](auto& c) -> auto& { return c.online.split_covariance; },
      "the covariance the split test measures with: `gate_variance·I` around μ_j, or the gate's current Σ_j "
      "(literal). See *pitfalls*",
      labelled(ui("Split covariance", "online", "enum"),
               {{"initial", "Initial (gate_variance·I)"}, {"gate", "Gate’s current Σ (literal)"}})));
  keys.push_back(number(
      "online.forgetting_factor", [](auto& c) -> auto& { return c.online.forgetting_factor; },
      left_open_interval(0.0, 1.0), "λ of RLS (3.8)", ui("Forgetting factor λ", "online", "number", "In (0, 1]")));
  keys.push_back(number_or_auto("online.window", at_least(1.0), "L of (4.1), (4.4)",
                                 ui("Window L", "online", "", "At least 1")));
  keys.push_back(number_or_auto("online.p_init", positive(), "P = p_init·I for a new expert",
                                 ui("P init", "online", "", "P = p_init·I for a new expert")));
  keys.push_back(number_or_auto("online.gate_variance", positive(), "Σ = gate_variance·I for a new expert",
                                 ui("Gate variance", "online", "", "Σ = gate_variance·I for a new expert")));
  keys.push_back(number_or_auto("online.expert_variance", positive(), "σ² of every expert (also EM's)",
                                 ui("Expert variance σ²", "online", "", "Every expert’s (also EM’s)")));
  keys.push_back(integer(
      "online.init_experts", [](auto& c) -> auto& { return c.online.init_experts; },
      between(0, ConfigLimits::max_experts), "the first n samples of a fresh model each create an expert",
      ui("Initial experts", "online", "int", "The first n samples each create an expert")));
  keys.push_back(enumeration(
      "online.gate_adaptation", [](auto& c) -> auto& { return c.online.gate_adaptation; },
      "gates by day: keep μ and Σ (α and D_j still update) / move μ only / literal (4.2)–(4.3)",
      labelled(ui("Gate adaptation", "online", "enum"),
               {{"fixed", "Fixed"}, {"mean", "Mean only"}, {"full", "Full (literal 4.2–4.3)"}})));
  keys.push_back(enumeration(
      "online.new_expert", [](auto& c) -> auto& { return c.online.new_expert; },
      "a new expert's β: predicts its own point ([0; y]) / copies the nearest gate's expert / uniform in "
      "±`em.expert_init_range` (literal)",
      labelled(ui("New expert β", "online", "enum"),
               {{"own_point", "Own point"}, {"nearest", "Copy nearest"}, {"random", "Random (literal)"}})));
  keys.push_back(enumeration(
      "online.forgetting", [](auto& c) -> auto& { return c.online.forgetting; },
      "RLS forgetting λ_eff = 1 − (1−λ)·h_j, or λ for every step (literal)",
      labelled(ui("RLS forgetting", "online", "enum"), {{"weighted", "Weighted by h_j"}, {"literal", "Literal λ"}})));
  keys.push_back(enumeration(
      "online.rls_centre", [](auto& c) -> auto& { return c.online.rls_centre; },
      "the coordinates an expert's RLS regresses on (β is stored in x̃ = [x; 1] either way): `origin` (the "
      "thesis), x̃ = [x; 1], so P = p_init·I is a prior on the intercept at x = 0 and on raw inputs far from 0 "
      "a slope along a direction the expert's data do not vary in absorbs intercept corrections; `gate` (RFWR's "
      "centring), z = [x − μ_j; 1], so p_init means the same wherever the data lie and such a slope keeps its prior",
      labelled(ui("RLS centre", "online", "enum"), {{"origin", "Origin [x; 1] (thesis)"}, {"gate", "Gate mean [x − μ; 1]"}})));
  keys.push_back(number(
      "online.active_threshold", [](auto& c) -> auto& { return c.online.active_threshold; }, at_least(0.0),
      "experts with h_j below it skip the μ, Σ and RLS updates (α_j and D_j still decay)",
      sci("Active threshold", "online", -30, 0, "Experts with h_j below it skip the μ, Σ and RLS updates")));

  // pruning (docs/design.md §4 step 1)
  keys.push_back(boolean(
      "pruning.enabled", [](auto& c) -> auto& { return c.pruning.enabled; }, "the pruning phase switch",
      ui("Pruning enabled", "pruning", "bool")));
  keys.push_back(number(
      "pruning.threshold", [](auto& c) -> auto& { return c.pruning.threshold; }, at_least(0.0),
      "the slow wave activity below which an expert is pruned (see `rule`)",
      with_testid(for_methods(sci("Pruning threshold", "common", -30, 0, "Prune experts whose slow wave activity is below it"),
                              kNightMethods),
                  "pruning-threshold")));
  keys.push_back(enumeration(
      "pruning.rule", [](auto& c) -> auto& { return c.pruning.rule; },
      "`protected`: prune k when its gate covers today's data (Σ_n g_k(x_n) ≥ 1) and ζ_k < threshold; `swa` "
      "(the thesis): prune k when ζ_k/t_k² < threshold; `merge`: prune nothing, merge neighbouring experts "
      "when a likelihood-ratio test on their sufficient statistics cannot tell one line from two (at "
      "`merge_level`; docs/continual.md)",
      labelled(ui("Rule", "pruning", "enum"),
               {{"protected", "Protected"}, {"swa", "ζ/t² (thesis)"}, {"merge", "Merge neighbours"}})));

  keys.push_back(number(
      "pruning.merge_level", [](auto& c) -> auto& { return c.pruning.merge_level; }, open_interval(0.0, 1.0),
      "`rule: merge`: the level of the likelihood-ratio test; a pair merges when the extra residual of one "
      "line over two, in units of the model's residual variance, stays below the χ² quantile with this tail "
      "(higher merges less)",
      ui("Merge test level", "pruning", "number", "In (0, 1); higher merges less")));

  // optimization (docs/design.md §4 step 2)
  keys.push_back(boolean(
      "optimization.enabled", [](auto& c) -> auto& { return c.optimization.enabled; }, "the optimisation phase switch",
      ui("Optimization enabled", "optimization", "bool")));
  keys.push_back(boolean(
      "optimization.bounds", [](auto& c) -> auto& { return c.optimization.bounds; },
      "KL trust regions; false = plain EM on today's data",
      with_testid(for_methods(ui("KL bounds", "common", "bool", "Trust regions; off: plain EM"), kNightMethods),
                  "bounds")));
  keys.push_back(number(
      "optimization.max_bound", [](auto& c) -> auto& { return c.optimization.max_bound; }, at_least(0.0),
      "ε_k = max_bound·ζ_k",
      with_testid(for_methods(ui("Max bound", "common", "number", "ε_k = max_bound·ζ_k"), kNightMethods),
                  "max-bound")));
  keys.push_back(integer(
      "optimization.iterations", [](auto& c) -> auto& { return c.optimization.iterations; },
      between(0, ConfigLimits::max_iterations), "EM iterations per cycle",
      ui("EM iterations per cycle", "optimization", "int")));
  keys.push_back(boolean(
      "optimization.time_consolidation", [](auto& c) -> auto& { return c.optimization.time_consolidation; },
      "ε_k ← ε_k / t_k²", ui("Time consolidation (ε/t²)", "optimization", "bool")));
  keys.push_back(enumeration(
      "optimization.bound_share", [](auto& c) -> auto& { return c.optimization.bound_share; },
      "ζ_k of ε_k = max_bound·ζ_k: `activity` (the thesis), the expert's share of the day's slow wave activity "
      "normalised over the experts, so the fewer experts a day reaches the looser each bound; `evidence`, "
      "today's share of the expert's own evidence n_k/(n_k + W_k), n_k its responsibility mass today and W_k "
      "the weight it remembers (`evidence: remembered`; else 0, so every expert today reaches may move to "
      "max_bound)",
      labelled(ui("Bound share ζ", "optimization", "enum"),
               {{"activity", "Share of activity (thesis)"}, {"evidence", "Today’s share of its evidence"}})));
  keys.push_back(enumeration(
      "optimization.expert_kl", [](auto& c) -> auto& { return c.optimization.expert_kl; },
      "the inputs an expert's KL bound (4.31) averages over: today's data (the thesis; an expert away from "
      "today's points may then turn its line freely in its own region) or inputs drawn from the expert's "
      "reference gate (docs/design.md §4 step 2)",
      labelled(ui("Expert KL over", "optimization", "enum"), {{"data", "Today’s data (thesis)"}, {"gate", "Its gate"}})));
  keys.push_back(boolean(
      "optimization.bound_priors", [](auto& c) -> auto& { return c.optimization.bound_priors; },
      "bounded EM: the priors α move only as far as KL(α_ref ‖ α) ≤ Σ_k ε_k, the sum of the experts' bounds "
      "(the experts today does not reach keep theirs; docs/design.md §4 step 2); false (the thesis) sets α by "
      "(2.14) however small the bounds, so a night whose gates and lines cannot move may still hand the prior "
      "mass to the experts today reaches",
      ui("Bound the priors", "optimization", "bool", "Bounded EM: α within the bounds too")));
  keys.push_back(boolean(
      "optimization.keep_underdetermined", [](auto& c) -> auto& { return c.optimization.keep_underdetermined; },
      "unbounded EM (`bounds: false`): an expert with fewer effective points N_k than D + 1 keeps its line "
      "(a generalised EM step); false (the thesis) refits it by weighted least squares to the few far points "
      "that reach it, which in issue 14's search ended plain-EM nights at RMSE up to 10⁵",
      ui("Keep underdetermined experts", "optimization", "bool", "Unbounded EM: N_k < D + 1 keeps β")));
  keys.push_back(boolean(
      "optimization.keep_undetermined_directions",
      [](auto& c) -> auto& { return c.optimization.keep_undetermined_directions; },
      "unbounded EM (`bounds: false`): an expert's line moves only along the directions its points determine "
      "(in its gate's whitened coordinates, those where the weighted gram's eigenvalue is at least 1: the points "
      "pin the prediction one gate standard deviation away as well as one point there would); along the others "
      "it keeps its values (a generalised EM step; the `default` profile). false (the thesis): every coefficient "
      "is refitted, so points along a trajectory set the slopes across it from their noise (docs/reliability.md: "
      "what it changes in issue 14's search)",
      ui("Keep undetermined directions", "optimization", "bool", "Unbounded EM: β moves where its points determine it")));
  keys.push_back(number(
      "optimization.covariance_floor", [](auto& c) -> auto& { return c.optimization.covariance_floor; },
      at_least(0.0),
      "unbounded EM (`bounds: false`): no eigenvalue of a gate's Σ below covariance_floor × `online.gate_variance` "
      "(a new expert's width, in the units the model learns in): the maximum-likelihood Σ under that constraint, "
      "its eigenvalues raised to the floor (a generalised EM step). 0 (both profiles): none, so a gate fitted to "
      "points along a trajectory can collapse onto it (docs/reliability.md)",
      ui("Covariance floor", "optimization", "number", "Unbounded EM: Σ ⪰ floor × gate variance")));
  keys.push_back(boolean(
      "optimization.learn_expert_variance", [](auto& c) -> auto& { return c.optimization.learn_expert_variance; },
      "learn σ_k² (unbounded EM and method `em` only)",
      ui("Learn expert variance", "optimization", "bool", "Unbounded EM and method em only")));
  keys.push_back(enumeration(
      "optimization.evidence", [](auto& c) -> auto& { return c.optimization.evidence; },
      "what the night's M-step fits each expert to: `today`'s points (the thesis) or `remembered`, today's "
      "points plus the weighted sufficient statistics the expert kept from earlier nights (incremental EM, no "
      "data stored; docs/continual.md)",
      labelled(ui("Evidence", "optimization", "enum"), {{"today", "Today’s points (thesis)"}, {"remembered", "Remembered"}})));
  keys.push_back(number(
      "optimization.evidence_decay", [](auto& c) -> auto& { return c.optimization.evidence_decay; },
      left_open_interval(0.0, 1.0),
      "with `evidence: remembered`, the factor a night's statistics are multiplied by at each later night (1: "
      "every night counts the same; below 1 the model can follow a task that changes)",
      ui("Evidence decay", "optimization", "number", "In (0, 1]")));

  // sleep, validation (docs/design.md §4 step 3)
  keys.push_back(integer(
      "sleep.max_cycles", [](auto& c) -> auto& { return c.sleep.max_cycles; }, between(1, ConfigLimits::max_cycles),
      "prune → optimise → validate cycles per night; a night stops early when a cycle prunes nothing or is rejected",
      ui("Max sleep cycles", "sleep", "int", "Prune → optimise → validate cycles per night")));
  keys.push_back(boolean(
      "validation.enabled", [](auto& c) -> auto& { return c.validation.enabled; }, "the validation phase switch",
      ui("Validation enabled", "sleep", "bool")));
  keys.push_back(number(
      "validation.tolerance", [](auto& c) -> auto& { return c.validation.tolerance; }, at_least(0.0),
      "how much worse the validation LL may get (see `rule`)", ui("Tolerance", "sleep", "number", "At least 0")));
  keys.push_back(enumeration(
      "validation.rule", [](auto& c) -> auto& { return c.validation.rule; },
      "`relative` (the thesis): reject when LL_after < LL_before − tolerance·\\|LL_before\\|; `per_point`: when the "
      "mean LL per point fell by more than tolerance; `per_point_rmse`: as `per_point`, or when the RMSE of the mean "
      "prediction Σ g_j ŷ_j rose by more than `rmse_tolerance` (a mixture's LL can rise while one expert's line far "
      "outside its data ruins the prediction)",
      labelled(ui("Rule", "sleep", "enum"),
               {{"relative", "Relative"}, {"per_point", "Per point"}, {"per_point_rmse", "Per point + RMSE"}})));
  keys.push_back(enumeration(
      "validation.data", [](auto& c) -> auto& { return c.validation.data; },
      "validate on the test set (the thesis), on today's data, or on a `holdout` of today's points that neither the "
      "day's learning nor the night's EM sees (see *What validation sees* below)",
      labelled(ui("Validate on", "sleep", "enum"),
               {{"test", "Test set (thesis)"}, {"day", "Today’s data"}, {"holdout", "Holdout of today’s data"}})));
  keys.push_back(number(
      "validation.rmse_tolerance", [](auto& c) -> auto& { return c.validation.rmse_tolerance; }, at_least(0.0),
      "`per_point_rmse`: reject a cycle when RMSE_after > (1 + rmse_tolerance)·RMSE_before on the validation data. "
      "0.05 lets a night cost at most 5 % of the prediction's error, the share the thesis' rule allows its LL: it "
      "keeps the small trades of error for likelihood EM makes and stops a ruined night (in issue 14's arm2 set-up "
      "one raised the test set's LL per point from −82.1 to −81.1 while its RMSE went from 1.54 to 5.02)",
      ui("RMSE tolerance", "sleep", "number", "Relative rise of the validation RMSE allowed (per_point_rmse)")));
  keys.push_back(number(
      "validation.holdout_fraction", [](auto& c) -> auto& { return c.validation.holdout_fraction; },
      open_interval(0.0, 1.0),
      "`holdout`: the fraction of each day's points withheld for validation, round(fraction·N) but at least one and "
      "at most N − 1 (a day of one point has none). 0.1 costs a tenth of the day's data and leaves 10 points to "
      "validate on from a day of 100",
      ui("Holdout fraction", "sleep", "number", "Share of each day's points only validation sees (holdout)")));
  keys.push_back(number(
      "validation.replay", [](auto& c) -> auto& { return c.validation.replay; }, at_least(0.0),
      "REM replay (core/replay.hpp): pseudo-points drawn from the gates of the experts today's data does not reach "
      "(Σ_n g_k(x_n) < 1), labelled by the model's prediction as the night begins, join the validation points: "
      "replay × n_v × (their prior mass / the others') of them (n_v the validation points), so a night that ruins "
      "an earlier region is rolled back. 0 (the thesis): validation sees today's points only (or the test set)",
      ui("Replay", "sleep", "number", "Pseudo-points of earlier regions in validation, relative to their prior mass")));

  // em — method em (docs/design.md §5, Table 6.3)
  keys.push_back(integer(
      "em.experts", [](auto& c) -> auto& { return c.em.experts; }, between(1, ConfigLimits::max_experts),
      "K; at most the number of training samples", ui("Experts K", "em", "int")));
  keys.push_back(integer(
      "em.iterations", [](auto& c) -> auto& { return c.em.iterations; }, between(0, ConfigLimits::max_iterations),
      "EM iterations", ui("Iterations", "em", "int")));
  keys.push_back(enumeration(
      "em.init", [](auto& c) -> auto& { return c.em.init; },
      "gate means evenly spaced over the range (D = 1; k-means++ for D > 1), k-means++ seeding, or K random inputs",
      labelled(ui("Initialisation", "em", "enum"),
               {{"even", "Even"}, {"kmeans++", "k-means++"}, {"random", "Random inputs"}})));
  keys.push_back(em_gate_variance());
  keys.push_back(number(
      "em.expert_init_range", [](auto& c) -> auto& { return c.em.expert_init_range; }, at_least(0.0),
      "β uniform in [−r, r]", ui("Expert init range", "em", "number", "β uniform in [−r, r]")));
  keys.push_back(enumeration(
      "em.first_step", [](auto& c) -> auto& { return c.em.first_step; },
      "the first E-step's responsibilities: the gate posteriors g_k(x_n), so every random expert is first fitted "
      "to its gate's region; or literal (2.12), where an expert whose random line misses its region never "
      "recovers (avg test RMSE with 20 experts: `gating` 0.066, `joint` 1.46)",
      labelled(ui("First E-step", "em", "enum"), {{"gating", "Gating"}, {"joint", "Joint (literal 2.12)"}})));
  return keys;
}

}  // namespace

std::string ConfigKey::leaf() const { return leaf_of(path); }
std::string ConfigKey::section() const { return path.substr(0, path.find('.')); }

const std::vector<ConfigKey>& config_keys() {
  static const std::vector<ConfigKey> keys = build_keys();
  return keys;
}

const ConfigKey* find_config_key(std::string_view path) {
  for (const ConfigKey& key : config_keys())
    if (key.path == path) return &key;
  return nullptr;
}

const std::vector<ConfigGroup>& config_groups() {
  static const std::vector<ConfigGroup> groups = {
      {"common", "Run", true, {}},
      {"data", "Dataset & schedule", false, {}},
      {"online", "Online learning (day)", false, {}},
      {"pruning", "Pruning (night)", false, {MethodKind::wake_sleep}},
      {"optimization", "Optimization (night)", false, {MethodKind::wake_sleep}},
      {"sleep", "Sleep & validation (night)", false, {MethodKind::wake_sleep}},
      {"em", "EM method", false, {MethodKind::em}},
      {"init", "Start from a model", false, {}},
  };
  return groups;
}

std::string profile_title(Profile profile) {
  switch (profile) {
    case Profile::default_: return "Default: this version's defaults (the thesis' values but where the suite found better)";
    case Profile::thesis: return "Thesis: the thesis' sine set-up (Rother 2017), frozen; every Table 6.1–6.5 preset uses it";
  }
  return "";
}

const json& default_profile_overrides() {
  // What this version changes from the thesis' values, each key with why (docs/config.md, docs/continual.md).
  static const json overrides = {
      // Issue 16: scale-free learning. The model learns in z-scores of the first day's data; a new expert
      // where no gate's χ² tail probability reaches the threshold; the widths, noise and prior from the
      // data (auto_values.hpp). Multiplying an input by a power of two changes nothing.
      {"standardize", true},
      {"online",
       {{"split_test", "mahalanobis"},
        {"splitting_threshold", 0.01},
        {"gate_variance", "auto"},
        {"expert_variance", "auto"},
        {"p_init", "auto"},
        {"window", "auto"}}},
      // Issue 14: a night's expert KL over today's data lets old experts' lines turn in their own regions,
      // plain EM refits experts that only far points reach and sets the slopes across a day's trajectory
      // from the noise, and a bounded night's α followed today's responsibilities however small its bounds.
      // Issue 15: the night fits each expert to what earlier nights fitted it to as well as to today's
      // points (evidence.hpp).
      {"optimization",
       {{"expert_kl", "gate"},
        {"keep_underdetermined", true},
        {"keep_undetermined_directions", true},
        {"bound_priors", true},
        {"evidence", "remembered"}}},
      // Issue 15: merge neighbours that one line explains, so the model's size follows the evidence (merging.hpp).
      {"pruning", {{"rule", "merge"}}},
      // Judge a night by the mean prediction too, on points neither the day nor the night learned (docs/config.md).
      {"validation", {{"rule", "per_point_rmse"}, {"data", "holdout"}}},
  };
  return overrides;
}

[[noreturn]] void raise_config_error(FieldErrorKind kind, const std::string& field, const std::string& message) {
  throw ConfigError(field, message, kind);
}

// ---- serving ----------------------------------------------------------------------

namespace {

json method_names(const std::vector<MethodKind>& methods) {
  json names = json::array();
  for (MethodKind method : methods) names.push_back(to_string(method));
  return names;
}

json ui_to_json(const KeyUi& ui) {
  json out = {{"label", ui.label}, {"group", ui.group}, {"control", ui.control}};
  if (!ui.testid.empty()) out["testid"] = ui.testid;
  if (!ui.help.empty()) out["help"] = ui.help;
  if (!ui.methods.empty()) out["methods"] = method_names(ui.methods);
  if (ui.slider) out["slider"] = {{"min", ui.slider->first}, {"max", ui.slider->second}};
  if (!ui.value_labels.empty()) {
    json labels = json::object();
    for (const auto& [value, label] : ui.value_labels) labels[value] = label;
    out["value_labels"] = labels;
  }
  if (!ui.initial.is_null()) out["initial"] = ui.initial;
  return out;
}

/// Each profile's default of `key`; empty for a parent's optional part (dataset.test_fraction), which
/// has none. Every other key has one, null included (init_model).
json defaults_of(const ConfigKey& key) {
  json defaults = json::object();
  for (const EnumName<Profile>& profile : enum_names(Profile{})) {
    json value = key.value(profile_defaults(profile.value));
    if (!value.is_null() || !key.written_by_parent) defaults[profile.name] = std::move(value);
  }
  return defaults;
}

void add_bounds(json& out, const ConfigKey& key) {
  if (key.range) {
    if (std::isfinite(key.range->low)) out["min"] = key.range->low, out["min_open"] = key.range->low_open;
    if (std::isfinite(key.range->high)) out["max"] = key.range->high, out["max_open"] = key.range->high_open;
  }
  if (key.integer_range) {
    out["min"] = key.integer_range->low, out["min_open"] = false;
    if (key.integer_range->high) out["max"] = *key.integer_range->high, out["max_open"] = false;
  }
}

}  // namespace

json schema_to_json() {
  json profiles = json::array();
  for (const EnumName<Profile>& profile : enum_names(Profile{}))
    profiles.push_back({{"name", profile.name},
                        {"title", profile_title(profile.value)},
                        {"untested_holdout", profile_defaults(profile.value).dataset.untested_holdout}});
  json groups = json::array();
  for (const ConfigGroup& group : config_groups()) {
    json out = {{"id", group.id}, {"title", group.title}};
    if (group.open) out["open"] = true;
    if (!group.methods.empty()) out["methods"] = method_names(group.methods);
    groups.push_back(std::move(out));
  }
  json keys = json::array();
  for (const ConfigKey& key : config_keys()) {
    json out = {{"key", key.path}, {"type", to_string(key.type)}, {"meaning", key.meaning}};
    if (json defaults = defaults_of(key); !defaults.empty()) out["defaults"] = std::move(defaults);
    add_bounds(out, key);
    if (!key.values.empty()) out["values"] = key.values;
    if (!key.alternatives.empty()) out["alternatives"] = key.alternatives;
    if (key.ui) out["ui"] = ui_to_json(*key.ui);
    keys.push_back(std::move(out));
  }
  return {{"profiles", profiles}, {"profile", to_string(Profile::default_)}, {"groups", groups}, {"keys", keys}};
}

// ---- docs/config.md's tables ------------------------------------------------------------

namespace {

std::string code(const std::string& text) { return "`" + text + "`"; }

std::string default_text(const json& value) {
  if (value.is_null()) return "null";
  if (value.is_string()) return code('"' + value.get<std::string>() + '"');
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_number_float()) return format_number(value.get<double>());
  return value.dump();
}

std::string allowed_text(const ConfigKey& key) {
  if (!key.allowed.empty()) return key.allowed;
  const auto listed = [](const std::vector<std::string>& names) {
    std::string text;
    for (const std::string& name : names) text += (text.empty() ? "" : ", ") + code(name);
    return text;
  };
  switch (key.type) {
    case KeyType::boolean: return "true or false";
    case KeyType::enumeration: return listed(key.values);
    case KeyType::integer: return key.integer_range ? key.integer_range->text() : "an integer";
    case KeyType::number: {
      const std::string range = key.range ? key.range->text() : "a number";
      return key.alternatives.empty() ? range : listed(key.alternatives) + ", or a number " + range;
    }
    default: return "";
  }
}

/// The table of the keys in `sections` ("top": the top-level keys; "dataset": the dataset object's keys).
std::string key_table(const std::vector<std::string>& sections) {
  const auto in_table = [&sections](const ConfigKey& key) {
    const bool top_level = key.path.find('.') == std::string::npos;
    for (const std::string& section : sections) {
      if (section == "top" ? top_level : !top_level && key.section() == section) return true;
    }
    return false;
  };
  const bool full_paths = sections.size() > 1;
  std::string table = "| key | default | thesis | allowed | meaning |\n|---|---|---|---|---|\n";
  for (const ConfigKey& key : config_keys()) {
    if (!in_table(key)) continue;
    const json defaults = defaults_of(key);
    const auto cell = [&defaults](Profile profile) {
      const char* name = to_string(profile);
      return defaults.contains(name) ? default_text(defaults[name]) : std::string();
    };
    table += "| " + code(full_paths ? key.path : key.leaf()) + " | " + cell(Profile::default_) + " | " +
             cell(Profile::thesis) + " | " + allowed_text(key) + " | " + key.meaning + " |\n";
  }
  return table;
}

std::vector<std::string> split_words(const std::string& text, char separator) {
  std::vector<std::string> words;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(separator, begin), text.size());
    if (end > begin) words.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  return words;
}

}  // namespace

std::string with_generated_key_tables(const std::string& document) {
  static const std::string open = "<!-- generated: keys ";
  static const std::string close = "<!-- end generated -->";
  std::string out;
  std::size_t position = 0;
  while (true) {
    const std::size_t start = document.find(open, position);
    if (start == std::string::npos) break;
    const std::size_t header_end = document.find(" -->", start);
    const std::size_t end = document.find(close, start);
    if (header_end == std::string::npos || end == std::string::npos)
      throw std::runtime_error("docs/config.md: a generated block is not closed with " + close);
    const std::string names = document.substr(start + open.size(), header_end - start - open.size());
    const std::vector<std::string> sections = split_words(names, ',');
    for (const std::string& section : sections) {
      const bool known = section == "top" || std::any_of(config_keys().begin(), config_keys().end(),
                                                          [&](const ConfigKey& key) { return key.section() == section && key.path != section; });
      if (!known) throw std::runtime_error("docs/config.md: no config section '" + section + "'");
    }
    out += document.substr(position, header_end + 4 - position) + "\n" + key_table(sections);
    out += close;
    position = end + close.size();
  }
  return out + document.substr(position);
}

}  // namespace wsmoe
