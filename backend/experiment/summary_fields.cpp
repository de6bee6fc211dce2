#include "experiment/summary_fields.hpp"

#include <algorithm>
#include <limits>
#include <type_traits>

#include "experiment/auto_values.hpp"
#include "experiment/number_text.hpp"

namespace wsmoe {
namespace {

using nlohmann::json;

/// The tooltip of the thesis' figures beneath the RMSE columns.
constexpr std::string_view kThesisRmse =
    "The thesis’ “RMSE” column as printed; for Tables 6.1–6.4 it behaves like an MSE";

/// The type of the value a member pointer points at: double for `double Summary::*`.
template <class Member>
struct member_value;
template <class T, class Row>
struct member_value<T Row::*> {
  using type = T;
};
template <class Member>
using member_value_t = typename member_value<Member>::type;

/// A value as a CSV cell: text as it is, booleans 1/0, numbers as format_number, an undefined one empty.
template <class T>
std::string cell_text(const T& value) {
  if constexpr (std::is_same_v<T, std::optional<double>>) return value ? format_number(*value) : std::string();
  else if constexpr (std::is_same_v<T, std::string>) return value;
  else if constexpr (std::is_same_v<T, bool>) return value ? "1" : "0";
  else if constexpr (std::is_same_v<T, double>) return format_number(value);
  else return std::to_string(value);
}

template <class T>
json cell_json(const T& value) {
  if constexpr (std::is_same_v<T, std::optional<double>>) return value ? number_to_json(*value) : json(nullptr);
  else if constexpr (std::is_same_v<T, double>) return number_to_json(value);
  else return json(value);
}

template <class T>
const char* type_name() {
  if constexpr (std::is_same_v<T, std::string>) return "text";
  else if constexpr (std::is_same_v<T, bool>) return "boolean";
  else if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::optional<double>>) return "number";
  else return "integer";
}

/// Calls `f` with the value of `field` in `summary`.
template <class F>
decltype(auto) with_value(const Summary& summary, const SummaryField& field, F&& f) {
  return std::visit([&](auto member) -> decltype(auto) { return f(summary.*member); }, field.member);
}

template <class F>
decltype(auto) with_value(const TrialResult& trial, const TrialField& field, F&& f) {
  return std::visit(
      [&](auto member) -> decltype(auto) {
        if constexpr (std::is_same_v<decltype(member), double Evaluation::*>) return f(trial.evaluation.*member);
        else if constexpr (std::is_same_v<decltype(member), std::optional<double> ContinualFigures::*>)
          return f(trial.continual.*member);
        else if constexpr (std::is_same_v<decltype(member), double OnlineOptions::*>) return f(trial.online.*member);
        else return f(trial.*member);
      },
      field.member);
}

/// The names of `fields`, in their order.
template <class Field>
std::vector<std::string> names_of(const std::vector<Field>& fields) {
  std::vector<std::string> names;
  for (const Field& field : fields) names.emplace_back(field.name);
  return names;
}

/// `row`'s value of every field of `fields` as a CSV cell.
template <class Row, class Field>
std::vector<std::string> cells_of(const Row& row, const std::vector<Field>& fields) {
  std::vector<std::string> cells;
  for (const Field& field : fields)
    cells.push_back(with_value(row, field, [](const auto& value) { return cell_text(value); }));
  return cells;
}

/// {name: value} of `row` for every field of `fields`.
template <class Row, class Field>
json object_of(const Row& row, const std::vector<Field>& fields) {
  json object = json::object();
  for (const Field& field : fields)
    object[std::string(field.name)] = with_value(row, field, [](const auto& value) { return cell_json(value); });
  return object;
}

json text_or_null(std::string_view text) { return text.empty() ? json(nullptr) : json(std::string(text)); }

json positive_or_null(int value) { return value > 0 ? json(value) : json(nullptr); }

}  // namespace

const char* to_string(Better better) {
  switch (better) {
    case Better::lower: return "lower";
    case Better::higher: return "higher";
    case Better::none: break;
  }
  return "none";
}

const std::vector<SummaryField>& summary_fields() {
  using B = Better;
  static const std::vector<SummaryField> fields{
      {.name = "dataset", .member = &Summary::dataset, .label = "dataset", .title = "The dataset the run learned"},
      {.name = "method", .member = &Summary::method, .label = "method", .title = "The learning method the run used"},
      {.name = "days", .member = &Summary::days, .label = "days", .title = "Day-night cycles run (em: 1)"},
      {.name = "bounds", .member = &Summary::bounds, .label = "bounds",
       .title = "Whether the nights' KL trust regions were on (1) or off (0)"},
      {.name = "splitting_threshold", .member = &Summary::splitting_threshold, .label = "splitting threshold",
       .title = "The online splitting threshold"},
      {.name = "trials", .member = &Summary::trials, .label = "trials", .title = "Trials run (seeds seed … seed+trials−1)"},
      {.name = "model_size_avg", .member = &Summary::model_size_avg, .better = B::lower,
       .label = "experts, mean over trials", .title = "Mean number of experts at the end",
       .column = {1, "Size", "", 3}, .metric_order = 7, .headline = true, .published = "size"},
      {.name = "ll_best", .member = &Summary::ll_best, .better = B::higher, .label = "test log likelihood, best trial",
       .title = "Best (highest) test log likelihood", .column = {3, "best", "Test log likelihood"},
       .metric_order = 4, .published = "ll_best"},
      {.name = "ll_avg", .member = &Summary::ll_avg, .better = B::higher, .label = "test log likelihood, mean",
       .title = "Mean test log likelihood over trials", .column = {2, "avg", "Test log likelihood"},
       .metric_order = 3, .headline = true, .published = "ll_avg"},
      {.name = "ll_std", .member = &Summary::ll_std, .better = B::lower,
       .label = "test log likelihood, standard deviation", .title = "Standard deviation over trials",
       .column = {4, "std", "Test log likelihood"}, .metric_order = 9},
      {.name = "rmse_best", .member = &Summary::rmse_best, .better = B::lower, .label = "RMSE, best trial",
       .title = "Best (lowest) test RMSE", .column = {6, "best", "RMSE"}, .metric_order = 2,
       .published = "rmse_best", .published_title = kThesisRmse},
      {.name = "rmse_avg", .member = &Summary::rmse_avg, .better = B::lower, .label = "RMSE, mean over trials",
       .title = "Mean test RMSE over trials", .column = {5, "avg", "RMSE"}, .metric_order = 1, .headline = true,
       .published = "rmse_avg", .published_title = kThesisRmse},
      {.name = "rmse_std", .member = &Summary::rmse_std, .better = B::lower, .label = "RMSE, standard deviation",
       .title = "Standard deviation over trials", .column = {7, "std", "RMSE"}, .metric_order = 8,
       .published_title = kThesisRmse},
      {.name = "mse_best", .member = &Summary::mse_best, .better = B::lower, .label = "MSE, best trial",
       .title = "Best (lowest) test MSE", .column = {9, "best", "MSE"}, .metric_order = 6},
      {.name = "mse_avg", .member = &Summary::mse_avg, .better = B::lower, .label = "MSE, mean over trials",
       .title = "Mean test MSE (the thesis’ “RMSE” column behaves like it)", .column = {8, "avg", "MSE"},
       .metric_order = 5},
      {.name = "mse_std", .member = &Summary::mse_std, .better = B::lower, .label = "MSE, standard deviation",
       .title = "Standard deviation of the test MSE over trials", .metric_order = 10},
      {.name = "seconds", .member = &Summary::seconds, .better = B::lower, .label = "seconds",
       .title = "Wall-clock seconds the run took", .metric_order = 11},
      {.name = "bwt_avg", .member = &Summary::bwt_avg, .better = B::lower, .label = "backward transfer, mean",
       .title = "Mean over i < T of R[T][i] − R[i][i]: how much earlier days' RMSE rose by the end "
                "(positive: forgotten); empty for one day",
       .column = {10, "bwt", "Forgetting"}, .metric_order = 12},
      {.name = "bwt_rel_avg", .member = &Summary::bwt_rel_avg, .better = B::lower,
       .label = "relative backward transfer, mean",
       .title = "Mean over i < T of (R[T][i] − R[i][i]) / R[i][i]: bwt relative to each day's own RMSE",
       .column = {11, "bwt rel", "Forgetting"}, .metric_order = 13},
      {.name = "learning_avg", .member = &Summary::learning_avg, .better = B::lower, .label = "learning RMSE, mean",
       .title = "Mean over days of R[i][i]: each day's test RMSE right after it was learned",
       .column = {12, "learning", "Forgetting"}, .metric_order = 14},
      {.name = "nmse_avg", .member = &Summary::nmse_avg, .better = B::lower, .label = "normalised MSE, mean",
       .title = "Each output's MSE over its test variance, averaged over outputs and trials (1: as good as the mean)",
       .column = {13, "avg", "nMSE"}, .metric_order = 15},
      {.name = "nmse_max_avg", .member = &Summary::nmse_max_avg, .better = B::lower,
       .label = "worst output's normalised MSE, mean",
       .title = "The worst output's normalised MSE, averaged over trials",
       .column = {14, "worst", "nMSE"}, .metric_order = 16},
      {.name = "test_set", .member = &Summary::test_set, .label = "test set",
       .title = "The points the metrics are on: given (a test set of the task's own or named), holdout (rows of "
                "the training data held out) or train (the training points)"},
  };
  return fields;
}

const SummaryField* find_summary_field(std::string_view name) {
  for (const SummaryField& field : summary_fields())
    if (field.name == name) return &field;
  return nullptr;
}

std::vector<const SummaryField*> metric_fields() {
  std::vector<const SummaryField*> metrics;
  for (const SummaryField& field : summary_fields())
    if (field.better != Better::none) metrics.push_back(&field);
  std::sort(metrics.begin(), metrics.end(),
            [](const SummaryField* a, const SummaryField* b) { return a->metric_order < b->metric_order; });
  return metrics;
}

double summary_number(const Summary& summary, const SummaryField& field) {
  if (const auto* optional = std::get_if<std::optional<double> Summary::*>(&field.member))
    return (summary.**optional).value_or(std::numeric_limits<double>::quiet_NaN());
  return summary.*std::get<double Summary::*>(field.member);
}

const std::vector<std::string>& summary_columns() {
  static const std::vector<std::string> columns = names_of(summary_fields());
  return columns;
}

std::vector<std::string> summary_cells(const Summary& summary) { return cells_of(summary, summary_fields()); }

json summary_to_json(const Summary& summary) { return object_of(summary, summary_fields()); }

Summary summary_from_json(const json& document) {
  Summary summary;
  for (const SummaryField& field : summary_fields()) {
    const std::string name(field.name);
    std::visit(
        [&](auto member) {
          using T = member_value_t<decltype(member)>;
          if constexpr (std::is_same_v<T, std::optional<double>>) {
            const auto found = document.find(name);  // absent from documents older than the field
            if (found != document.end() && !found->is_null()) summary.*member = number_from_json(*found);
          } else if constexpr (std::is_same_v<T, double>) {
            summary.*member = number_from_json(document.at(name));
          } else {
            summary.*member = document.at(name).get<T>();
          }
        },
        field.member);
  }
  return summary;
}

json summary_fields_json() {
  json list = json::array();
  for (const SummaryField& f : summary_fields()) {
    const char* type = std::visit([](auto member) { return type_name<member_value_t<decltype(member)>>(); }, f.member);
    list.push_back({{"name", std::string(f.name)},
                    {"type", type},
                    {"better", f.better == Better::none ? json(nullptr) : json(to_string(f.better))},
                    {"label", std::string(f.label)},
                    {"title", std::string(f.title)},
                    {"column", positive_or_null(f.column.position)},
                    {"heading", text_or_null(f.column.heading)},
                    {"group", text_or_null(f.column.group)},
                    {"digits", f.column.digits},
                    {"metric_order", positive_or_null(f.metric_order)},
                    {"headline", f.headline},
                    {"published", text_or_null(f.published)},
                    {"published_title", text_or_null(f.published_title)}});
  }
  return list;
}

const std::vector<TrialField>& trial_fields() {
  static const std::vector<TrialField> fields = [] {
    std::vector<TrialField> list{
        {"trial", &TrialResult::trial},       {"seed", &TrialResult::seed},  {"model_size", &TrialResult::model_size},
        {"ll", &Evaluation::log_likelihood}, {"rmse", &Evaluation::rmse},   {"mse", &Evaluation::mse},
        {"seconds", &TrialResult::seconds},
        {"bwt", &ContinualFigures::bwt},     {"bwt_rel", &ContinualFigures::bwt_rel},
        {"learning", &ContinualFigures::learning},
        {"nmse", &ContinualFigures::nmse},   {"nmse_max", &ContinualFigures::nmse_max},
    };
    // What the trial learned with, "auto" or set (auto_values.hpp).
    for (const AutoKey& key : auto_keys()) list.push_back({key.column, key.value});
    return list;
  }();
  return fields;
}

const std::vector<std::string>& trial_columns() {
  static const std::vector<std::string> columns = names_of(trial_fields());
  return columns;
}

std::vector<std::string> trial_cells(const TrialResult& trial) { return cells_of(trial, trial_fields()); }

json trial_to_json(const TrialResult& trial) { return object_of(trial, trial_fields()); }

}  // namespace wsmoe
