#pragma once
/// The CLI's input files and its bad-input handling, shared by the subcommands: reading a
/// text, JSON or model file (errors name the file, and the line and column for JSON), and
/// running a command so that bad input becomes a message and exit status 2.
#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "experiment/model_json.hpp"

namespace wsmoe::cli {

inline constexpr int kBadInput = 2;

/// Bad input, already phrased for the user.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string read_text_file(const std::string& path);
nlohmann::json read_json_file(const std::string& path);
/// As read_json_file, keeping the order of object keys (sweep specs).
nlohmann::ordered_json read_ordered_json_file(const std::string& path);
/// model_from_json of the file, its errors as InputError naming the file and the field.
SavedModel read_model_file(const std::string& path, double p_init, RlsCentre unnamed_centre = RlsCentre::origin);

/// Runs `action`, turning every kind of bad input into "error: …" on `err` and exit status 2
/// (any other exception: status 1).
int guarded(const std::function<int()>& action, std::ostream& err);
int guarded(const std::function<int()>& action);

}  // namespace wsmoe::cli
