// The config schema table: the parser, config.json, the served schema and docs/config.md all follow it,
// and the profiles resolve as documented.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <fstream>
#include <set>
#include <sstream>

#include "experiment/config_json.hpp"
#include "experiment/config_schema.hpp"
#include "experiment/presets.hpp"

using namespace wsmoe;
using nlohmann::json;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in.good(), "cannot read ", path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// A config document setting `key` to `value`, with the parent object a child key needs.
json document_with(const ConfigKey& key, const json& value) {
  json document = json::object();
  if (key.section() == "dataset" && key.path != "dataset") {
    document["dataset"] = {{"name", "sine"}};
    document["dataset"][key.leaf()] = value;
  } else if (key.section() == "init_model" && key.path != "init_model") {
    document["init_model"] = {{"run", 1}};
    document["init_model"][key.leaf()] = value;
  } else if (key.path.find('.') == std::string::npos) {
    document[key.path] = value;
  } else {
    document[key.section()][key.leaf()] = value;
  }
  return document;
}

/// The field a config error names, or "" when the document parses (REST, where init_model.* apply).
std::string error_field(const json& document) {
  try {
    (void)parse_config(document, ConfigSource::rest);
    return "";
  } catch (const ConfigError& e) {
    return e.field().empty() ? "<document>" : e.field();
  }
}

bool dataset_path_key(const ConfigKey& key) { return key.path == "dataset.path" || key.path == "dataset.test_path"; }

}  // namespace

TEST_CASE("the thesis profile is the option structs' defaults and every thesis row and baseline names it") {
  const json thesis = config_to_json(profile_defaults(Profile::thesis));
  CHECK(thesis == config_to_json(RunConfig{}));
  CHECK(thesis.at("profile") == "thesis");
  CHECK(thesis.at("online").at("splitting_threshold") == 1e-60);
  CHECK(thesis.at("online").at("gate_variance") == 0.001);
  int default_profile_rows = 0;
  for (const Preset& preset : thesis_presets()) {
    CAPTURE(preset.name);
    const Profile profile = parse_config(preset.config, ConfigSource::rest).profile;
    CHECK(preset.config.at("profile") == to_string(profile));
    // Only a row of this version's algorithm may run the default profile, and it is not a thesis row.
    if (!preset.improved) CHECK(profile == Profile::thesis);
    if (profile == Profile::default_) {
      CHECK_FALSE(preset.published.has_value());
      ++default_profile_rows;
    }
  }
  CHECK(default_profile_rows == 3);  // Table 6.4's sine: wake-sleep 1 and 10 days, online-only 10 days
}

TEST_CASE("a config names its profile; without one it takes the default profile") {
  CHECK(parse_config(json::object(), ConfigSource::cli).profile == Profile::default_);
  CHECK(parse_config({{"profile", "thesis"}}, ConfigSource::cli).profile == Profile::thesis);
  CHECK(config_to_json(parse_config(json::object(), ConfigSource::cli)).at("profile") == "default");
  // The default profile is the thesis' values with default_profile_overrides() applied.
  json thesis = config_to_json(profile_defaults(Profile::thesis));
  json defaults = config_to_json(profile_defaults(Profile::default_));
  for (auto& [section, overrides] : default_profile_overrides().items()) {
    if (overrides.is_object()) {
      for (auto& [key, value] : overrides.items()) thesis[section][key] = value;
    } else {
      thesis[section] = overrides;
    }
  }
  thesis["profile"] = "default";
  CHECK(defaults == thesis);
  try {
    (void)parse_config({{"profile", "thesys"}}, ConfigSource::cli);
    FAIL("a misspelt profile parsed");
  } catch (const ConfigError& e) {
    CHECK(e.field() == "profile");
    CHECK(std::string(e.what()) == R"(profile must be "default" or "thesis" (got "thesys"); did you mean 'thesis'?)");
  }
}

TEST_CASE("config.json holds every key of the table, and parses back to the same config") {
  const RunConfig config = parse_config(json::object(), ConfigSource::cli);
  const json document = config_to_json(config);
  std::set<std::string> written;
  for (auto& [key, value] : document.items()) {
    if (value.is_object() && key != "dataset" && key != "init_model") {
      for (auto& [leaf, inner] : value.items()) written.insert(key + "." + leaf);
    } else {
      written.insert(key);
    }
  }
  std::set<std::string> table;
  for (const ConfigKey& key : config_keys())
    if (!key.written_by_parent) table.insert(key.path);
  CHECK(written == table);
  CHECK(config_to_json(parse_config(document, ConfigSource::cli)) == document);
}

TEST_CASE("each key's served bounds are the parser's: the bound parses unless open, a step beyond it is refused") {
  int checked = 0;
  for (const ConfigKey& key : config_keys()) {
    if (dataset_path_key(key)) continue;
    CAPTURE(key.path);
    if (key.integer_range) {
      const IntRange& range = *key.integer_range;
      CHECK(error_field(document_with(key, range.low)) == "");
      CHECK(error_field(document_with(key, range.low - 1)) == key.path);
      if (range.high) {
        CHECK(error_field(document_with(key, *range.high)) == "");
        const json beyond = *range.high == std::numeric_limits<std::int64_t>::max()
                                ? json(static_cast<std::uint64_t>(*range.high) + 1)
                                : json(*range.high + 1);
        CHECK(error_field(document_with(key, beyond)) == key.path);
      }
      CHECK(error_field(document_with(key, 1.5)) == key.path);
      ++checked;
    } else if (key.range) {
      const Range& range = *key.range;
      CHECK(error_field(document_with(key, range.low)) == (range.low_open ? key.path : ""));
      CHECK(error_field(document_with(key, std::nextafter(range.low, -INFINITY))) == key.path);
      if (std::isfinite(range.high)) {
        CHECK(error_field(document_with(key, range.high)) == (range.high_open ? key.path : ""));
        CHECK(error_field(document_with(key, std::nextafter(range.high, INFINITY))) == key.path);
      }
      CHECK(error_field(document_with(key, "text")) == key.path);
      ++checked;
    } else if (key.type == KeyType::enumeration) {
      for (const std::string& value : key.values) CHECK(error_field(document_with(key, value)) == "");
      CHECK(error_field(document_with(key, "no such value")) == key.path);
      ++checked;
    } else if (key.type == KeyType::boolean) {
      CHECK(error_field(document_with(key, true)) == "");
      CHECK(error_field(document_with(key, 1)) == key.path);
      ++checked;
    }
  }
  CHECK(checked >= 45);
}

TEST_CASE("the served schema lists every key with its profiles' defaults and the form's metadata") {
  const json schema = schema_to_json();
  CHECK(schema.at("profile") == "default");
  REQUIRE(schema.at("profiles").size() == 2);
  std::set<std::string> groups;
  for (const json& group : schema.at("groups")) groups.insert(group.at("id").get<std::string>());
  REQUIRE(schema.at("keys").size() == config_keys().size());
  for (std::size_t i = 0; i < config_keys().size(); ++i) {
    const ConfigKey& key = config_keys()[i];
    const json& served = schema.at("keys")[i];
    CAPTURE(key.path);
    CHECK(served.at("key") == key.path);
    CHECK(!served.at("meaning").get<std::string>().empty());
    if (served.contains("defaults")) {
      CHECK(served.at("defaults").at("thesis") == key.value(profile_defaults(Profile::thesis)));
      CHECK(served.at("defaults").at("default") == key.value(profile_defaults(Profile::default_)));
    }
    if (key.type == KeyType::enumeration) CHECK(served.at("values") == key.values);
    if (served.contains("ui")) {
      CHECK(groups.count(served.at("ui").at("group").get<std::string>()) == 1);
      if (served.at("ui").contains("value_labels")) {
        for (const std::string& value : key.values) CHECK(served.at("ui").at("value_labels").contains(value));
      }
    }
  }
  // The dashboard shows every key but the CLI-only paths, init_model's parts and (until the dashboard
  // takes it, issue 13 item 5) the day column.
  for (const ConfigKey& key : config_keys()) {
    CAPTURE(key.path);
    const bool shown = !dataset_path_key(key) && key.path != "dataset.name" && key.section() != "init_model" &&
                       key.path != "dataset.day_column";
    CHECK(key.ui.has_value() == (shown || key.path == "init_model"));
  }
}

TEST_CASE("the dashboard's test fixture is the served schema (regenerate with wsmoe schema)") {
  CHECK(json::parse(read_text("frontend/test/fixtures/config-schema.json")) == schema_to_json());
}

TEST_CASE("docs/config.md's key tables are the schema's (regenerate with wsmoe schema --doc docs/config.md)") {
  const std::string document = read_text("docs/config.md");
  CHECK(document.find("<!-- generated: keys online -->") != std::string::npos);
  CHECK(with_generated_key_tables(document) == document);
  CHECK_THROWS_AS(with_generated_key_tables("<!-- generated: keys nowhere -->\n<!-- end generated -->"),
                  std::runtime_error);
  CHECK_THROWS_AS(with_generated_key_tables("<!-- generated: keys online -->\n"), std::runtime_error);
}
