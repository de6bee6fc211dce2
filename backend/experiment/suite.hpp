#pragma once
/// The continual-learning suite (docs/continual.md): every task of suite_tasks() learned by every method
/// of suite_methods(). A task is data, days and test set only; a method row is the learning keys and the
/// profile they start from, the same for every task. Each (task, method) pair is a preset of table
/// "suite" (GET /api/presets), run by `wsmoe suite` with all its (task, method, trial) triples in one pool
/// (run_experiments), so the suite's results are bitwise identical for any thread count.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/presets.hpp"
#include "experiment/runner.hpp"

namespace wsmoe {

/// A task of the suite: the keys that choose the data and cut it into days.
struct SuiteTask {
  std::string name;   ///< "sine-10"
  std::string title;  ///< "sine, 10 contiguous days"
  nlohmann::json data;  ///< dataset, days, split, split_column
};

/// A method row of the suite: the keys that choose how to learn (a profile among them).
struct SuiteMethod {
  std::string name;   ///< "wake_sleep_thesis"
  std::string title;  ///< one line on what it is
  nlohmann::json keys;
  /// The row learns all the task's points as one day (iid, em_all): the task's days are not used.
  bool one_day = false;
};

const std::vector<SuiteTask>& suite_tasks();
const std::vector<SuiteMethod>& suite_methods();

/// The table name of the suite's presets.
inline constexpr char kSuiteTable[] = "suite";

/// The config of `method` on `task`: the task's data keys, then the method's keys (a one-day method drops
/// the task's days and split).
nlohmann::json suite_config(const SuiteTask& task, const SuiteMethod& method);
/// Lays `overlay`'s keys over a suite run's `config` (JSON merge patch, RFC 7386, so `{"online":
/// {"p_init": 520}}` changes one key of a section); the row keeps its `method` and `profile`, and a
/// one-day row stays one day.
void suite_overlay(nlohmann::json& config, const SuiteMethod& method, const nlohmann::json& overlay);


/// A (task, method) pair of the suite and its preset: table "suite", named "suite-<task>-<method>",
/// titled "<task title>: <method title>".
struct SuiteEntry {
  const SuiteTask* task;
  const SuiteMethod* method;
  Preset preset;
};
/// Every (task, method) pair, tasks in order and each task's methods in order.
const std::vector<SuiteEntry>& suite_entries();
/// The presets of suite_entries(), in their order.
const std::vector<Preset>& suite_presets();
/// GET /api/presets' "suite" of an entry's preset: {task, task_title, method, method_title}.
nlohmann::json suite_pair_json(const SuiteEntry& entry);

/// One run of the suite.
struct SuiteRun {
  std::string task;
  std::string method;
  RunResult result;
};

/// The suite.csv columns: task, method, trials, then summary.csv's other columns.
std::vector<std::string> suite_columns();
/// suite.csv: one row per run, in the runs' order.
std::string suite_csv(const std::vector<SuiteRun>& runs);
/// The printed table: a row per run (size, RMSE avg/best/std, bwt, bwt_rel, learning, seconds).
std::string format_suite_table(const std::vector<SuiteRun>& runs);

}  // namespace wsmoe
