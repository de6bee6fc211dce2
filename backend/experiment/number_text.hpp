#pragma once
/// Numbers as the files, messages and JSON answers of the project write them. One rule for numbers that
/// are not finite: the text "nan", "inf" or "-inf", in a CSV cell as it is and in JSON as a string (JSON has
/// no such numbers), so that every double reads back exactly.
#include <string>

#include <nlohmann/json.hpp>

namespace wsmoe {

/// The shortest text that reads back to the same double: "1e-60", "0.95"; "inf", "-inf", "nan".
std::string format_number(double value);

/// A double as JSON: a number when finite, else format_number's text as a string ("nan", "inf", "-inf").
nlohmann::json number_to_json(double value);
/// The double number_to_json wrote, exactly; throws std::invalid_argument for any other JSON.
double number_from_json(const nlohmann::json& value);

}  // namespace wsmoe
