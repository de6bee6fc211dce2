#pragma once
/// JSON ⇄ RunConfig (nlohmann/json). Every field is optional with the defaults
/// of docs/config.md; a key the schema does not know, a wrong type, a value out
/// of range, NaN or ±∞ is a ConfigError naming the key path ("online.window").
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/field_error.hpp"

#include "experiment/config.hpp"

namespace wsmoe {

/// A bad config: `field` is the dotted key path ("" for the document itself).
class ConfigError : public FieldError {
 public:
  using FieldError::FieldError;
};

/// Where the config comes from: the CLI accepts dataset paths; REST does not,
/// and there init_model is {"run": id, "trial": T}.
enum class ConfigSource { cli, rest };

/// Parses and validates a config. Throws ConfigError.
RunConfig parse_config(const nlohmann::json& document, ConfigSource source);

/// The resolved config, every key present (what config.json records).
nlohmann::json config_to_json(const RunConfig& config);

/// Applies `key.path=value` (CLI --set) to a JSON document before parsing;
/// value is parsed as JSON when it is valid JSON, else taken as a string.
void apply_override(nlohmann::json& document, const std::string& assignment);

}  // namespace wsmoe
