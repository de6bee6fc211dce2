#pragma once
/// Bad input that names the field it is about: a dotted key path ("online.window") or a JSON path
/// ("gates[2].covariance"); empty for the document as a whole.
#include <stdexcept>
#include <string>
#include <string_view>

namespace wsmoe {

/// What is wrong with the field, for code that must tell cases apart (never by message text).
enum class FieldErrorKind {
  invalid,      ///< present, but of the wrong type or out of range
  unknown_key,  ///< a key the schema does not know
  missing,      ///< a required field is absent
  conflict,     ///< fields that exclude each other, or disagree
};

class FieldError : public std::runtime_error {
 public:
  FieldError(std::string field, const std::string& message, FieldErrorKind kind = FieldErrorKind::invalid)
      : std::runtime_error(message), field_(std::move(field)), kind_(kind) {}
  [[nodiscard]] const std::string& field() const { return field_; }
  [[nodiscard]] FieldErrorKind kind() const { return kind_; }
  /// The field as a document that holds this one at `parent` names it: "online.window" under "config"
  /// is "config.online.window" ("" becomes "config"). For code that catches, renames and rethrows.
  void nest_under(std::string_view parent) {
    field_ = std::string(parent) + (field_.empty() ? "" : "." + field_);
  }

 private:
  std::string field_;
  FieldErrorKind kind_;
};

}  // namespace wsmoe
