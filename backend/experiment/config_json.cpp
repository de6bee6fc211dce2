/// JSON ⇄ RunConfig by walking the schema table (config_schema.hpp).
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
#include <vector>

#include "experiment/json_reader.hpp"

namespace wsmoe {
namespace {

using nlohmann::json;

/// The top-level keys and sections in document order; a section's keys in table order.
struct Section {
  std::string name;                    ///< "" for a top-level key
  std::vector<const ConfigKey*> keys;  ///< the key itself for a top-level key
};

const std::vector<Section>& document_sections() {
  static const std::vector<Section> sections = [] {
    std::vector<Section> out;
    for (const ConfigKey& key : config_keys()) {
      if (key.written_by_parent) continue;
      const bool top_level = key.path.find('.') == std::string::npos;
      const std::string name = top_level ? "" : key.section();
      if (top_level || out.empty() || out.back().name != name) out.push_back({name, {}});
      out.back().keys.push_back(&key);
    }
    return out;
  }();
  return sections;
}

/// Reads every key of `document` onto `config` (which holds the profile's defaults).
void read_keys(const json& document, ConfigSource source, RunConfig& config) {
  JsonReader top(document, "", raise_config_error);
  for (const Section& section : document_sections()) {
    const auto read_all = [&](JsonReader& reader) {
      for (const ConfigKey* key : section.keys) key->read(reader, config, source);
      for (const ConfigKey* key : section.keys)
        if (key->check) key->check(reader, config);
    };
    if (section.name.empty()) {
      read_all(top);
    } else {
      top.section(section.name, read_all);
    }
  }
  top.finish();
}

}  // namespace

const RunConfig& profile_defaults(Profile profile) {
  static const RunConfig thesis{};
  static const RunConfig defaults = [] {
    RunConfig config = thesis;
    read_keys(default_profile_overrides(), ConfigSource::cli, config);
    config.profile = Profile::default_;
    // Metrics on points the model did not learn, unless the data brings its test set (docs/config.md).
    config.dataset.untested_holdout = kDefaultHoldoutFraction;
    return config;
  }();
  return profile == Profile::thesis ? thesis : defaults;
}

RunConfig parse_config(const nlohmann::json& document, ConfigSource source) {
  Profile profile = Profile::default_;
  JsonReader(document, "", raise_config_error).read_enum("profile", profile);
  RunConfig config = profile_defaults(profile);
  read_keys(document, source, config);
  return config;
}

nlohmann::json config_to_json(const RunConfig& config) {
  json document = json::object();
  for (const Section& section : document_sections()) {
    for (const ConfigKey* key : section.keys) {
      if (section.name.empty()) {
        document[key->path] = key->value(config);
      } else {
        document[section.name][key->leaf()] = key->value(config);
      }
    }
  }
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

  const std::vector<std::string> parts = split_key_path(key);
  if (std::ranges::any_of(parts, [](const std::string& part) { return part.empty(); }))
    throw ConfigError("--set", "--set key \"" + key + "\" has an empty part");

  const KeyPathWalk walk = walk_key_path(document, parts);
  if (!walk.reached) {
    throw ConfigError("--set", "--set " + key + ": " + (walk.walked.empty() ? std::string("the config") : walk.walked) +
                                   " is " + quote_value(*walk.node) + ", not an object; set it as a whole instead");
  }
  json value = json::parse(text, nullptr, /*allow_exceptions=*/false);
  *walk.node = value.is_discarded() ? json(text) : std::move(value);
}

}  // namespace wsmoe
