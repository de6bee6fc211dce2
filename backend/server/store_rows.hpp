#pragma once
/// The columns the Store reads back, one table per record type (internal to store.cpp): each
/// column's name in the SELECT list and where its value goes, so that a query's column list and
/// its reads cannot drift apart. select_sql(kRunColumns, "FROM runs WHERE id = ?1") makes the query,
/// read_row(query, kRunColumns) the RunRecord of its current row.
#include <array>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "server/sqlite.hpp"
#include "server/store.hpp"

namespace wsmoe::server::store_rows {

using nlohmann::json;

/// One column a query reads: its name in the SELECT list and where its value goes in the record.
/// Each query's SELECT list and its reads come from one table of these, so they cannot drift apart.
template <class Record>
struct Column {
  using record_type = Record;
  const char* name;
  void (*read)(const Statement& row, int index, Record& record);
};

/// "SELECT a, b, c " + `rest`: the columns of `columns`, then e.g. "FROM runs WHERE id = ?1".
template <class Columns>
std::string select_sql(const Columns& columns, std::string_view rest) {
  std::string sql = "SELECT ";
  for (const auto& column : columns) sql += std::string(column.name) + ", ";
  sql.replace(sql.size() - 2, 2, " ");
  return sql.append(rest);
}

/// The record of the current row of a query made by select_sql(columns, …).
template <class Columns>
auto read_row(const Statement& row, const Columns& columns) {
  typename Columns::value_type::record_type record;
  int index = 0;
  for (const auto& column : columns) column.read(row, index++, record);
  return record;
}

/// An integer column that holds an int field.
inline int int_column(const Statement& row, int index) { return static_cast<int>(row.integer(index)); }

using RunColumn = Column<RunRecord>;
inline constexpr std::array kRunColumns{
    RunColumn{"id", [](const Statement& row, int i, RunRecord& run) { run.id = row.integer(i); }},
    RunColumn{"config", [](const Statement& row, int i, RunRecord& run) { run.config = json::parse(row.text(i)); }},
    RunColumn{"status",
              [](const Statement& row, int i, RunRecord& run) {
                run.status = enum_from_name<RunStatus>(row.text(i)).value_or(RunStatus::interrupted);
              }},
    RunColumn{"error", [](const Statement& row, int i, RunRecord& run) { run.error = row.text(i); }},
    RunColumn{"created", [](const Statement& row, int i, RunRecord& run) { run.created = row.text(i); }},
    RunColumn{"started", [](const Statement& row, int i, RunRecord& run) { run.started = row.text(i); }},
    RunColumn{"finished", [](const Statement& row, int i, RunRecord& run) { run.finished = row.text(i); }},
    RunColumn{"retry_of",
              [](const Statement& row, int i, RunRecord& run) {
                if (!row.is_null(i)) run.retry_of = row.integer(i);
              }},
    RunColumn{"progress", [](const Statement& row, int i, RunRecord& run) { run.progress = row.real(i); }},
    RunColumn{"results",
              [](const Statement& row, int i, RunRecord& run) {
                if (!row.is_null(i)) run.results = json::parse(row.text(i));
              }},
    RunColumn{"sweep_id",
              [](const Statement& row, int i, RunRecord& run) {
                if (!row.is_null(i)) run.sweep_id = row.integer(i);
              }},
    RunColumn{"cell", [](const Statement& row, int i, RunRecord& run) { run.cell = int_column(row, i); }},
    RunColumn{"sweep_row",
              [](const Statement& row, int i, RunRecord& run) {
                if (!row.is_null(i)) run.sweep_row = json::parse(row.text(i));
              }},
};

using SweepColumn = Column<SweepRecord>;
inline constexpr std::array kSweepColumns{
    SweepColumn{"id", [](const Statement& row, int i, SweepRecord& sweep) { sweep.id = row.integer(i); }},
    SweepColumn{"spec", [](const Statement& row, int i, SweepRecord& sweep) { sweep.spec = row.text(i); }},
    SweepColumn{"cell_values",
                [](const Statement& row, int i, SweepRecord& sweep) { sweep.values = json::parse(row.text(i)); }},
    SweepColumn{"created", [](const Statement& row, int i, SweepRecord& sweep) { sweep.created = row.text(i); }},
    SweepColumn{"cells", [](const Statement& row, int i, SweepRecord& sweep) { sweep.cells = int_column(row, i); }},
};

inline Phase parse_phase(const std::string& name) {
  if (const std::optional<Phase> phase = enum_from_name<Phase>(name)) return *phase;
  throw SqliteError("unknown phase '" + name + "' in the curves table");
}

/// A NULL real as NaN (finite_or_null stores NaN as NULL).
inline double real_or_nan(const Statement& row, int index) {
  return row.is_null(index) ? std::numeric_limits<double>::quiet_NaN() : row.real(index);
}

inline ValidationReason parse_reason(const std::string& name) {
  if (const std::optional<ValidationReason> reason = enum_from_name<ValidationReason>(name)) return *reason;
  throw SqliteError("unknown validation reason '" + name + "' in the curves table");
}

/// The validate row's check, made when its first column is read (the val_* columns are NULL together).
inline ValidationCheck& check_of(CurveRecord& point) {
  std::optional<ValidationCheck>& check = point.row.point.validation;
  if (!check) check.emplace();
  return *check;
}

/// A val_* real column: NaN for NULL on a validate row (finite_or_null), nothing on another row.
template <double ValidationCheck::*Field>
void read_check_real(const Statement& row, int index, CurveRecord& point) {
  if (!row.is_null(index)) check_of(point).*Field = row.real(index);
  else if (point.row.point.validation) check_of(point).*Field = std::numeric_limits<double>::quiet_NaN();
}

using CurveColumn = Column<CurveRecord>;
inline constexpr std::array kCurveColumns{
    CurveColumn{"seq", [](const Statement& row, int i, CurveRecord& point) { point.seq = row.integer(i); }},
    CurveColumn{"trial", [](const Statement& row, int i, CurveRecord& point) { point.row.trial = int_column(row, i); }},
    CurveColumn{"step", [](const Statement& row, int i, CurveRecord& point) { point.row.step = int_column(row, i); }},
    CurveColumn{"day", [](const Statement& row, int i, CurveRecord& point) { point.row.point.day = int_column(row, i); }},
    CurveColumn{"phase",
                [](const Statement& row, int i, CurveRecord& point) { point.row.point.phase = parse_phase(row.text(i)); }},
    CurveColumn{"iteration",
                [](const Statement& row, int i, CurveRecord& point) { point.row.point.iteration = int_column(row, i); }},
    CurveColumn{"model_size",
                [](const Statement& row, int i, CurveRecord& point) { point.row.point.model_size = int_column(row, i); }},
    CurveColumn{"ll", [](const Statement& row, int i, CurveRecord& point) { point.row.point.ll = real_or_nan(row, i); }},
    CurveColumn{"rmse",
                [](const Statement& row, int i, CurveRecord& point) { point.row.point.rmse = real_or_nan(row, i); }},
    CurveColumn{"accepted",
                [](const Statement& row, int i, CurveRecord& point) {
                  point.row.point.accepted = row.is_null(i) ? -1 : int_column(row, i);
                }},
    CurveColumn{"val_points",
                [](const Statement& row, int i, CurveRecord& point) {
                  if (!row.is_null(i)) check_of(point).points = row.integer(i);
                }},
    CurveColumn{"val_ll_before", read_check_real<&ValidationCheck::ll_before>},
    CurveColumn{"val_ll_after", read_check_real<&ValidationCheck::ll_after>},
    CurveColumn{"val_rmse_before", read_check_real<&ValidationCheck::rmse_before>},
    CurveColumn{"val_rmse_after", read_check_real<&ValidationCheck::rmse_after>},
    CurveColumn{"val_reason",
                [](const Statement& row, int i, CurveRecord& point) {
                  if (!row.is_null(i)) check_of(point).reason = parse_reason(row.text(i));
                }},
};

/// The datasets' columns, the CSV last: dataset(name, with_csv = false) reads all but it.
using DatasetColumn = Column<DatasetRecord>;
inline constexpr std::array kDatasetColumns{
    DatasetColumn{"name", [](const Statement& row, int i, DatasetRecord& dataset) { dataset.name = row.text(i); }},
    DatasetColumn{"outputs",
                  [](const Statement& row, int i, DatasetRecord& dataset) { dataset.outputs = int_column(row, i); }},
    DatasetColumn{"day_column",
                  [](const Statement& row, int i, DatasetRecord& dataset) { dataset.day_column = row.text(i); }},
    DatasetColumn{"rows", [](const Statement& row, int i, DatasetRecord& dataset) { dataset.rows = row.integer(i); }},
    DatasetColumn{"columns",
                  [](const Statement& row, int i, DatasetRecord& dataset) {
                    dataset.columns = json::parse(row.text(i)).get<std::vector<std::string>>();
                  }},
    DatasetColumn{"bytes", [](const Statement& row, int i, DatasetRecord& dataset) { dataset.bytes = row.integer(i); }},
    DatasetColumn{"created",
                  [](const Statement& row, int i, DatasetRecord& dataset) { dataset.created = row.text(i); }},
    DatasetColumn{"csv", [](const Statement& row, int i, DatasetRecord& dataset) { dataset.csv = row.text(i); }},
};

/// The dataset columns but the CSV, or all of them.
inline std::span<const DatasetColumn> dataset_columns(bool with_csv) {
  return std::span(kDatasetColumns).first(kDatasetColumns.size() - (with_csv ? 0 : 1));
}

}  // namespace wsmoe::server::store_rows
