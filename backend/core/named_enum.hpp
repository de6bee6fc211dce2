#pragma once
/// Enum names written once: each enum that has names outside the program (config values, CSV cells, REST
/// statuses) declares one table `enum_names(Enum)` beside its definition, found by argument-dependent
/// lookup, and `to_string`, `enum_from_name` and the allowed-values text of error messages all come from it.
///
///   enum class Colour { red, green };
///   inline constexpr EnumName<Colour> kColourNames[] = {{Colour::red, "red"}, {Colour::green, "green"}};
///   constexpr std::span<const EnumName<Colour>> enum_names(Colour) { return kColourNames; }
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace wsmoe {

template <class Enum>
struct EnumName {
  Enum value;
  const char* name;
};

/// An enum with a names table (the table lists every value, in the order messages list them).
template <class Enum>
concept NamedEnum = std::is_enum_v<Enum> && requires(Enum value) {
  { enum_names(value) } -> std::convertible_to<std::span<const EnumName<Enum>>>;
};

/// The value's name ("?" for a value outside the table, which the tables' tests rule out).
template <NamedEnum Enum>
constexpr const char* to_string(Enum value) {
  for (const EnumName<Enum>& entry : enum_names(Enum{}))
    if (entry.value == value) return entry.name;
  return "?";
}

/// The value named `name`, or nullopt.
template <NamedEnum Enum>
constexpr std::optional<Enum> enum_from_name(std::string_view name) {
  for (const EnumName<Enum>& entry : enum_names(Enum{}))
    if (name == entry.name) return entry.value;
  return std::nullopt;
}

/// Every name, in table order.
template <NamedEnum Enum>
std::vector<std::string> enum_name_list() {
  std::vector<std::string> names;
  for (const EnumName<Enum>& entry : enum_names(Enum{})) names.emplace_back(entry.name);
  return names;
}

/// Every name, comma-separated: "queued, running, finished".
template <NamedEnum Enum>
std::string enum_names_joined() {
  std::string text;
  for (const EnumName<Enum>& entry : enum_names(Enum{})) text += (text.empty() ? "" : ", ") + std::string(entry.name);
  return text;
}

}  // namespace wsmoe
