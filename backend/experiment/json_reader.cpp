#include "experiment/json_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "experiment/number_text.hpp"

namespace wsmoe {
namespace {

using nlohmann::json;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::string lowercase(std::string_view text) {
  std::string result(text);
  std::transform(result.begin(), result.end(), result.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return result;
}

/// Levenshtein distance (insertions, deletions and substitutions cost 1).
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

/// The candidate `word` most likely misspells: one equal but for case, else the
/// nearest within edit distance 2 (and shorter than the candidate, so that a
/// two-letter key does not suggest every other two-letter key).
std::optional<std::string> closest(std::string_view word, const std::vector<std::string>& candidates) {
  const std::string lowered = lowercase(word);
  std::optional<std::string> best;
  std::size_t best_distance = 3;
  for (const std::string& candidate : candidates) {
    if (lowercase(candidate) == lowered) return candidate;
    const std::size_t distance = edit_distance(word, candidate);
    if (distance < best_distance && distance < candidate.size()) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

}  // namespace

std::string join_path(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

std::string index_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

std::string shortened_json(const json& value) {
  // A --set value is any byte string: invalid UTF-8 is shown as U+FFFD rather than thrown over.
  std::string text = value.dump(-1, ' ', false, json::error_handler_t::replace);
  constexpr std::size_t max_length = 60;
  if (text.size() > max_length) text = text.substr(0, max_length - 3) + "...";
  return text;
}

std::string quote_value(const json& value) {
  if (value.is_object()) return "an object";
  if (value.is_array()) return "an array";
  if (value.is_number_float() && !std::isfinite(value.get<double>())) return format_number(value.get<double>());
  return shortened_json(value);
}

std::string must_be(const std::string& subject, const std::string& requirement, const json& value) {
  return subject + " must be " + requirement + " (got " + quote_value(value) + ")";
}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates,
                         const std::string& parent) {
  const auto suggestion = closest(word, candidates);
  return suggestion ? "; did you mean '" + join_path(parent, *suggestion) + "'?" : "";
}

std::string join_or(const std::vector<std::string>& items) {
  std::string text;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) text += i + 1 == items.size() ? " or " : ", ";
    text += items[i];
  }
  return text;
}

std::string list_names(const std::vector<std::string>& names, std::string_view alternative) {
  std::vector<std::string> items;
  for (const std::string& name : names) items.push_back('"' + name + '"');
  if (!alternative.empty()) items.emplace_back(alternative);
  return join_or(items);
}

// ---- key paths ----------------------------------------------------------------

std::vector<std::string> split_key_path(std::string_view path) {
  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const std::size_t dot = path.find('.', begin);
    parts.emplace_back(path.substr(begin, dot == std::string_view::npos ? std::string_view::npos : dot - begin));
    if (dot == std::string_view::npos) return parts;
    begin = dot + 1;
  }
}

const json* find_key_path(const json& document, const std::vector<std::string>& parts) {
  const json* node = &document;
  for (const std::string& part : parts) {
    if (!node->is_object()) return nullptr;
    const auto it = node->find(part);
    if (it == node->end()) return nullptr;
    node = &*it;
  }
  return node;
}

KeyPathWalk walk_key_path(json& document, const std::vector<std::string>& parts) {
  json* node = &document;
  std::string walked;
  for (const std::string& part : parts) {
    if (node->is_null()) *node = json::object();
    if (!node->is_object()) return {node, false, walked};
    node = &(*node)[part];
    walked = join_path(walked, part);
  }
  return {node, true, walked};
}

// ---- ranges -------------------------------------------------------------------

bool Range::contains(double value) const {
  return (low_open ? value > low : value >= low) && (high_open ? value < high : value <= high);
}

std::string Range::text() const {
  if (std::isinf(high)) return (low_open ? "greater than " : "at least ") + format_number(low);
  return std::string("in ") + (low_open ? "(" : "[") + format_number(low) + ", " + format_number(high) +
         (high_open ? ")" : "]");
}

Range at_least(double low) { return {low, false, kInfinity, false}; }
Range positive() { return {0.0, true, kInfinity, false}; }
Range open_interval(double low, double high) { return {low, true, high, true}; }
Range left_open_interval(double low, double high) { return {low, true, high, false}; }
Range right_open_interval(double low, double high) { return {low, false, high, true}; }

std::string IntRange::text() const {
  return high ? "between " + std::to_string(low) + " and " + std::to_string(*high) : "at least " + std::to_string(low);
}

IntRange from(std::int64_t low) { return {low, std::nullopt}; }
IntRange between(std::int64_t low, std::int64_t high) { return {low, high}; }

// ---- the reader ---------------------------------------------------------------

JsonReader::JsonReader(const json& object, std::string path, Raise raise_error, std::string document)
    : object_(object), path_(std::move(path)), raise_(raise_error), document_(std::move(document)) {
  if (!object_.is_object()) fail(path_, "an object", object_);
}

const json& JsonReader::empty_object() {
  static const json empty = json::object();
  return empty;
}

const json* JsonReader::find(std::string_view key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.emplace_back(key);
  const auto it = object_.find(std::string(key));
  return it == object_.end() ? nullptr : &*it;
}

const json& JsonReader::required(std::string_view key, std::string_view what) {
  const json* value = find(key);
  if (value == nullptr) {
    raise(FieldErrorKind::missing, path(key),
          path(key) + " is required" + (what.empty() ? "" : " (" + std::string(what) + ")"));
  }
  return *value;
}

void JsonReader::raise(FieldErrorKind kind, const std::string& path, const std::string& message) const {
  raise_(kind, path, message);
  throw FieldError(path, message, kind);  // a Raise that returned: still never return
}

void JsonReader::fail(const std::string& path, const std::string& requirement, const json& value) const {
  raise(FieldErrorKind::invalid, path, must_be(display(path), requirement, value));
}

double JsonReader::number(const json& value, const std::string& path, const Range& range) const {
  if (!value.is_number()) fail(path, "a number", value);
  const auto number = value.get<double>();
  if (!std::isfinite(number)) fail(path, "a finite number", value);
  if (!range.contains(number)) fail(path, range.text(), value);
  return number;
}

std::int64_t JsonReader::integer(const json& value, const std::string& path, const IntRange& range,
                                 std::int64_t type_max) const {
  if (!value.is_number_integer()) fail(path, "an integer", value);
  const std::int64_t high = range.high.value_or(type_max);
  const std::string too_large = range.high ? range.text() : "at most " + std::to_string(high);
  // Unsigned JSON integers may exceed every int64 limit.
  if (value.is_number_unsigned() && value.get<std::uint64_t>() > static_cast<std::uint64_t>(high)) {
    fail(path, too_large, value);
  }
  const auto number = value.get<std::int64_t>();
  if (number < range.low) fail(path, range.text(), value);
  if (number > high) fail(path, too_large, value);
  return number;
}

std::string JsonReader::string(const json& value, const std::string& path) const {
  if (!value.is_string() || value.get_ref<const std::string&>().empty()) fail(path, "a non-empty string", value);
  return value.get<std::string>();
}

std::size_t JsonReader::choice(const json& value, const std::string& path, const std::vector<std::string>& names,
                               std::string_view alternative) const {
  const std::string allowed = list_names(names, alternative);
  if (!value.is_string()) fail(path, allowed, value);
  const auto& text = value.get_ref<const std::string&>();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (text == names[i]) return i;
  raise(FieldErrorKind::invalid, path, must_be(display(path), allowed, value) + did_you_mean(text, names));
}

void JsonReader::read_bool(std::string_view key, bool& out) {
  if (const json* value = find(key)) {
    if (!value->is_boolean()) fail(path(key), "true or false", *value);
    out = value->get<bool>();
  }
}

void JsonReader::read_number(std::string_view key, double& out, const Range& range) {
  if (const json* value = find(key)) out = number(*value, path(key), range);
}

void JsonReader::read_string(std::string_view key, std::string& out) {
  if (const json* value = find(key)) out = string(*value, path(key));
}

void JsonReader::exclusive(std::initializer_list<std::string_view> keys) const {
  std::optional<std::string_view> first;
  for (std::string_view key : keys) {
    if (!has(key)) continue;
    if (first) raise(FieldErrorKind::conflict, path(key), path(*first) + " and " + path(key) + " are mutually exclusive");
    first = key;
  }
}

void JsonReader::finish(UnknownKeyHint hint) const {
  for (const auto& item : object_.items()) {
    if (std::find(known_.begin(), known_.end(), item.key()) != known_.end()) continue;
    const std::string suffix = hint == UnknownKeyHint::nearest ? did_you_mean(item.key(), known_, path_)
                                                               : "; " + display(path_) + " takes " + join_or(known_);
    raise(FieldErrorKind::unknown_key, path(item.key()), "unknown key '" + path(item.key()) + "'" + suffix);
  }
}

}  // namespace wsmoe
