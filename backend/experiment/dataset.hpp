#pragma once
/// Datasets (docs/design.md §6): the built-in tasks of tasks.hpp (sine, NIST Nelson), and any CSV with a
/// header row and numeric columns, the last `outputs` columns being targets.
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "experiment/config.hpp"
#include "experiment/field_error.hpp"
#include "experiment/tasks.hpp"

namespace wsmoe {

/// A CSV that cannot be read: names the file (or upload), line and column (1-based; 0 = not applicable).
/// `column` counts fields, not characters. what() reads "source:line:column: message"
/// ("source:line: message" without a column, "source: message" without a line). Its `field` is what
/// the caller calls the CSV ("body" for an upload, "dataset" for a config's data, "outputs" for a
/// number of outputs that does not fit it; "" when nobody named it).
class CsvError : public FieldError {
 public:
  CsvError(std::string source, int line, int column, const std::string& message, std::string field = "");
  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] int column() const { return column_; }
  /// The message without the "source:line:column: " prefix.
  [[nodiscard]] const std::string& message() const { return message_; }

 private:
  std::string source_;
  std::string message_;
  int line_;
  int column_;
};

struct CsvLimits {
  std::size_t max_bytes = 64u << 20;
  std::size_t max_rows = 2'000'000;
  std::size_t max_columns = 1000;
  std::size_t max_line_length = 1u << 20;
};

/// A parsed numeric table.
struct Table {
  std::vector<std::string> columns;
  Matrix values;  ///< rows × columns
};

/// Parses CSV text (header row; numeric cells; BOM, CRLF and quoted fields accepted).
/// `source` names it in errors (a path or "upload 'name'").
///
/// Rules: comma separated; one record per line (LF or CRLF; a quoted field
/// cannot span lines); a UTF-8 byte order mark is skipped; spaces and tabs
/// around a field are trimmed; a field in double quotes may contain commas and
/// "" for a quote. The header names must be distinct and non-empty, with at
/// least 2 columns; every data row has as many fields as the header; a cell is
/// a finite decimal number in the whole of its text ("1.5", "-2e3", "+7";
/// not "nan", "inf", hex or a value beyond the range of a double; an underflow
/// such as "1e-400" gives 0 as strtod does). Blank
/// lines at the end are ignored, blank lines elsewhere are an error. At least
/// one data row is required. Errors are CsvErrors on `field`.
Table parse_csv(const std::string& text, const std::string& source, const CsvLimits& limits = {},
                const std::string& field = "");
/// Reads and parses a file.
Table read_csv_file(const std::string& path, const CsvLimits& limits = {}, const std::string& field = "");
/// Splits a table into inputs and the last `outputs` columns as targets.
/// Throws CsvError (line 0) on `field`, the one that gave `outputs`, unless 1 ≤ outputs < number of columns.
Data table_to_data(const Table& table, int outputs, const std::string& source, const std::string& field = "outputs");

/// The rows `rows` of `data`, in that order.
Data select_rows(const Data& data, const std::vector<int>& rows);

/// The data of one trial: training points, test points, the column names.
struct TrialData {
  std::string name;
  Data train;
  Data test;
  std::vector<std::string> input_names;
  std::vector<std::string> output_names;
};

/// A generated built-in task's data for one trial (tasks.hpp): its `train_rows` points from `seed`,
/// tested on its test set (on the training points when it has none).
TrialData generated_task_data(const BuiltinTask& task, std::uint64_t seed);

/// Looks up uploaded datasets by name (the server's store); returns the CSV text, or nothing.
using DatasetLookup = std::function<std::optional<std::string>(const std::string& name)>;

/// Where the built-in CSVs live (datasets/ of the source tree or the install); used for "nelson".
std::string builtin_dataset_dir();

/// Resolves a DatasetSpec to the data of one trial (the seed matters for sine and test_fraction).
/// Throws ConfigError for an unknown name, CsvError on field "dataset" for a bad file.
TrialData load_trial_data(const DatasetSpec& spec, std::uint64_t seed, const DatasetLookup& lookup);

}  // namespace wsmoe
