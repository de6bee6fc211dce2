#pragma once
/// Reading a JSON document field by field with errors that name the field: the one helper behind the
/// config, sweep and model parsers.
///
/// A JsonReader reads one JSON object at a key path ("online"). It hands out typed, range-checked values
/// and remembers which keys it was asked for, so that finish() can reject every other key, suggesting the
/// nearest known one. Every failure throws through the reader's `Raise` function, so each parser throws its
/// own FieldError subclass (ConfigError, SweepError, …) with the same messages:
///   "<path> must be <requirement> (got <value>)", "unknown key '<path>'; did you mean '<path>'?".
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/named_enum.hpp"
#include "experiment/field_error.hpp"

namespace wsmoe {

/// Throws the parser's FieldError subclass for (kind, field, message); never returns.
using Raise = void (*)(FieldErrorKind kind, const std::string& field, const std::string& message);

/// "a.b" from "a" and "b"; `key` alone when `parent` is empty.
std::string join_path(const std::string& parent, std::string_view key);
/// A given value as messages quote it: scalars as JSON text (shortened), containers by kind.
std::string quote_value(const nlohmann::json& value);
/// "; did you mean '<parent.candidate>'?" for a near miss of `word` among `candidates`, else "".
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates,
                         const std::string& parent = "");
/// The allowed values as messages list them: "\"a\", \"b\" or \"c\"", plus an unquoted `alternative` last.
std::string list_names(const std::vector<std::string>& names, std::string_view alternative = "");

/// An interval for a real-valued field; either end may be open, closed or absent (±∞).
struct Range {
  double low = -std::numeric_limits<double>::infinity();
  bool low_open = false;
  double high = std::numeric_limits<double>::infinity();
  bool high_open = false;

  [[nodiscard]] bool contains(double value) const;
  /// "at least 1", "greater than 0", "in (0, 1]".
  [[nodiscard]] std::string text() const;
};

Range at_least(double low);
Range positive();
Range open_interval(double low, double high);       ///< (low, high)
Range left_open_interval(double low, double high);  ///< (low, high]

/// An interval for an integer field; without `high` the field's type sets the limit.
struct IntRange {
  std::int64_t low = 0;
  std::optional<std::int64_t> high;

  /// "between 1 and 10", "at least 0".
  [[nodiscard]] std::string text() const;
};

IntRange from(std::int64_t low);
IntRange between(std::int64_t low, std::int64_t high);

class JsonReader {
 public:
  /// Raises unless `object` is a JSON object.
  JsonReader(const nlohmann::json& object, std::string path, Raise raise_error);

  /// The dotted path of `key` in this object.
  [[nodiscard]] std::string path(std::string_view key) const { return join_path(path_, key); }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] Raise raiser() const { return raise_; }

  /// Whether `key` is present (does not make it known).
  [[nodiscard]] bool has(std::string_view key) const { return object_.contains(std::string(key)); }

  /// The value at `key`, or nullptr when absent; `key` becomes known.
  const nlohmann::json* find(std::string_view key);

  /// "<path> must be <requirement> (got <value>)".
  [[noreturn]] void fail(const std::string& path, const std::string& requirement, const nlohmann::json& value) const;
  /// Raises `message` about `path` with `kind`.
  [[noreturn]] void raise(FieldErrorKind kind, const std::string& path, const std::string& message) const;

  // Typed values at any path (the value need not be a member of this object).
  [[nodiscard]] double number(const nlohmann::json& value, const std::string& path, const Range& range) const;
  [[nodiscard]] std::int64_t integer(const nlohmann::json& value, const std::string& path, const IntRange& range,
                                     std::int64_t type_max) const;
  [[nodiscard]] std::string string(const nlohmann::json& value, const std::string& path) const;
  /// One of `names`; `alternative` names what else the field takes ("a positive number").
  [[nodiscard]] std::size_t choice(const nlohmann::json& value, const std::string& path,
                                   const std::vector<std::string>& names, std::string_view alternative = "") const;
  template <NamedEnum Enum>
  [[nodiscard]] Enum enumeration(const nlohmann::json& value, const std::string& path,
                                 std::string_view alternative = "") const {
    return enum_names(Enum{})[choice(value, path, enum_name_list<Enum>(), alternative)].value;
  }

  // Each read leaves `out` (the default) alone when the key is absent.
  void read_bool(std::string_view key, bool& out);
  void read_number(std::string_view key, double& out, const Range& range);
  void read_string(std::string_view key, std::string& out);
  template <class Int>
  void read_integer(std::string_view key, Int& out, const IntRange& range) {
    constexpr auto type_max = static_cast<std::int64_t>(
        std::min<std::uint64_t>(std::numeric_limits<Int>::max(), std::numeric_limits<std::int64_t>::max()));
    if (const nlohmann::json* value = find(key)) out = static_cast<Int>(integer(*value, path(key), range, type_max));
  }
  template <NamedEnum Enum>
  void read_enum(std::string_view key, Enum& out) {
    if (const nlohmann::json* value = find(key)) out = enumeration<Enum>(*value, path(key));
  }

  /// Reads the object at `key` (absent: an empty one) with `body(JsonReader&)`, then finishes it.
  template <class Body>
  void section(std::string_view key, Body&& body) {
    const nlohmann::json* value = find(key);
    JsonReader inner(value ? *value : empty_object(), path(key), raise_);
    body(inner);
    inner.finish();
  }

  /// At most one of `keys` may be present.
  void exclusive(std::initializer_list<std::string_view> keys) const;

  /// Raises unknown_key for the first key that no read asked for.
  void finish() const;

 private:
  static const nlohmann::json& empty_object();

  const nlohmann::json& object_;
  std::string path_;
  Raise raise_;
  std::vector<std::string> known_;
};

}  // namespace wsmoe
