// libFuzzer target: the model.json loader (model_from_json).
// Bad input may only ever be a ModelFormatError; a model that loads writes back to JSON that loads again.
#include <cstddef>
#include <cstdint>
#include <string>

#include "experiment/model_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json document =
      nlohmann::json::parse(reinterpret_cast<const char*>(data), reinterpret_cast<const char*>(data) + size, nullptr,
                            /*allow_exceptions=*/false);
  if (document.is_discarded()) return 0;
  wsmoe::SavedModel saved;
  try {
    saved = wsmoe::model_from_json(document, 200.0);
  } catch (const wsmoe::ModelFormatError&) {
    return 0;
  }
  const nlohmann::json written = wsmoe::model_to_json(saved.model, saved.standardizer);
  try {
    (void)wsmoe::model_from_json(nlohmann::json::parse(written.dump()), 200.0);
  } catch (const wsmoe::ModelFormatError&) {
    __builtin_trap();
  }
  return 0;
}
