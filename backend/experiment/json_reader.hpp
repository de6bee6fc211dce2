#pragma once
/// Reading a JSON document field by field with errors that name the field: the one helper behind the
/// config, sweep and model parsers.
///
/// A JsonReader reads one JSON object at a path ("online", "gates[2]"). It hands out typed, range-checked
/// values and remembers which keys it was asked for, so that finish() can reject every other key, suggesting
/// the nearest known one (or listing them all). Every failure throws through the reader's `Raise` function,
/// so each parser throws its own FieldError subclass (ConfigError, SweepError, …) with the same messages:
///   "<path> must be <requirement> (got <value>)", "<path> is required",
///   "unknown key '<path>'; did you mean '<path>'?".
/// Dotted key paths ("online.window") in documents are split, found and set by the *_key_path functions.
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
/// "a[3]": the path of an array's element.
std::string index_path(const std::string& parent, std::size_t index);
/// A value as compact JSON text, shortened to 60 characters (invalid UTF-8 shown as U+FFFD).
std::string shortened_json(const nlohmann::json& value);
/// A given value as messages quote it: scalars as JSON text (shortened), containers by kind.
std::string quote_value(const nlohmann::json& value);
/// "<subject> must be <requirement> (got <value>)".
std::string must_be(const std::string& subject, const std::string& requirement, const nlohmann::json& value);
/// "; did you mean '<parent.candidate>'?" for a near miss of `word` among `candidates`, else "".
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates,
                         const std::string& parent = "");
/// Items as a sentence lists them: "a, b or c".
std::string join_or(const std::vector<std::string>& items);
/// The allowed values as messages list them: "\"a\", \"b\" or \"c\"", plus an unquoted `alternative` last.
std::string list_names(const std::vector<std::string>& names, std::string_view alternative = "");

// ---- dotted key paths ("online.window") in a document ---------------------------

/// The parts of a dotted key path: "online.window" → {"online", "window"}; empty parts are kept
/// ("a..b" → {"a", "", "b"}, "" → {""}) for the caller to reject.
std::vector<std::string> split_key_path(std::string_view path);
/// The value at `parts` in `document`, or nullptr when a part is missing or not an object.
const nlohmann::json* find_key_path(const nlohmann::json& document, const std::vector<std::string>& parts);

/// Where walk_key_path stopped.
struct KeyPathWalk {
  nlohmann::json* node;  ///< the slot at the end of the path, or the value that is not an object in its way
  bool reached;          ///< whether `node` is the slot
  std::string walked;    ///< the dotted path of `node` when not reached ("" for the document itself)
};
/// Walks `parts` into `document`, creating missing objects (a null becomes one), so that the caller can
/// set the slot at the end.
KeyPathWalk walk_key_path(nlohmann::json& document, const std::vector<std::string>& parts);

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
Range right_open_interval(double low, double high); ///< [low, high)

/// An interval for an integer field; without `high` the field's type sets the limit.
struct IntRange {
  std::int64_t low = 0;
  std::optional<std::int64_t> high;

  /// "between 1 and 10", "at least 0".
  [[nodiscard]] std::string text() const;
};

IntRange from(std::int64_t low);
IntRange between(std::int64_t low, std::int64_t high);

/// What finish() adds to "unknown key '<path>'": the nearest known key, or all of them.
enum class UnknownKeyHint {
  nearest,  ///< "; did you mean 'online.window'?" (when one is near)
  all,      ///< "; random takes samples or ranges"
};

class JsonReader {
 public:
  /// Raises unless `object` is a JSON object. `document` names the object at path "" in messages.
  JsonReader(const nlohmann::json& object, std::string path, Raise raise_error, std::string document = "the config");
  /// The reader keeps a reference to `object`: a temporary would dangle after the constructor.
  JsonReader(nlohmann::json&& object, std::string path, Raise raise_error, std::string document = "the config") = delete;

  /// The dotted path of `key` in this object.
  [[nodiscard]] std::string path(std::string_view key) const { return join_path(path_, key); }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] Raise raiser() const { return raise_; }

  /// Whether `key` is present (does not make it known).
  [[nodiscard]] bool has(std::string_view key) const { return object_.contains(std::string(key)); }

  /// The value at `key`, or nullptr when absent; `key` becomes known.
  const nlohmann::json* find(std::string_view key);
  /// The value at `key`; raises missing "<path> is required" (plus " (<what>)") when absent.
  const nlohmann::json& required(std::string_view key, std::string_view what = "");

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
    JsonReader inner(value ? *value : empty_object(), path(key), raise_, document_);
    body(inner);
    inner.finish();
  }

  /// At most one of `keys` may be present.
  void exclusive(std::initializer_list<std::string_view> keys) const;

  /// Raises unknown_key for the first key that no read asked for, with `hint`.
  void finish(UnknownKeyHint hint = UnknownKeyHint::nearest) const;

 private:
  static const nlohmann::json& empty_object();
  /// How messages call the object at `path`.
  [[nodiscard]] std::string display(const std::string& path) const { return path.empty() ? document_ : path; }

  const nlohmann::json& object_;
  std::string path_;
  Raise raise_;
  std::string document_;
  std::vector<std::string> known_;
};

}  // namespace wsmoe
