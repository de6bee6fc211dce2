#include "experiment/suite.hpp"

#include <algorithm>
#include <cstdio>

#include "experiment/config.hpp"
#include "experiment/number_text.hpp"
#include "experiment/csv_writer.hpp"
#include "experiment/summary_fields.hpp"

namespace wsmoe {
namespace {

using nlohmann::json;

/// A task whose days are contiguous slabs along input `column`.
SuiteTask slabs(const std::string& dataset, int days, int column, const std::string& along) {
  return {dataset + "-" + std::to_string(days),
          dataset + ", " + std::to_string(days) + " contiguous days along " + along,
          {{"dataset", dataset}, {"days", days}, {"split", "contiguous"}, {"split_column", column}}};
}

/// A task whose days are its day column's values (a motion primitive each).
SuiteTask by_day_column(const std::string& dataset) {
  return {dataset, dataset + ", a day per motion primitive", {{"dataset", dataset}, {"split", "column"}}};
}

/// The keys of a method row on the `default` profile.
json default_profile(const std::string& method) {
  return {{"profile", to_string(Profile::default_)}, {"method", method}};
}

/// Table 6.4's wake-sleep keys (bounds on) on the `thesis` profile: the row as the thesis presets resolve.
json thesis_wake_sleep() {
  json keys = thesis_wake_sleep_keys(true);
  keys["profile"] = to_string(Profile::thesis);
  return keys;
}

/// The data keys a one-day method row does not use.
constexpr const char* kDayKeys[] = {"days", "split", "split_column"};

/// `scale` × value printed with `format`, or blank for an undefined figure.
std::string figure_or_blank(const std::optional<double>& value, const char* format = "%.4g", double scale = 1.0) {
  if (!value) return "";
  char text[32];
  std::snprintf(text, sizeof text, format, scale * *value);
  return text;
}

}  // namespace

const std::vector<SuiteTask>& suite_tasks() {
  static const std::vector<SuiteTask> tasks{
      slabs("sine", 4, 0, "x"),   slabs("sine", 10, 0, "x"), slabs("sine", 20, 0, "x"),
      slabs("cross", 4, 0, "x1"), by_day_column("arm2"),     by_day_column("arm3"),
      slabs("d8", 4, 0, "x1"),    slabs("nelson", 2, 0, "time"),
  };
  return tasks;
}

const std::vector<SuiteMethod>& suite_methods() {
  static const std::vector<SuiteMethod> methods{
      {"online", "online learning only, days in order (default profile)", default_profile("online")},
      {"wake_sleep", "wake-sleep (default profile)", default_profile("wake_sleep")},
      {"wake_sleep_thesis", "wake-sleep as the thesis' Table 6.4 presets resolve (thesis profile)",
       thesis_wake_sleep()},
      {"archiving", "wake-sleep keeping every day's data (Table 6.4's keys, thesis profile): a ceiling with storage",
       [] {
         json keys = thesis_wake_sleep();
         keys["archiving"] = true;
         return keys;
       }()},
      {"iid", "online learning over all days' points shuffled together as one day (no shift)",
       [] {
         json keys = default_profile("online");
         keys["order"] = "shuffled";
         return keys;
       }(),
       true},
      {"em_all", "plain EM over all days' points", default_profile("em"), true},
  };
  return methods;
}

json suite_config(const SuiteTask& task, const SuiteMethod& method) {
  json config = task.data;
  if (method.one_day)
    for (const char* key : kDayKeys) config.erase(key);
  for (const auto& [key, value] : method.keys.items()) config[key] = value;
  return config;
}

void suite_overlay(json& config, const SuiteMethod& method, const json& overlay) {
  config.merge_patch(overlay);
  for (const char* key : {"method", "profile"})
    if (method.keys.contains(key)) config[key] = method.keys.at(key);
  if (method.one_day)
    for (const char* key : kDayKeys) config.erase(key);
}

const std::vector<SuiteEntry>& suite_entries() {
  static const std::vector<SuiteEntry> entries = [] {
    std::vector<SuiteEntry> list;
    for (const SuiteTask& task : suite_tasks())
      for (const SuiteMethod& method : suite_methods())
        list.push_back({&task, &method,
                        {"suite-" + task.name + "-" + method.name, task.title + ": " + method.title, kSuiteTable,
                         suite_config(task, method), std::nullopt}});
    return list;
  }();
  return entries;
}

const std::vector<Preset>& suite_presets() {
  static const std::vector<Preset> presets = [] {
    std::vector<Preset> list;
    for (const SuiteEntry& entry : suite_entries()) list.push_back(entry.preset);
    return list;
  }();
  return presets;
}

json suite_pair_json(const SuiteEntry& entry) {
  return {{"task", entry.task->name},
          {"task_title", entry.task->title},
          {"method", entry.method->name},
          {"method_title", entry.method->title}};
}

std::vector<std::string> suite_columns() {
  std::vector<std::string> columns{"task", "method", "trials"};
  for (const std::string& column : summary_columns())
    if (std::find(columns.begin(), columns.end(), column) == columns.end()) columns.push_back(column);
  return columns;
}

std::string suite_csv(const std::vector<SuiteRun>& runs) {
  const std::vector<std::string> columns = suite_columns();
  CsvWriter csv(columns);
  const std::vector<std::string>& summary = summary_columns();
  for (const SuiteRun& run : runs) {
    const std::vector<std::string> cells = summary_cells(run.result.summary);
    csv.cell(run.task).cell(run.method).cell(run.result.summary.trials);
    for (std::size_t c = 3; c < columns.size(); ++c) {
      const auto at = std::find(summary.begin(), summary.end(), columns[c]) - summary.begin();
      csv.cell(cells[static_cast<std::size_t>(at)]);
    }
    csv.end_row();
  }
  return csv.text();
}

std::string format_suite_table(const std::vector<SuiteRun>& runs) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-10s %-18s %7s %9s %9s %9s %9s %9s %9s %8s\n", "task", "method", "size",
                "RMSE avg", "best", "std", "bwt", "bwt rel", "learning", "seconds");
  out += line;
  for (const SuiteRun& run : runs) {
    const Summary& s = run.result.summary;
    std::snprintf(line, sizeof line, "%-10s %-18s %7.1f %9.4g %9.4g %9.4g %9s %9s %9s %8.2f\n", run.task.c_str(),
                  run.method.c_str(), s.model_size_avg, s.rmse_avg, s.rmse_best, s.rmse_std,
                  figure_or_blank(s.bwt_avg).c_str(), figure_or_blank(s.bwt_rel_avg, "%+.1f%%", 100.0).c_str(),
                  figure_or_blank(s.learning_avg).c_str(), s.seconds);
    out += line;
  }
  return out;
}

}  // namespace wsmoe
