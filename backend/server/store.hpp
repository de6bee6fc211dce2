#pragma once
/// The server's persistent state in SQLite (WAL), `data_dir/wsmoe.sqlite`:
///   runs      id, resolved config, status, error, created/started/finished, results (summary,
///             per-trial figures), the retried run
///   curves    the curve points of each run, in arrival order (seq from 1)
///   models    each finished trial's final model (model.json schema)
///   run_files the exact text of every output file of a finished run (run_file(run, name))
///   datasets  uploaded CSVs with their number of outputs and day column
///   sweeps    a sweep's spec (the POST body as given) and each cell's varied values; its cells are
///             runs with the sweep's id, their cell number and, once finished or failed, their
///             sweep.csv row (schema version 2; a version-1 store is migrated on opening)
/// Thread-safe: one connection, every call under a mutex, each write one transaction.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/runner.hpp"

namespace wsmoe::server {

class Database;

enum class RunStatus { queued, running, finished, failed, cancelled, interrupted };
inline constexpr EnumName<RunStatus> kRunStatusNames[] = {
    {RunStatus::queued, "queued"},       {RunStatus::running, "running"},     {RunStatus::finished, "finished"},
    {RunStatus::failed, "failed"},       {RunStatus::cancelled, "cancelled"}, {RunStatus::interrupted, "interrupted"}};
constexpr std::span<const EnumName<RunStatus>> enum_names(RunStatus) { return kRunStatusNames; }
/// finished, failed, cancelled or interrupted: the run will not change any more.
bool is_terminal(RunStatus status);

/// The current time as ISO 8601 UTC with milliseconds: "2024-05-01T12:00:00.123Z".
std::string utc_timestamp();

struct RunRecord {
  std::int64_t id = 0;
  nlohmann::json config;  ///< the resolved config (config_to_json)
  RunStatus status = RunStatus::queued;
  std::string error;      ///< failed: why
  std::string created, started, finished;  ///< empty until it happens
  std::optional<std::int64_t> retry_of;
  double progress = 0.0;  ///< fraction of trials × days done when it ended
  nlohmann::json results; ///< finished: {"summary", "best_trial", "trials"}; else null
  std::optional<std::int64_t> sweep_id;  ///< a sweep's cell: the sweep
  int cell = 0;                          ///< a sweep's cell: its number (1, 2, …)
  nlohmann::json sweep_row;              ///< a cell that finished or failed: sweep_row_to_json; else null
};

/// A sweep: its cells are runs (Store::sweep_cells).
struct SweepRecord {
  std::int64_t id = 0;
  std::string spec;       ///< the POST body as given (key order matters: the grid's order)
  nlohmann::json values;  ///< per cell, in cell order: the varied values in the spec's key order
  std::string created;
  int cells = 0;
};

/// A sweep's status from its cells' (in any order): queued until a cell starts, running while any
/// cell is queued or running, then interrupted when a cell was, else cancelled when a cell was, else
/// finished (a failed cell is a `failed` row of sweep.csv, the sweep still finished).
RunStatus sweep_status(const std::vector<RunRecord>& cells);

/// One curve point with its per-run arrival number.
struct CurveRecord {
  std::int64_t seq = 0;
  CurveRow row;
};

/// A finished run's outputs, written in one transaction.
struct RunOutputs {
  nlohmann::json results;
  nlohmann::json sweep_row;  ///< a sweep's cell: its sweep.csv row; else null
  std::map<std::string, std::string> files;  ///< name → exact contents
  std::vector<std::pair<int, std::string>> models;  ///< trial → model.json text
};

struct DatasetRecord {
  std::string name;
  int outputs = 1;
  std::string day_column;  ///< the column that labels each row's day ("" none); a run's dataset.day_column wins
  std::int64_t rows = 0;
  std::vector<std::string> columns;
  std::int64_t bytes = 0;
  std::string created;
  std::string csv;  ///< filled only by dataset(name, with_csv = true)
};

class Store {
 public:
  /// Opens or creates `data_dir/wsmoe.sqlite` (creating the folder).
  explicit Store(const std::string& data_dir);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  /// Marks runs left queued or running by a previous process as interrupted; returns how many.
  int interrupt_unfinished();

  // ---- runs ----
  std::int64_t create_run(const nlohmann::json& config, std::optional<std::int64_t> retry_of);
  void mark_running(std::int64_t id);
  void finish_run(std::int64_t id, const RunOutputs& outputs);
  /// Ends a run that did not finish: failed (a failed cell with its sweep.csv row), cancelled or interrupted.
  void end_run(std::int64_t id, RunStatus status, const std::string& error, double progress,
               const nlohmann::json& sweep_row = nullptr);
  [[nodiscard]] std::optional<RunRecord> run(std::int64_t id) const;
  /// Newest first. `sweep`: nothing for every run, 0 for the runs outside any sweep, S for sweep S's cells.
  [[nodiscard]] std::vector<RunRecord> runs(int limit, std::int64_t offset, std::optional<RunStatus> status,
                                            std::optional<std::int64_t> sweep = std::nullopt) const;
  [[nodiscard]] std::int64_t count_runs(std::optional<RunStatus> status,
                                        std::optional<std::int64_t> sweep = std::nullopt) const;
  /// Deletes a run and everything it owns; false when there was none.
  bool delete_run(std::int64_t id);

  // ---- sweeps ----
  /// Stores a sweep and its cells as queued runs (cell i + 1 with configs[i]) in one transaction;
  /// returns the sweep's id and the cells' run ids in cell order.
  std::pair<std::int64_t, std::vector<std::int64_t>> create_sweep(const std::string& spec, const nlohmann::json& values,
                                                                   const std::vector<nlohmann::json>& configs);
  [[nodiscard]] std::optional<SweepRecord> sweep(std::int64_t id) const;
  /// Newest first.
  [[nodiscard]] std::vector<SweepRecord> sweeps(int limit, std::int64_t offset) const;
  [[nodiscard]] std::int64_t count_sweeps() const;
  /// The sweep's cells, in cell order.
  [[nodiscard]] std::vector<RunRecord> sweep_cells(std::int64_t id) const;
  /// Deletes a sweep with its cells and everything they own; false when there was none.
  bool delete_sweep(std::int64_t id);

  // ---- curves, models, files ----
  /// Appends points (one transaction per batch).
  void add_curves(std::int64_t id, const std::vector<CurveRecord>& points);
  /// Points with seq > after, in seq order, at most `limit`.
  [[nodiscard]] std::vector<CurveRecord> curves(std::int64_t id, std::int64_t after, std::int64_t limit) const;
  [[nodiscard]] std::optional<std::string> run_file(std::int64_t id, const std::string& name) const;
  [[nodiscard]] std::optional<std::string> model(std::int64_t id, int trial) const;
  [[nodiscard]] std::vector<std::pair<int, std::string>> models(std::int64_t id) const;

  // ---- datasets ----
  /// Adds an upload; false when the name is taken.
  bool add_dataset(const DatasetRecord& dataset);
  [[nodiscard]] std::vector<DatasetRecord> datasets() const;
  [[nodiscard]] std::optional<DatasetRecord> dataset(const std::string& name, bool with_csv) const;
  [[nodiscard]] std::optional<std::string> dataset_csv(const std::string& name) const;
  bool delete_dataset(const std::string& name);

 private:
  mutable std::mutex mutex_;
  std::unique_ptr<Database> db_;
};

}  // namespace wsmoe::server
