#pragma once
/// The fields of a run's summary and of a trial's row, each written once. Every file and answer that lists
/// them is built from these tables: summary.csv and sweep.csv's summary columns, the API's "summary" (runs,
/// sweep cells, stored sweep rows) and GET /api/summary/fields (which the dashboard builds its summary table
/// and metric menus from); trials.csv and the API's "trials". A table's order is the column order of the
/// files; a new field is appended as one more entry, and existing columns never move.
/// A field's format follows from its member's type: text as it is, integers in decimal, booleans 1/0 in CSV
/// and true/false in JSON, doubles as format_number in CSV and number_to_json in JSON (number_text.hpp:
/// "nan", "inf", "-inf" for the ones that are not finite). An optional double is a figure that can be
/// undefined (bwt of a one-day run): an empty CSV cell and JSON null then, and a document written before
/// the field existed reads as undefined.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/runner.hpp"

namespace wsmoe {

/// Which way a figure is better, for ranking; `none` for the fields that describe the configuration.
enum class Better { none, lower, higher };
const char* to_string(Better better);  ///< "none", "lower", "higher"

/// Where a summary field's value lives; its type is the member's.
using SummaryMember = std::variant<std::string Summary::*, int Summary::*, bool Summary::*, double Summary::*,
                                   std::optional<double> Summary::*>;

/// A column of the dashboard's summary table.
struct TableColumn {
  int position = 0;            ///< from 1, left to right; 0: the table does not show the field
  std::string_view heading{};  ///< "avg"
  std::string_view group{};    ///< the heading over a group of columns ("RMSE"); "" for a column of its own
  int digits = 4;              ///< significant digits shown
};

struct SummaryField {
  std::string_view name{};  ///< the CSV column and JSON key
  SummaryMember member{};
  /// Which way is better. The fields that have one are the metrics: each a double, each a choice of a
  /// sweep's `rank` and of the dashboard's metric menus.
  Better better = Better::none;
  std::string_view label{};  ///< a short name: metric menus, chart axes, captions ("RMSE, mean over trials")
  std::string_view title{};  ///< one line on what it is (the dashboard's tooltips)
  TableColumn column{};
  int metric_order = 0;   ///< a metric's place in the metric menus and in `wsmoe sweep`'s table, from 1
  bool headline = false;  ///< one of the figures `wsmoe sweep` prints for its best cells
  std::string_view published{};        ///< the thesis' figure (a preset's "published" key) shown beneath it
  std::string_view published_title{};  ///< the tooltip of that figure's cell ("" for none)
};

/// Every summary field, in summary.csv's column order.
const std::vector<SummaryField>& summary_fields();
/// The field named `name`; nullptr when there is none.
const SummaryField* find_summary_field(std::string_view name);
/// The metrics (the fields with a `better`) in metric_order.
std::vector<const SummaryField*> metric_fields();
/// A metric's value, NaN when undefined (std::bad_variant_access for a field that is not a number).
double summary_number(const Summary& summary, const SummaryField& field);

/// The summary.csv columns, and one summary's cells as summary.csv writes them (sweep.csv reuses both).
const std::vector<std::string>& summary_columns();
std::vector<std::string> summary_cells(const Summary& summary);
/// {column: value} for every field, numbers as number_to_json writes them (non-finite ones as strings).
nlohmann::json summary_to_json(const Summary& summary);
/// summary_to_json's document back, exactly; throws nlohmann::json::exception or std::invalid_argument for another.
Summary summary_from_json(const nlohmann::json& document);
/// GET /api/summary/fields: [{name, type, better, label, title, column, heading, group, digits,
/// metric_order, headline, published, published_title}] in column order (docs/api.md).
nlohmann::json summary_fields_json();

/// Where a trial field's value lives: a member of the trial or of its test-set evaluation.
using TrialMember = std::variant<int TrialResult::*, std::uint64_t TrialResult::*, double TrialResult::*,
                                 double Evaluation::*, std::optional<double> ContinualFigures::*,
                                 double OnlineOptions::*>;

struct TrialField {
  std::string_view name;  ///< the trials.csv column and JSON key
  TrialMember member;
};

/// Every trial field, in trials.csv's column order.
const std::vector<TrialField>& trial_fields();
const std::vector<std::string>& trial_columns();
std::vector<std::string> trial_cells(const TrialResult& trial);
/// A row of the API's "trials": {column: value}, numbers as number_to_json writes them.
nlohmann::json trial_to_json(const TrialResult& trial);

}  // namespace wsmoe
