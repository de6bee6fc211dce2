#include "cli/input.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "experiment/config_json.hpp"
#include "experiment/dataset.hpp"

namespace wsmoe::cli {
namespace {

template <class Json>
Json parse_json_file(const std::string& path) {
  const std::string text = read_text_file(path);
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for a number such as 1e999
    throw InputError(path + ": not valid JSON: " + e.what());
  }
}

}  // namespace

std::string read_text_file(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw InputError(path + ": cannot open: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

nlohmann::json read_json_file(const std::string& path) { return parse_json_file<nlohmann::json>(path); }

nlohmann::ordered_json read_ordered_json_file(const std::string& path) {
  return parse_json_file<nlohmann::ordered_json>(path);
}

SavedModel read_model_file(const std::string& path, double p_init, RlsCentre unnamed_centre) {
  try {
    return model_from_json(read_json_file(path), p_init, unnamed_centre);
  } catch (const ModelFormatError& e) {
    throw InputError(path + ": " + (e.field().empty() ? "" : "field '" + e.field() + "': ") + e.what());
  }
}

int guarded(const std::function<int()>& action, std::ostream& err) {
  try {
    return action();
  } catch (const ConfigError& e) {
    err << "error: config" << (e.field().empty() ? "" : " key '" + e.field() + "'") << ": " << e.what() << "\n";
  } catch (const FieldError& e) {  // a CSV's, a model file's or a sweep spec's: what() names the place
    err << "error: " << e.what() << "\n";
  } catch (const InputError& e) {
    err << "error: " << e.what() << "\n";
  } catch (const std::invalid_argument& e) {
    err << "error: " << e.what() << "\n";
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return 1;
  }
  return kBadInput;
}

int guarded(const std::function<int()>& action) { return guarded(action, std::cerr); }

}  // namespace wsmoe::cli
