#pragma once
/// JSON ⇄ RunConfig (nlohmann/json), by the schema table of config_schema.hpp. Every field is optional
/// and takes its profile's default; a key the schema does not know, a wrong type, a value out of range,
/// NaN or ±∞ is a ConfigError naming the key path ("online.window").
#include <string>

#include <nlohmann/json.hpp>

#include "experiment/config.hpp"
#include "experiment/config_schema.hpp"
#include "experiment/field_error.hpp"

namespace wsmoe {

/// A bad config: `field` is the dotted key path ("" for the document itself).
class ConfigError : public FieldError {
 public:
  using FieldError::FieldError;
};

/// Parses and validates a config: its "profile" (default "default") gives the defaults of the keys it
/// does not set. Throws ConfigError.
RunConfig parse_config(const nlohmann::json& document, ConfigSource source);

/// The config whose every key has `profile`'s default.
const RunConfig& profile_defaults(Profile profile);

/// The resolved config, every key present (what config.json records).
nlohmann::json config_to_json(const RunConfig& config);

/// Applies `key.path=value` (CLI --set) to a JSON document before parsing;
/// value is parsed as JSON when it is valid JSON, else taken as a string.
void apply_override(nlohmann::json& document, const std::string& assignment);

}  // namespace wsmoe
