#include "server/store.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>

#include "server/sqlite.hpp"
#include "server/store_rows.hpp"

namespace wsmoe::server {
namespace {

using nlohmann::json;
using store_rows::dataset_columns;
using store_rows::kCurveColumns;
using store_rows::kRunColumns;
using store_rows::kSweepColumns;
using store_rows::read_row;
using store_rows::select_sql;


constexpr int kSchemaVersion = 4;

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS runs (
  id       INTEGER PRIMARY KEY AUTOINCREMENT,
  config   TEXT NOT NULL,
  status   TEXT NOT NULL,
  error    TEXT NOT NULL DEFAULT '',
  created  TEXT NOT NULL,
  started  TEXT NOT NULL DEFAULT '',
  finished TEXT NOT NULL DEFAULT '',
  retry_of INTEGER,
  progress REAL NOT NULL DEFAULT 0,
  results  TEXT
);
CREATE INDEX IF NOT EXISTS runs_by_status ON runs (status, id);
CREATE TABLE IF NOT EXISTS curves (
  run_id     INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  seq        INTEGER NOT NULL,
  trial      INTEGER NOT NULL,
  step       INTEGER NOT NULL,
  day        INTEGER NOT NULL,
  phase      TEXT NOT NULL,
  iteration  INTEGER NOT NULL,
  model_size INTEGER NOT NULL,
  ll         REAL,
  rmse       REAL,
  accepted   INTEGER,
  PRIMARY KEY (run_id, seq)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS models (
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  trial  INTEGER NOT NULL,
  model  TEXT NOT NULL,
  PRIMARY KEY (run_id, trial)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS run_files (
  run_id  INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  name    TEXT NOT NULL,
  content BLOB NOT NULL,
  PRIMARY KEY (run_id, name)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS datasets (
  name    TEXT PRIMARY KEY,
  outputs INTEGER NOT NULL,
  rows    INTEGER NOT NULL,
  columns TEXT NOT NULL,
  bytes   INTEGER NOT NULL,
  created TEXT NOT NULL,
  csv     TEXT NOT NULL
);
)sql";

/// Version 1 → 2: sweeps, and the runs that are their cells.
constexpr const char* kSweepsMigration = R"sql(
CREATE TABLE sweeps (
  id          INTEGER PRIMARY KEY AUTOINCREMENT,
  spec        TEXT NOT NULL,
  cell_values TEXT NOT NULL,
  cells       INTEGER NOT NULL,
  created     TEXT NOT NULL
);
ALTER TABLE runs ADD COLUMN sweep_id INTEGER REFERENCES sweeps (id) ON DELETE CASCADE;
ALTER TABLE runs ADD COLUMN cell INTEGER NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN sweep_row TEXT;
CREATE INDEX runs_by_sweep ON runs (sweep_id, cell);
)sql";

/// Version 2 → 3: an upload's day column.
constexpr const char* kDayColumnMigration = R"sql(
ALTER TABLE datasets ADD COLUMN day_column TEXT NOT NULL DEFAULT '';
)sql";

/// Version 3 → 4: what a validate row's rule compared (core/validation.hpp ValidationCheck, LL as totals);
/// NULL on the other rows and on every row of the runs stored before.
constexpr const char* kValidationMigration = R"sql(
ALTER TABLE curves ADD COLUMN val_points INTEGER;
ALTER TABLE curves ADD COLUMN val_ll_before REAL;
ALTER TABLE curves ADD COLUMN val_ll_after REAL;
ALTER TABLE curves ADD COLUMN val_rmse_before REAL;
ALTER TABLE curves ADD COLUMN val_rmse_after REAL;
ALTER TABLE curves ADD COLUMN val_reason TEXT;
)sql";

/// NULL for a null document, its text otherwise.
std::optional<std::string> json_or_null(const json& document) {
  if (document.is_null()) return std::nullopt;
  return document.dump();
}

/// NULL for NaN (SQLite stores NaN as NULL anyway); read back as NaN.
std::optional<double> finite_or_null(double value) {
  if (value != value) return std::nullopt;
  return value;
}

}  // namespace

bool is_terminal(RunStatus status) { return status != RunStatus::queued && status != RunStatus::running; }

RunStatus sweep_status(const std::vector<RunRecord>& cells) {
  const auto any = [&cells](RunStatus status) {
    return std::any_of(cells.begin(), cells.end(), [status](const RunRecord& cell) { return cell.status == status; });
  };
  const bool all_queued =
      std::all_of(cells.begin(), cells.end(), [](const RunRecord& cell) { return cell.status == RunStatus::queued; });
  if (all_queued) return RunStatus::queued;
  if (any(RunStatus::queued) || any(RunStatus::running)) return RunStatus::running;
  if (any(RunStatus::interrupted)) return RunStatus::interrupted;
  if (any(RunStatus::cancelled)) return RunStatus::cancelled;
  return RunStatus::finished;
}

std::string utc_timestamp() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto millis =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900, utc.tm_mon + 1,
                utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec, static_cast<int>(millis));
  return buffer;
}

Store::Store(const std::string& data_dir) {
  std::filesystem::create_directories(data_dir);
  db_ = std::make_unique<Database>((std::filesystem::path(data_dir) / "wsmoe.sqlite").string());
  Database::Transaction transaction(*db_);
  db_->exec(kSchema);
  Statement version = db_->prepare("PRAGMA user_version");
  version.step();
  const std::int64_t found = version.integer(0);
  if (found > kSchemaVersion)
    throw SqliteError("the store was written by a newer wsmoe (schema " + std::to_string(found) + ")");
  if (found < 2) db_->exec(kSweepsMigration);
  if (found < 3) db_->exec(kDayColumnMigration);
  if (found < 4) db_->exec(kValidationMigration);
  db_->exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  transaction.commit();
}

Store::~Store() = default;

int Store::interrupt_unfinished() {
  const std::lock_guard lock(mutex_);
  db_->prepare("UPDATE runs SET status = 'interrupted', finished = ?1 WHERE status IN ('queued', 'running')")
      .bind(1, utc_timestamp())
      .run();
  return db_->changes();
}

std::int64_t Store::create_run(const json& config, std::optional<std::int64_t> retry_of) {
  const std::lock_guard lock(mutex_);
  db_->prepare("INSERT INTO runs (config, status, created, retry_of) VALUES (?1, 'queued', ?2, ?3)")
      .bind(1, config.dump())
      .bind(2, utc_timestamp())
      .bind(3, retry_of)
      .run();
  return db_->last_insert_id();
}

void Store::mark_running(std::int64_t id) {
  const std::lock_guard lock(mutex_);
  db_->prepare("UPDATE runs SET status = 'running', started = ?2 WHERE id = ?1").bind(1, id).bind(2, utc_timestamp()).run();
}

void Store::finish_run(std::int64_t id, const RunOutputs& outputs) {
  const std::lock_guard lock(mutex_);
  Database::Transaction transaction(*db_);
  Statement file = db_->prepare("INSERT OR REPLACE INTO run_files (run_id, name, content) VALUES (?1, ?2, ?3)");
  for (const auto& [name, content] : outputs.files) {
    file.bind(1, id).bind(2, name).bind_blob(3, content).run();
    file.reset();
  }
  Statement model = db_->prepare("INSERT OR REPLACE INTO models (run_id, trial, model) VALUES (?1, ?2, ?3)");
  for (const auto& [trial, text] : outputs.models) {
    model.bind(1, id).bind(2, trial).bind(3, text).run();
    model.reset();
  }
  db_->prepare(
         "UPDATE runs SET status = 'finished', error = '', finished = ?2, progress = 1, results = ?3, sweep_row = ?4 "
         "WHERE id = ?1")
      .bind(1, id)
      .bind(2, utc_timestamp())
      .bind(3, outputs.results.dump())
      .bind(4, json_or_null(outputs.sweep_row))
      .run();
  transaction.commit();
}

void Store::end_run(std::int64_t id, RunStatus status, const std::string& error, double progress,
                    const json& sweep_row) {
  const std::lock_guard lock(mutex_);
  db_->prepare("UPDATE runs SET status = ?2, error = ?3, finished = ?4, progress = ?5, sweep_row = ?6 WHERE id = ?1")
      .bind(1, id)
      .bind(2, to_string(status))
      .bind(3, error)
      .bind(4, utc_timestamp())
      .bind(5, progress)
      .bind(6, json_or_null(sweep_row))
      .run();
}

std::optional<RunRecord> Store::run(std::int64_t id) const {
  const std::lock_guard lock(mutex_);
  Statement query = db_->prepare(select_sql(kRunColumns, "FROM runs WHERE id = ?1"));
  query.bind(1, id);
  if (!query.step()) return std::nullopt;
  return read_row(query, kRunColumns);
}

namespace {

/// The WHERE clause of a run listing: ?1 the status or NULL, ?2 the sweep filter of Store::runs or NULL.
constexpr const char* kRunFilter =
    " WHERE (?1 IS NULL OR status = ?1) AND (?2 IS NULL OR (?2 = 0 AND sweep_id IS NULL) OR sweep_id = ?2)";

void bind_run_filter(Statement& query, std::optional<RunStatus> status, std::optional<std::int64_t> sweep) {
  if (status) query.bind(1, to_string(*status));
  query.bind(2, sweep);
}

}  // namespace

std::vector<RunRecord> Store::runs(int limit, std::int64_t offset, std::optional<RunStatus> status,
                                   std::optional<std::int64_t> sweep) const {
  const std::lock_guard lock(mutex_);
  Statement query =
      db_->prepare(select_sql(kRunColumns, std::string("FROM runs") + kRunFilter + " ORDER BY id DESC LIMIT ?3 OFFSET ?4"));
  bind_run_filter(query, status, sweep);
  query.bind(3, limit).bind(4, offset);
  std::vector<RunRecord> result;
  while (query.step()) result.push_back(read_row(query, kRunColumns));
  return result;
}

std::int64_t Store::count_runs(std::optional<RunStatus> status, std::optional<std::int64_t> sweep) const {
  const std::lock_guard lock(mutex_);
  Statement query = db_->prepare(std::string("SELECT COUNT(*) FROM runs") + kRunFilter);
  bind_run_filter(query, status, sweep);
  query.step();
  return query.integer(0);
}

bool Store::delete_run(std::int64_t id) {
  const std::lock_guard lock(mutex_);
  db_->prepare("DELETE FROM runs WHERE id = ?1").bind(1, id).run();
  return db_->changes() > 0;
}

std::pair<std::int64_t, std::vector<std::int64_t>> Store::create_sweep(const std::string& spec, const json& values,
                                                                        const std::vector<json>& configs) {
  const std::lock_guard lock(mutex_);
  Database::Transaction transaction(*db_);
  const std::string now = utc_timestamp();
  db_->prepare("INSERT INTO sweeps (spec, cell_values, cells, created) VALUES (?1, ?2, ?3, ?4)")
      .bind(1, spec)
      .bind(2, values.dump())
      .bind(3, static_cast<std::int64_t>(configs.size()))
      .bind(4, now)
      .run();
  const std::int64_t sweep = db_->last_insert_id();
  Statement insert =
      db_->prepare("INSERT INTO runs (config, status, created, sweep_id, cell) VALUES (?1, 'queued', ?2, ?3, ?4)");
  std::vector<std::int64_t> runs;
  for (std::size_t i = 0; i < configs.size(); ++i) {
    insert.bind(1, configs[i].dump()).bind(2, now).bind(3, sweep).bind(4, static_cast<std::int64_t>(i + 1)).run();
    insert.reset();
    runs.push_back(db_->last_insert_id());
  }
  transaction.commit();
  return {sweep, std::move(runs)};
}

std::optional<SweepRecord> Store::sweep(std::int64_t id) const {
  const std::lock_guard lock(mutex_);
  Statement query = db_->prepare(select_sql(kSweepColumns, "FROM sweeps WHERE id = ?1"));
  query.bind(1, id);
  if (!query.step()) return std::nullopt;
  return read_row(query, kSweepColumns);
}

std::vector<SweepRecord> Store::sweeps(int limit, std::int64_t offset) const {
  const std::lock_guard lock(mutex_);
  Statement query =
      db_->prepare(select_sql(kSweepColumns, "FROM sweeps ORDER BY id DESC LIMIT ?1 OFFSET ?2"));
  query.bind(1, limit).bind(2, offset);
  std::vector<SweepRecord> result;
  while (query.step()) result.push_back(read_row(query, kSweepColumns));
  return result;
}

std::int64_t Store::count_sweeps() const {
  const std::lock_guard lock(mutex_);
  Statement query = db_->prepare("SELECT COUNT(*) FROM sweeps");
  query.step();
  return query.integer(0);
}

std::vector<RunRecord> Store::sweep_cells(std::int64_t id) const {
  const std::lock_guard lock(mutex_);
  Statement query = db_->prepare(select_sql(kRunColumns, "FROM runs WHERE sweep_id = ?1 ORDER BY cell"));
  query.bind(1, id);
  std::vector<RunRecord> result;
  while (query.step()) result.push_back(read_row(query, kRunColumns));
  return result;
}

bool Store::delete_sweep(std::int64_t id) {
  const std::lock_guard lock(mutex_);
  db_->prepare("DELETE FROM sweeps WHERE id = ?1").bind(1, id).run();
  return db_->changes() > 0;
}

void Store::add_curves(std::int64_t id, const std::vector<CurveRecord>& points) {
  if (points.empty()) return;
  const std::lock_guard lock(mutex_);
  Database::Transaction transaction(*db_);
  Statement insert = db_->prepare(
      "INSERT OR IGNORE INTO curves (run_id, seq, trial, step, day, phase, iteration, model_size, ll, rmse, accepted, "
      "val_points, val_ll_before, val_ll_after, val_rmse_before, val_rmse_after, val_reason) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17)");
  for (const CurveRecord& point : points) {
    const CurvePoint& p = point.row.point;
    insert.bind(1, id).bind(2, point.seq).bind(3, point.row.trial).bind(4, point.row.step).bind(5, p.day);
    insert.bind(6, to_string(p.phase)).bind(7, p.iteration).bind(8, p.model_size);
    insert.bind(9, finite_or_null(p.ll)).bind(10, finite_or_null(p.rmse));
    if (p.accepted < 0) insert.bind_null(11);
    else insert.bind(11, p.accepted);
    if (const std::optional<ValidationCheck>& check = p.validation) {
      insert.bind(12, static_cast<std::int64_t>(check->points));
      insert.bind(13, finite_or_null(check->ll_before)).bind(14, finite_or_null(check->ll_after));
      insert.bind(15, finite_or_null(check->rmse_before)).bind(16, finite_or_null(check->rmse_after));
      insert.bind(17, std::string(to_string(check->reason)));
    } else {
      for (int column = 12; column <= 17; ++column) insert.bind_null(column);
    }
    insert.run();
    insert.reset();
  }
  transaction.commit();
}

std::vector<CurveRecord> Store::curves(std::int64_t id, std::int64_t after, std::int64_t limit) const {
  const std::lock_guard lock(mutex_);
  Statement query =
      db_->prepare(select_sql(kCurveColumns, "FROM curves WHERE run_id = ?1 AND seq > ?2 ORDER BY seq LIMIT ?3"));
  query.bind(1, id).bind(2, after).bind(3, limit);
  std::vector<CurveRecord> result;
  while (query.step()) result.push_back(read_row(query, kCurveColumns));
  return result;
}

std::optional<std::string> Store::run_file(std::int64_t id, const std::string& name) const {
  const std::lock_guard lock(mutex_);
  Statement query = db_->prepare("SELECT content FROM run_files WHERE run_id = ?1 AND name = ?2");
  query.bind(1, id).bind(2, name);
  if (!query.step()) return std::nullopt;
  return query.text(0);
}

std::optional<std::string> Store::model(std::int64_t id, int trial) const {
  const std::lock_guard lock(mutex_);
  Statement query = db_->prepare("SELECT model FROM models WHERE run_id = ?1 AND trial = ?2");
  query.bind(1, id).bind(2, trial);
  if (!query.step()) return std::nullopt;
  return query.text(0);
}

std::vector<std::pair<int, std::string>> Store::models(std::int64_t id) const {
  const std::lock_guard lock(mutex_);
  Statement query = db_->prepare("SELECT trial, model FROM models WHERE run_id = ?1 ORDER BY trial");
  query.bind(1, id);
  std::vector<std::pair<int, std::string>> result;
  while (query.step()) result.emplace_back(static_cast<int>(query.integer(0)), query.text(1));
  return result;
}

bool Store::add_dataset(const DatasetRecord& dataset) {
  const std::lock_guard lock(mutex_);
  db_->prepare(
         "INSERT OR IGNORE INTO datasets (name, outputs, rows, columns, bytes, created, csv, day_column) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)")
      .bind(1, dataset.name)
      .bind(2, dataset.outputs)
      .bind(3, dataset.rows)
      .bind(4, json(dataset.columns).dump())
      .bind(5, static_cast<std::int64_t>(dataset.csv.size()))
      .bind(6, utc_timestamp())
      .bind(7, dataset.csv)
      .bind(8, dataset.day_column)
      .run();
  return db_->changes() > 0;
}


std::vector<DatasetRecord> Store::datasets() const {
  const std::lock_guard lock(mutex_);
  Statement query = db_->prepare(select_sql(dataset_columns(false), "FROM datasets ORDER BY name"));
  std::vector<DatasetRecord> result;
  while (query.step()) result.push_back(read_row(query, dataset_columns(false)));
  return result;
}

std::optional<DatasetRecord> Store::dataset(const std::string& name, bool with_csv) const {
  const std::lock_guard lock(mutex_);
  Statement query = db_->prepare(select_sql(dataset_columns(with_csv), "FROM datasets WHERE name = ?1"));
  query.bind(1, name);
  if (!query.step()) return std::nullopt;
  return read_row(query, dataset_columns(with_csv));
}

std::optional<std::string> Store::dataset_csv(const std::string& name) const {
  const std::lock_guard lock(mutex_);
  Statement query = db_->prepare("SELECT csv FROM datasets WHERE name = ?1");
  query.bind(1, name);
  if (!query.step()) return std::nullopt;
  return query.text(0);
}

bool Store::delete_dataset(const std::string& name) {
  const std::lock_guard lock(mutex_);
  db_->prepare("DELETE FROM datasets WHERE name = ?1").bind(1, name).run();
  return db_->changes() > 0;
}

}  // namespace wsmoe::server
