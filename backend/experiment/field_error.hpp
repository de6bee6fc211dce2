#pragma once
/// Bad input that names the field it is about: a dotted key path ("online.window") or a JSON path
/// ("gates[2].covariance"); empty for the document as a whole.
#include <stdexcept>
#include <string>

namespace wsmoe {

class FieldError : public std::runtime_error {
 public:
  FieldError(std::string field, const std::string& message) : std::runtime_error(message), field_(std::move(field)) {}
  [[nodiscard]] const std::string& field() const { return field_; }

 private:
  std::string field_;
};

}  // namespace wsmoe
