#include "experiment/curve_fields.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <string_view>
#include <variant>

#include "experiment/number_text.hpp"

namespace wsmoe {
namespace {

using Value = std::variant<std::int64_t, double, std::string>;

double per_point(double total, Eigen::Index points) {
  return total / static_cast<double>(std::max<Eigen::Index>(points, 1));
}

struct ValidationField {
  std::string_view name;
  Value (*value)(const ValidationCheck& check);
};

const std::array<ValidationField, 6> kFields{{
    {"val_points", [](const ValidationCheck& c) -> Value { return static_cast<std::int64_t>(c.points); }},
    {"val_mean_ll_before", [](const ValidationCheck& c) -> Value { return per_point(c.ll_before, c.points); }},
    {"val_mean_ll_after", [](const ValidationCheck& c) -> Value { return per_point(c.ll_after, c.points); }},
    {"val_rmse_before", [](const ValidationCheck& c) -> Value { return c.rmse_before; }},
    {"val_rmse_after", [](const ValidationCheck& c) -> Value { return c.rmse_after; }},
    {"reason", [](const ValidationCheck& c) -> Value { return std::string(to_string(c.reason)); }},
}};

}  // namespace

const std::vector<std::string>& validation_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const ValidationField& field : kFields) out.emplace_back(field.name);
    return out;
  }();
  return names;
}

std::vector<std::string> validation_cells(const CurvePoint& point) {
  std::vector<std::string> cells;
  for (const ValidationField& field : kFields) {
    if (!point.validation) {
      cells.emplace_back();
      continue;
    }
    cells.push_back(std::visit(
        [](const auto& v) -> std::string {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, double>) return format_number(v);
          else if constexpr (std::is_same_v<T, std::string>) return v;
          else return std::to_string(v);
        },
        field.value(*point.validation)));
  }
  return cells;
}

void add_validation_json(nlohmann::json& out, const CurvePoint& point) {
  for (const ValidationField& field : kFields) {
    auto& slot = out[std::string(field.name)];
    if (!point.validation) {
      slot = nullptr;
      continue;
    }
    slot = std::visit(
        [](const auto& v) -> nlohmann::json {
          if constexpr (std::is_same_v<std::decay_t<decltype(v)>, double>) return number_to_json(v);
          else return v;
        },
        field.value(*point.validation));
  }
}

}  // namespace wsmoe
