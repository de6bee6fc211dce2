#pragma once
/// Numbers as the files and messages of the experiment layer write them.
#include <string>

namespace wsmoe {

/// The shortest text that reads back to the same double: "1e-60", "0.95"; "inf", "-inf", "nan".
std::string format_number(double value);

}  // namespace wsmoe
