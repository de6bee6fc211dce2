/// JSON ⇄ RunConfig for the run config of docs/config.md.
///
/// Parsing goes through a Reader per JSON object: it knows the object's key
/// path ("online"), hands out typed and range-checked values, and remembers
/// which keys it was asked for, so that finish() can reject every other key
/// (suggesting the nearest known one). Every rule below throws a ConfigError
/// whose field is the dotted key path and whose message names the key, the
/// allowed values and the value given.
///
/// Choices the contract leaves open:
/// - Integer fields accept JSON integers only (2, not 2.0 or 2e0).
/// - seed is an integer in [0, 2^63 − 1], so that it fits a signed 64-bit
///   column and every JSON reader that uses int64.
/// - online.init_experts may be 0 (no forced experts; the split test alone
///   creates them) and is at most ConfigLimits::max_experts.
/// - init_model.run is an integer ≥ 0; init_model.trial (default 0) is below
///   ConfigLimits::max_trials. Whether the run exists is checked by the server.
/// - Over REST a bare dataset string is always a name.
#include "experiment/config_json.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include "experiment/number_text.hpp"

namespace wsmoe {
namespace {

using nlohmann::json;

constexpr std::int64_t kMaxSeed = std::numeric_limits<std::int64_t>::max();  // 2^63 − 1
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// ---- text helpers -------------------------------------------------------------

std::string join_path(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

/// How messages call the object at `path` ("" is the document itself).
std::string display(const std::string& path) { return path.empty() ? "the config" : path; }

/// A given value as messages quote it: scalars as JSON text, containers by kind.
std::string quote(const json& value) {
  if (value.is_object()) return "an object";
  if (value.is_array()) return "an array";
  if (value.is_number_float() && !std::isfinite(value.get<double>())) return format_number(value.get<double>());
  // A --set value is any byte string: invalid UTF-8 is shown as U+FFFD rather than thrown over.
  std::string text = value.dump(-1, ' ', false, json::error_handler_t::replace);
  constexpr std::size_t max_length = 60;
  if (text.size() > max_length) text = text.substr(0, max_length - 3) + "...";
  return text;
}

/// Throws "<path> must be <requirement> (got <value>)".
[[noreturn]] void fail(const std::string& path, const std::string& requirement, const json& value) {
  throw ConfigError(path, display(path) + " must be " + requirement + " (got " + quote(value) + ")");
}

std::string lowercase(std::string_view text) {
  std::string result(text);
  std::transform(result.begin(), result.end(), result.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return result;
}

/// Levenshtein distance (insertions, deletions and substitutions cost 1).
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

/// The candidate `word` most likely misspells: one equal but for case, else the
/// nearest within edit distance 2 (and shorter than the candidate, so that a
/// two-letter key does not suggest every other two-letter key).
std::optional<std::string> closest(std::string_view word, const std::vector<std::string>& candidates) {
  const std::string lowered = lowercase(word);
  std::optional<std::string> best;
  std::size_t best_distance = 3;
  for (const std::string& candidate : candidates) {
    if (lowercase(candidate) == lowered) return candidate;
    const std::size_t distance = edit_distance(word, candidate);
    if (distance < best_distance && distance < candidate.size()) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

/// "; did you mean 'x'?" for a near miss, else "".
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates,
                         const std::string& parent = "") {
  const auto suggestion = closest(word, candidates);
  return suggestion ? "; did you mean '" + join_path(parent, *suggestion) + "'?" : "";
}

// ---- ranges -------------------------------------------------------------------

/// An interval for a real-valued field; either end may be open, closed or absent (±∞).
struct Range {
  double low = -kInfinity;
  bool low_open = false;
  double high = kInfinity;
  bool high_open = false;

  [[nodiscard]] bool contains(double value) const {
    return (low_open ? value > low : value >= low) && (high_open ? value < high : value <= high);
  }
  /// "at least 1", "greater than 0", "in (0, 1]".
  [[nodiscard]] std::string text() const {
    if (std::isinf(high)) return (low_open ? "greater than " : "at least ") + format_number(low);
    return std::string("in ") + (low_open ? "(" : "[") + format_number(low) + ", " + format_number(high) +
           (high_open ? ")" : "]");
  }
};

Range at_least(double low) { return {low, false, kInfinity, false}; }
Range positive() { return {0.0, true, kInfinity, false}; }
Range open_interval(double low, double high) { return {low, true, high, true}; }       // (low, high)
Range left_open_interval(double low, double high) { return {low, true, high, false}; }  // (low, high]

/// An interval for an integer field; without `high` the field's type sets the limit.
struct IntRange {
  std::int64_t low = 0;
  std::optional<std::int64_t> high;

  [[nodiscard]] std::string text() const {
    return high ? "between " + std::to_string(low) + " and " + std::to_string(*high) : "at least " + std::to_string(low);
  }
};

IntRange from(std::int64_t low) { return {low, std::nullopt}; }
IntRange between(std::int64_t low, std::int64_t high) { return {low, high}; }

// ---- typed values -------------------------------------------------------------

/// A finite number in `range`.
double as_number(const json& value, const std::string& path, const Range& range) {
  if (!value.is_number()) fail(path, "a number", value);
  const auto number = value.get<double>();
  if (!std::isfinite(number)) fail(path, "a finite number", value);
  if (!range.contains(number)) fail(path, range.text(), value);
  return number;
}

/// An integer in `range`; without range.high, at most `type_max` (the field type's maximum).
std::int64_t as_integer(const json& value, const std::string& path, const IntRange& range, std::int64_t type_max) {
  if (!value.is_number_integer()) fail(path, "an integer", value);
  const std::int64_t high = range.high.value_or(type_max);
  const std::string too_large = range.high ? range.text() : "at most " + std::to_string(high);
  // Unsigned JSON integers may exceed every int64 limit.
  if (value.is_number_unsigned() && value.get<std::uint64_t>() > static_cast<std::uint64_t>(high)) {
    fail(path, too_large, value);
  }
  const auto number = value.get<std::int64_t>();
  if (number < range.low) fail(path, range.text(), value);
  if (number > high) fail(path, too_large, value);
  return number;
}

/// A non-empty string.
std::string as_string(const json& value, const std::string& path) {
  if (!value.is_string() || value.get_ref<const std::string&>().empty()) fail(path, "a non-empty string", value);
  return value.get<std::string>();
}

// The values of each config enum, in the order the messages list them.
constexpr std::array<MethodKind, 3> all_values(MethodKind) {
  return {MethodKind::wake_sleep, MethodKind::online, MethodKind::em};
}
constexpr std::array<SplitMode, 2> all_values(SplitMode) { return {SplitMode::contiguous, SplitMode::random}; }
constexpr std::array<Order, 2> all_values(Order) { return {Order::shuffled, Order::sorted}; }
constexpr std::array<SplitTest, 2> all_values(SplitTest) { return {SplitTest::density, SplitTest::mahalanobis}; }
constexpr std::array<GateAdaptation, 3> all_values(GateAdaptation) {
  return {GateAdaptation::fixed, GateAdaptation::mean, GateAdaptation::full};
}
constexpr std::array<NewExpert, 3> all_values(NewExpert) {
  return {NewExpert::own_point, NewExpert::nearest, NewExpert::random};
}
constexpr std::array<Forgetting, 2> all_values(Forgetting) { return {Forgetting::weighted, Forgetting::literal}; }
constexpr std::array<PruneRule, 2> all_values(PruneRule) { return {PruneRule::protected_, PruneRule::swa}; }
constexpr std::array<ValidationRule, 2> all_values(ValidationRule) {
  return {ValidationRule::relative, ValidationRule::per_point};
}
constexpr std::array<ValidationData, 2> all_values(ValidationData) {
  return {ValidationData::test, ValidationData::day};
}
constexpr std::array<EmInit, 3> all_values(EmInit) { return {EmInit::even, EmInit::kmeanspp, EmInit::random}; }
constexpr std::array<SplitCovariance, 2> all_values(SplitCovariance) {
  return {SplitCovariance::initial, SplitCovariance::gate};
}
constexpr std::array<EmFirstStep, 2> all_values(EmFirstStep) { return {EmFirstStep::gating, EmFirstStep::joint}; }
constexpr std::array<GateVarianceRule, 2> all_values(GateVarianceRule) {
  return {GateVarianceRule::auto_, GateVarianceRule::per_input};
}

template <class Enum>
std::vector<std::string> names_of() {
  std::vector<std::string> names;
  for (Enum candidate : all_values(Enum{})) names.emplace_back(to_string(candidate));
  return names;
}

/// The allowed values as messages list them: "\"a\", \"b\" or \"c\"", plus an
/// unquoted `alternative` at the end when the field takes something else too.
std::string list_names(const std::vector<std::string>& names, std::string_view alternative = "") {
  std::vector<std::string> items;
  for (const std::string& name : names) items.push_back('"' + name + '"');
  if (!alternative.empty()) items.emplace_back(alternative);
  std::string text;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) text += i + 1 == items.size() ? " or " : ", ";
    text += items[i];
  }
  return text;
}

/// One of the enum's config names; `alternative` names what else the field takes ("a positive number").
template <class Enum>
Enum as_enum(const json& value, const std::string& path, std::string_view alternative = "") {
  const std::vector<std::string> names = names_of<Enum>();
  const std::string allowed = list_names(names, alternative);
  if (!value.is_string()) fail(path, allowed, value);
  const auto& text = value.get_ref<const std::string&>();
  for (Enum candidate : all_values(Enum{})) {
    if (text == to_string(candidate)) return candidate;
  }
  throw ConfigError(path, display(path) + " must be " + allowed + " (got " + quote(value) + ")" +
                              did_you_mean(text, names));
}

// ---- the reader ---------------------------------------------------------------

const json& empty_object() {
  static const json empty = json::object();
  return empty;
}

/// Reads one JSON object at a key path. Every key asked for becomes known;
/// finish() rejects the keys that none was asked for.
class Reader {
 public:
  Reader(const json& object, std::string path) : object_(object), path_(std::move(path)) {
    if (!object_.is_object()) fail(path_, "an object", object_);
  }

  /// The dotted path of `key` in this object.
  [[nodiscard]] std::string path(std::string_view key) const { return join_path(path_, key); }

  /// Whether `key` is present (does not make it known).
  [[nodiscard]] bool has(std::string_view key) const { return object_.contains(std::string(key)); }

  /// The value at `key`, or nullptr when absent.
  const json* find(std::string_view key) {
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.emplace_back(key);
    const auto it = object_.find(std::string(key));
    return it == object_.end() ? nullptr : &*it;
  }

  // Each read leaves `out` (the default) alone when the key is absent.
  void read_bool(std::string_view key, bool& out) {
    if (const json* value = find(key)) {
      if (!value->is_boolean()) fail(path(key), "true or false", *value);
      out = value->get<bool>();
    }
  }

  void read_number(std::string_view key, double& out, const Range& range) {
    if (const json* value = find(key)) out = as_number(*value, path(key), range);
  }

  template <class Int>
  void read_integer(std::string_view key, Int& out, const IntRange& range) {
    constexpr auto type_max = static_cast<std::int64_t>(std::min<std::uint64_t>(
        std::numeric_limits<Int>::max(), std::numeric_limits<std::int64_t>::max()));
    if (const json* value = find(key)) out = static_cast<Int>(as_integer(*value, path(key), range, type_max));
  }

  void read_string(std::string_view key, std::string& out) {
    if (const json* value = find(key)) out = as_string(*value, path(key));
  }

  template <class Enum>
  void read_enum(std::string_view key, Enum& out) {
    if (const json* value = find(key)) out = as_enum<Enum>(*value, path(key));
  }

  /// Reads the object at `key` (absent: an empty one) with `body(Reader&)`, then finishes it.
  template <class Body>
  void section(std::string_view key, Body&& body) {
    const json* value = find(key);
    Reader inner(value ? *value : empty_object(), path(key));
    body(inner);
    inner.finish();
  }

  /// At most one of `keys` may be present.
  void exclusive(std::initializer_list<std::string_view> keys) const {
    std::optional<std::string_view> first;
    for (std::string_view key : keys) {
      if (!has(key)) continue;
      if (first) throw ConfigError(path(key), path(*first) + " and " + path(key) + " are mutually exclusive");
      first = key;
    }
  }

  /// Throws for the first key that no read asked for.
  void finish() const {
    for (const auto& item : object_.items()) {
      if (std::find(known_.begin(), known_.end(), item.key()) != known_.end()) continue;
      throw ConfigError(path(item.key()), "unknown key '" + path(item.key()) + "'" +
                                              did_you_mean(item.key(), known_, path_));
    }
  }

 private:
  const json& object_;
  std::string path_;
  std::vector<std::string> known_;
};

// ---- the sections -------------------------------------------------------------

/// A string in the dataset position is a CSV path (CLI only) when it names a file.
bool looks_like_path(const std::string& text) {
  return text.ends_with(".csv") || text.find('/') != std::string::npos;
}

/// dataset.path / dataset.test_path: CLI only.
void read_path(Reader& reader, std::string_view key, ConfigSource source, std::string& out) {
  if (source == ConfigSource::rest && reader.find(key) != nullptr) {
    throw ConfigError(reader.path(key),
                      reader.path(key) + " is not accepted over REST; upload the CSV and use its name");
  }
  reader.read_string(key, out);
}

void read_dataset(Reader& top, ConfigSource source, DatasetSpec& spec) {
  const json* value = top.find("dataset");
  if (value == nullptr) return;
  if (value->is_string()) {
    std::string text = as_string(*value, "dataset");
    if (source == ConfigSource::cli && looks_like_path(text)) {
      spec.name.clear();
      spec.path = std::move(text);
    } else {
      spec.name = std::move(text);
    }
    return;
  }
  if (!value->is_object()) fail("dataset", "a name or an object", *value);

  Reader reader(*value, "dataset");
  reader.exclusive({"name", "path"});
  reader.exclusive({"test", "test_path", "test_fraction"});
  reader.read_string("name", spec.name);
  read_path(reader, "path", source, spec.path);
  if (!spec.path.empty()) spec.name.clear();
  reader.read_string("test", spec.test_name);
  read_path(reader, "test_path", source, spec.test_path);
  if (const json* fraction = reader.find("test_fraction")) {
    spec.test_fraction = as_number(*fraction, reader.path("test_fraction"), open_interval(0.0, 1.0));
  }
  reader.read_integer("outputs", spec.outputs, from(1));
  reader.finish();
}

void read_init_model(Reader& top, ConfigSource source, std::optional<InitModelRef>& out) {
  const json* value = top.find("init_model");
  if (value == nullptr || value->is_null()) return;
  InitModelRef ref;
  if (source == ConfigSource::cli) {
    if (!value->is_string()) fail("init_model", "a model.json path or null on the command line", *value);
    ref.path = as_string(*value, "init_model");
  } else {
    if (!value->is_object()) {
      fail("init_model", R"({"run": id, "trial": T} or null over REST (paths are not accepted))", *value);
    }
    Reader reader(*value, "init_model");
    if (!reader.has("run")) throw ConfigError("init_model.run", "init_model.run is required (the id of a run)");
    std::int64_t run = 0;
    reader.read_integer("run", run, from(0));
    ref.run = run;
    reader.read_integer("trial", ref.trial, between(0, ConfigLimits::max_trials - 1));
    reader.finish();
  }
  out = std::move(ref);
}

void read_online(Reader& reader, RunConfig& config) {
  OnlineOptions& online = config.online;
  reader.read_bool("enabled", config.online_enabled);
  reader.read_number("splitting_threshold", online.splitting_threshold, positive());
  reader.read_enum("split_test", online.split_test);
  reader.read_enum("split_covariance", online.split_covariance);
  reader.read_number("forgetting_factor", online.forgetting_factor, left_open_interval(0.0, 1.0));
  reader.read_number("window", online.window, at_least(1.0));
  reader.read_number("p_init", online.p_init, positive());
  reader.read_number("gate_variance", online.gate_variance, positive());
  reader.read_number("expert_variance", online.expert_variance, positive());
  reader.read_integer("init_experts", online.init_experts, between(0, ConfigLimits::max_experts));
  reader.read_enum("gate_adaptation", online.gate_adaptation);
  reader.read_enum("new_expert", online.new_expert);
  reader.read_enum("forgetting", online.forgetting);
  reader.read_number("active_threshold", online.active_threshold, at_least(0.0));
  // The Mahalanobis test compares a χ² tail probability with the threshold.
  if (online.split_test == SplitTest::mahalanobis && !(online.splitting_threshold < 1.0)) {
    throw ConfigError(reader.path("splitting_threshold"),
                      reader.path("splitting_threshold") + R"( must be in (0, 1) when online.split_test is "mahalanobis" (got )" +
                          format_number(online.splitting_threshold) + ")");
  }
}

void read_em(Reader& reader, EmOptions& em) {
  reader.read_integer("experts", em.experts, between(1, ConfigLimits::max_experts));
  reader.read_integer("iterations", em.iterations, between(0, ConfigLimits::max_iterations));
  reader.read_enum("init", em.init);
  if (const json* value = reader.find("gate_variance")) {
    const std::string path = reader.path("gate_variance");
    if (value->is_number()) {
      em.gate_variance = as_number(*value, path, positive());
    } else {
      em.gate_variance = as_enum<GateVarianceRule>(*value, path, "a positive number");
    }
  }
  reader.read_number("expert_init_range", em.expert_init_range, at_least(0.0));
  reader.read_enum("first_step", em.first_step);
}

// ---- writing ------------------------------------------------------------------

json dataset_to_json(const DatasetSpec& spec) {
  const bool name_only = spec.path.empty() && spec.test_name.empty() && spec.test_path.empty() &&
                         !spec.test_fraction && spec.outputs == 1;
  // A name that reads as a path on the command line keeps the object form.
  if (name_only && !looks_like_path(spec.name)) return spec.name;
  json object = json::object();
  if (!spec.name.empty()) object["name"] = spec.name;
  if (!spec.path.empty()) object["path"] = spec.path;
  if (!spec.test_name.empty()) object["test"] = spec.test_name;
  if (!spec.test_path.empty()) object["test_path"] = spec.test_path;
  if (spec.test_fraction) object["test_fraction"] = *spec.test_fraction;
  object["outputs"] = spec.outputs;
  return object;
}

json init_model_to_json(const std::optional<InitModelRef>& ref) {
  if (!ref) return nullptr;
  if (ref->run) return {{"run", *ref->run}, {"trial", ref->trial}};
  return ref->path;
}

json gate_variance_to_json(const GateVarianceSetting& setting) {
  if (const auto* rule = std::get_if<GateVarianceRule>(&setting)) return to_string(*rule);
  return std::get<double>(setting);
}

}  // namespace

RunConfig parse_config(const nlohmann::json& document, ConfigSource source) {
  RunConfig config;
  Reader top(document, "");
  read_dataset(top, source, config.dataset);
  top.read_enum("method", config.method);
  top.read_integer("trials", config.trials, between(1, ConfigLimits::max_trials));
  top.read_integer("seed", config.seed, between(0, kMaxSeed));
  top.read_integer("threads", config.threads, between(0, ConfigLimits::max_threads));
  top.read_integer("days", config.days, between(1, ConfigLimits::max_days));
  top.read_enum("split", config.split);
  top.read_integer("split_column", config.split_column, from(0));
  top.read_integer("epochs", config.epochs, between(1, ConfigLimits::max_epochs));
  top.read_enum("order", config.order);
  top.read_bool("standardize", config.standardize);
  top.read_bool("archiving", config.archiving);
  read_init_model(top, source, config.init_model);
  top.section("online", [&](Reader& reader) { read_online(reader, config); });
  top.section("pruning", [&](Reader& reader) {
    reader.read_bool("enabled", config.pruning.enabled);
    reader.read_number("threshold", config.pruning.threshold, at_least(0.0));
    reader.read_enum("rule", config.pruning.rule);
  });
  top.section("optimization", [&](Reader& reader) {
    OptimizationOptions& optimization = config.optimization;
    reader.read_bool("enabled", optimization.enabled);
    reader.read_bool("bounds", optimization.bounds);
    reader.read_number("max_bound", optimization.max_bound, at_least(0.0));
    reader.read_integer("iterations", optimization.iterations, between(0, ConfigLimits::max_iterations));
    reader.read_bool("time_consolidation", optimization.time_consolidation);
    reader.read_bool("learn_expert_variance", optimization.learn_expert_variance);
  });
  top.section("sleep", [&](Reader& reader) {
    reader.read_integer("max_cycles", config.sleep.max_cycles, between(1, ConfigLimits::max_cycles));
  });
  top.section("validation", [&](Reader& reader) {
    reader.read_bool("enabled", config.validation.enabled);
    reader.read_number("tolerance", config.validation.tolerance, at_least(0.0));
    reader.read_enum("rule", config.validation.rule);
    reader.read_enum("data", config.validation.data);
  });
  top.section("em", [&](Reader& reader) { read_em(reader, config.em); });
  top.finish();
  return config;
}

nlohmann::json config_to_json(const RunConfig& config) {
  const OnlineOptions& online = config.online;
  const OptimizationOptions& optimization = config.optimization;
  json document = json::object();
  document["dataset"] = dataset_to_json(config.dataset);
  document["method"] = to_string(config.method);
  document["trials"] = config.trials;
  document["seed"] = config.seed;
  document["threads"] = config.threads;
  document["days"] = config.days;
  document["split"] = to_string(config.split);
  document["split_column"] = config.split_column;
  document["epochs"] = config.epochs;
  document["order"] = to_string(config.order);
  document["standardize"] = config.standardize;
  document["archiving"] = config.archiving;
  document["init_model"] = init_model_to_json(config.init_model);
  document["online"] = {
      {"enabled", config.online_enabled},
      {"splitting_threshold", online.splitting_threshold},
      {"split_test", to_string(online.split_test)},
      {"split_covariance", to_string(online.split_covariance)},
      {"forgetting_factor", online.forgetting_factor},
      {"window", online.window},
      {"p_init", online.p_init},
      {"gate_variance", online.gate_variance},
      {"expert_variance", online.expert_variance},
      {"init_experts", online.init_experts},
      {"gate_adaptation", to_string(online.gate_adaptation)},
      {"new_expert", to_string(online.new_expert)},
      {"forgetting", to_string(online.forgetting)},
      {"active_threshold", online.active_threshold},
  };
  document["pruning"] = {
      {"enabled", config.pruning.enabled},
      {"threshold", config.pruning.threshold},
      {"rule", to_string(config.pruning.rule)},
  };
  document["optimization"] = {
      {"enabled", optimization.enabled},
      {"bounds", optimization.bounds},
      {"max_bound", optimization.max_bound},
      {"iterations", optimization.iterations},
      {"time_consolidation", optimization.time_consolidation},
      {"learn_expert_variance", optimization.learn_expert_variance},
  };
  document["sleep"] = {{"max_cycles", config.sleep.max_cycles}};
  document["validation"] = {
      {"enabled", config.validation.enabled},
      {"tolerance", config.validation.tolerance},
      {"rule", to_string(config.validation.rule)},
      {"data", to_string(config.validation.data)},
  };
  document["em"] = {
      {"experts", config.em.experts},
      {"iterations", config.em.iterations},
      {"init", to_string(config.em.init)},
      {"gate_variance", gate_variance_to_json(config.em.gate_variance)},
      {"expert_init_range", config.em.expert_init_range},
      {"first_step", to_string(config.em.first_step)},
  };
  return document;
}

void apply_override(nlohmann::json& document, const std::string& assignment) {
  const std::size_t equals = assignment.find('=');
  if (equals == std::string::npos) {
    throw ConfigError("--set", "--set expects key.path=value (got \"" + assignment + "\")");
  }
  const std::string key = assignment.substr(0, equals);
  const std::string text = assignment.substr(equals + 1);
  if (key.empty()) throw ConfigError("--set", "--set has an empty key (got \"" + assignment + "\")");

  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const std::size_t dot = key.find('.', begin);
    parts.push_back(key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin));
    if (parts.back().empty()) throw ConfigError("--set", "--set key \"" + key + "\" has an empty part");
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }

  json* node = &document;
  std::string walked;
  for (const std::string& part : parts) {
    if (node->is_null()) *node = json::object();
    if (!node->is_object()) {
      throw ConfigError("--set", "--set " + key + ": " + display(walked) + " is " + quote(*node) +
                                     ", not an object; set it as a whole instead");
    }
    node = &(*node)[part];
    walked = join_path(walked, part);
  }
  json value = json::parse(text, nullptr, /*allow_exceptions=*/false);
  *node = value.is_discarded() ? json(text) : std::move(value);
}

}  // namespace wsmoe
