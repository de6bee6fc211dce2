// Hostile configs (cases/config.json) at the parser: each is a ConfigError naming its key, from the CLI
// and from REST alike; the "data" cases pass the parser and are refused once the data is known.
#include <doctest/doctest.h>

#include "experiment/config_json.hpp"
#include "experiment/runner.hpp"
#include "hostile_cases.hpp"

using namespace wsmoe;
using namespace wsmoe::hostile;

namespace {

/// The ConfigError that parsing (and, for "data" cases, loading the data of) `c` raises from `source`.
std::optional<ConfigError> failure(const json& c, ConfigSource source) {
  try {
    const RunConfig config = parse_config(c.at("config"), source);
    if (c.value("data", false)) check_data_fits(config, load_trial_data(config.dataset, config.seed, {}));
  } catch (const ConfigError& e) {
    return e;
  } catch (const CsvError& e) {
    return ConfigError(e.field(), e.what());  // a test set whose columns do not match: the data of "dataset"
  }
  return std::nullopt;
}

}  // namespace

TEST_CASE("every hostile config is refused with its key named, from the CLI and from REST") {
  const std::vector<json> cases = cases_of(read_table("config.json"));
  CHECK(cases.size() >= 200);
  for (const json& c : cases) {
    for (const auto& from : {std::pair{ConfigSource::cli, "cli"}, std::pair{ConfigSource::rest, "rest"}}) {
      const ConfigSource source = from.first;  // not structured bindings: INFO captures them
      const std::string name = from.second;
      if (!applies_to(c, name)) continue;
      INFO(name << ": " << describe(c));
      const auto error = failure(c, source);
      REQUIRE_MESSAGE(error.has_value(), "accepted");
      CHECK(error->field() == c.at("field").get<std::string>());
      CHECK_MESSAGE(contains(error->what(), c.at("message").get<std::string>()), error->what());
    }
  }
}

TEST_CASE("the data cases pass the parser") {
  for (const json& c : cases_of(read_table("config.json"))) {
    if (!c.value("data", false)) continue;
    INFO(describe(c));
    CHECK_NOTHROW((void)parse_config(c.at("config"), ConfigSource::rest));
  }
}
