#pragma once
/// The run config's schema: one table with every key of the run config (docs/config.md), the one place
/// where a key's type, range or allowed values, meaning and the dashboard's metadata are written.
///
/// - The parser (config_json.cpp) reads a config by walking this table, the writer writes config.json
///   by walking it, `GET /api/config/schema` and `wsmoe schema` serve it, the dashboard's form is
///   built from it, and docs/config.md's key tables are generated from it.
/// - Defaults come in profiles. `thesis` is the thesis' sine set-up, frozen: it is the defaults of the
///   option structs (core/options.hpp, config.hpp), written there once, and every preset of Tables
///   6.1–6.5 names it. `default` is `thesis` with the overrides of kDefaultProfileOverrides applied
///   (config_schema.cpp); improvements to the defaults change only that list, never a thesis row.
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/config.hpp"
#include "experiment/json_reader.hpp"

namespace wsmoe {

/// Where the config comes from: the CLI accepts dataset paths; REST does not,
/// and there init_model is {"run": id, "trial": T}.
enum class ConfigSource { cli, rest };

/// Throws ConfigError (config_json.hpp); the Raise of config parsing.
[[noreturn]] void raise_config_error(FieldErrorKind kind, const std::string& field, const std::string& message);

enum class KeyType { boolean, integer, number, enumeration, string, dataset, init_model };
inline constexpr EnumName<KeyType> kKeyTypeNames[] = {
    {KeyType::boolean, "boolean"}, {KeyType::integer, "integer"},       {KeyType::number, "number"},
    {KeyType::enumeration, "enum"}, {KeyType::string, "string"},         {KeyType::dataset, "dataset"},
    {KeyType::init_model, "init_model"}};
constexpr std::span<const EnumName<KeyType>> enum_names(KeyType) { return kKeyTypeNames; }

/// What the dashboard's form needs to show a key (absent for keys the form does not show).
struct KeyUi {
  std::string label;
  std::string group;    ///< one of config_groups()
  std::string control;  ///< bool, int, number, sci, enum, dataset, dataset_test, column, em_gate_variance, init_model
  std::string testid;   ///< a stable data-testid, when tests need one
  std::string help;     ///< a one-line hint
  std::vector<MethodKind> methods;  ///< the methods that use the key (empty: all)
  std::optional<std::pair<int, int>> slider;  ///< sci: the log10 slider's range
  std::vector<std::pair<std::string, std::string>> value_labels;  ///< enum: each value's option text
  nlohmann::json initial;  ///< the value the form shows for a key without a default (null: none)
};

/// One key of the run config.
struct ConfigKey {
  std::string path;  ///< dotted ("online.window"); also the `field` of its errors
  KeyType type = KeyType::number;
  std::string meaning;
  std::optional<Range> range;              ///< numbers
  std::optional<IntRange> integer_range;   ///< integers
  std::vector<std::string> values;         ///< enums: the allowed names
  std::vector<std::string> alternatives;   ///< numbers that also take these names (em.gate_variance)
  std::string allowed;                     ///< docs' "allowed" text where the range cannot say it
  std::optional<KeyUi> ui;
  /// Reads the key from the object its path's parent names (absent: leaves `config` alone).
  std::function<void(JsonReader& parent, RunConfig& config, ConfigSource source)> read;
  /// The key's value in `config` (null when unset); config.json holds it unless `written_by_parent`.
  std::function<nlohmann::json(const RunConfig& config)> value;
  /// Checks that span keys, after the key's whole section is read (e.g. a threshold the split test bounds).
  std::function<void(JsonReader& section, const RunConfig& config)> check;
  /// dataset.* and init_model.*: read and written by their parent key, whose value has its own shape.
  bool written_by_parent = false;

  /// The last part of the path, the key inside its parent object.
  [[nodiscard]] std::string leaf() const;
  /// The first part of the path: the top-level key or section it belongs to.
  [[nodiscard]] std::string section() const;
};

/// A form group: its id, title, whether it starts unfolded, the methods it applies to (empty: all).
struct ConfigGroup {
  std::string id;
  std::string title;
  bool open = false;
  std::vector<MethodKind> methods;
};

/// Every key, in the order of the config document.
const std::vector<ConfigKey>& config_keys();
/// The key at `path`, or nullptr.
const ConfigKey* find_config_key(std::string_view path);
/// The form's groups, in order.
const std::vector<ConfigGroup>& config_groups();
/// A one-line description of a profile.
std::string profile_title(Profile profile);
/// The `default` profile as a config document applied over the thesis' defaults (config_json.hpp's
/// profile_defaults resolves it).
const nlohmann::json& default_profile_overrides();

/// The schema as GET /api/config/schema serves it (docs/api.md).
nlohmann::json schema_to_json();

/// docs/config.md with each block between `<!-- generated: keys SECTION -->` and `<!-- end generated -->`
/// replaced by that section's key table as the schema gives it; SECTION is "top", "dataset" or a section
/// name. Throws std::runtime_error naming an unknown SECTION or an unterminated block.
std::string with_generated_key_tables(const std::string& document);

}  // namespace wsmoe
