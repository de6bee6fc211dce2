// libFuzzer target: the run config parser (parse_config from the CLI and from REST, and --set).
// Bad input may only ever be a ConfigError; a config that parses writes back to JSON that parses to the
// same config (config_to_json ∘ parse_config is idempotent).
#include <cstddef>
#include <cstdint>
#include <string>

#include "experiment/config_json.hpp"

namespace {

void check(const nlohmann::json& document, wsmoe::ConfigSource source) {
  wsmoe::RunConfig config;
  try {
    config = wsmoe::parse_config(document, source);
  } catch (const wsmoe::ConfigError&) {
    return;
  }
  const nlohmann::json written = wsmoe::config_to_json(config);
  if (wsmoe::config_to_json(wsmoe::parse_config(written, source)) != written) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json document = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (document.is_discarded()) {
    // Not JSON: an --set assignment on an empty config.
    document = nlohmann::json::object();
    try {
      wsmoe::apply_override(document, text);
    } catch (const wsmoe::ConfigError&) {
      return 0;
    }
  }
  check(document, wsmoe::ConfigSource::cli);
  check(document, wsmoe::ConfigSource::rest);
  return 0;
}
