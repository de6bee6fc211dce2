#pragma once
// The hostile-input tables of tests/hostile/cases/ (docs/reliability.md: what each table holds and how to
// add a case). Every entry point reads the same tables: config.json goes through parse_config, POST
// /api/runs and `wsmoe run --config`; csv.json through parse_csv, POST /api/datasets and `wsmoe run
// --set dataset=FILE`; model.json through model_from_json, `wsmoe predict --model` and `wsmoe run
// --init-model`; rest.json and cli.json hold what only one entry point has.
#include <algorithm>
#include <cstddef>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace wsmoe::hostile {

using nlohmann::json;

/// A table file of tests/hostile/cases, parsed.
inline json read_table(const std::string& file) {
  const std::string path = std::string(WSMOE_HOSTILE_CASES) + "/" + file;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return json::parse(text.str());
}

/// The cases of a list of entries: its objects (strings are section headings).
inline std::vector<json> cases_of(const json& entries) {
  std::vector<json> cases;
  for (const json& entry : entries)
    if (entry.is_object()) cases.push_back(entry);
  return cases;
}

/// A text field of a case: a string, or {"head", "repeat", "times", "tail"} for large inputs.
inline std::string text_of(const json& spec) {
  if (spec.is_string()) return spec.get<std::string>();
  const std::string repeat = spec.at("repeat").get<std::string>();
  const auto times = spec.at("times").get<std::size_t>();
  std::string text = spec.value("head", std::string());
  text.reserve(text.size() + repeat.size() * times + 64);
  for (std::size_t i = 0; i < times; ++i) text += repeat;
  return text + spec.value("tail", std::string());
}

/// A case as INFO shows it: its JSON, large texts shortened.
inline std::string describe(const json& c) {
  std::string text = c.dump(-1, ' ', false, json::error_handler_t::replace);
  constexpr std::size_t limit = 300;
  if (text.size() > limit) text = text.substr(0, limit) + "...";
  return text;
}

/// Whether `haystack` contains `needle`.
inline bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

/// Replaces every `from` in `text` by `to`.
inline std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

// ---- config.json: {"config", "field", "message", "source"?: "cli"|"rest", "data"?: true} ----------------

/// Whether a config case applies to `source` ("cli" or "rest").
inline bool applies_to(const json& c, const std::string& source) {
  return !c.contains("source") || c.at("source") == source;
}

// ---- csv.json: {"csv", "at": "line:column"|"line"|"", "message"} or {"csv", "columns", "rows"} -----------

inline bool accepted(const json& c) { return c.value("accepted", false) || c.contains("rows"); }

/// The line and column of a rejected CSV case ("3:2" → 3, 2; "3" → 3, 0; "" → 0, 0).
inline std::pair<int, int> location_of(const json& c) {
  const std::string at = c.at("at").get<std::string>();
  if (at.empty()) return {0, 0};
  const std::size_t colon = at.find(':');
  if (colon == std::string::npos) return {std::stoi(at), 0};
  return {std::stoi(at.substr(0, colon)), std::stoi(at.substr(colon + 1))};
}

/// How a CsvError from `source` starts for a case: "source:line:column: ", "source:line: " or "source: ".
inline std::string located(const std::string& source, const json& c) {
  const auto [line, column] = location_of(c);
  std::string out = source;
  for (const int part : {line, line > 0 ? column : 0}) {
    if (part <= 0) continue;
    out += ':';
    out += std::to_string(part);
  }
  out += ": ";
  return out;
}

// ---- model.json: {"base": model, "cases": [{"patch" | "document", "field", "message"} | {"patch", "accepted"}]}

/// The document of a model case: the base with its JSON Patch applied, or the case's whole "document".
inline json model_document(const json& table, const json& c) {
  if (c.contains("document")) return c.at("document");
  return table.at("base").patch(c.at("patch"));
}

}  // namespace wsmoe::hostile
