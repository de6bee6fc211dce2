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
/// number of outputs that does not fit it, "dataset.day_column" for its day column; "" when nobody
/// named it).
class CsvError : public FieldError {
 public:
  CsvError(std::string source, int line, int column, const std::string& message, std::string field = "",
           std::string column_name = "");
  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] int column() const { return column_; }
  /// The header name of the column whose cell is bad ("" when the error is not about a cell).
  [[nodiscard]] const std::string& column_name() const { return column_name_; }
  /// The message without the "source:line:column: " prefix.
  [[nodiscard]] const std::string& message() const { return message_; }

 private:
  std::string source_;
  std::string message_;
  std::string column_name_;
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

/// Takes the day column `name` out of `table` (which keeps the other columns in order) and returns its
/// values. Throws CsvError on `field` (line 1, and the column when it has one) when the header has no
/// such column, or, when 1 ≤ outputs < number of columns, when it is one of the last `outputs` columns
/// or no input column is left beside it (a bad `outputs` is table_to_data's to report).
std::vector<double> take_day_column(Table& table, const std::string& name, int outputs, const std::string& source,
                                    const std::string& field);
/// `error` as an error on `field` saying that the day column must hold numbers when it is about a cell
/// of the column `day_column`; otherwise `error` itself. For code that catches and rethrows.
CsvError as_day_column_error(const CsvError& error, const std::string& day_column, const std::string& field);

/// The rows `rows` of `data`, in that order.
Data select_rows(const Data& data, const std::vector<int>& rows);

/// The distinct values of `row_days` in ascending order: the days of `split: column`.
std::vector<double> distinct_days(const std::vector<double>& row_days);
/// For each of distinct_days(row_days), in that order, the rows with that value, in row order.
std::vector<std::vector<int>> rows_by_day(const std::vector<double>& row_days);

/// The data of one trial: training points, test points, the column names, and the day of each row
/// when the data has a day column (DatasetSpec::day_column or the built-in task's own).
/// Which points a trial's metrics are on.
enum class TestSet {
  given,    ///< a test set: the built-in task's own, `dataset.test` or `test_path`
  holdout,  ///< rows of the training data held out (`test_fraction`, or the profile's when none is given)
  train,    ///< the training points themselves
};
inline constexpr EnumName<TestSet> kTestSetNames[] = {
    {TestSet::given, "given"}, {TestSet::holdout, "holdout"}, {TestSet::train, "train"}};
constexpr std::span<const EnumName<TestSet>> enum_names(TestSet) { return kTestSetNames; }
/// "its test set", "a holdout of its training rows", "its training points".
std::string describe(TestSet test_set);

struct TrialData {
  std::string name;
  TestSet test_set = TestSet::given;
  Data train;
  Data test;
  std::vector<std::string> input_names;  ///< without the day column; split_column indexes these
  std::vector<std::string> output_names;
  std::string day_column;                ///< its name; empty when the data has none
  std::vector<double> train_days;        ///< the day value of each training row (empty without one)
  std::vector<double> test_days;         ///< the day value of each test row (empty without one)
};

/// A generated built-in task's data for one trial (tasks.hpp): its `train_rows` points from `seed`,
/// tested on its test set (on the training points when it has none). Its columns are the generator's:
/// a day column the task declares is still among the inputs (load_trial_data takes it out).
TrialData generated_task_data(const BuiltinTask& task, std::uint64_t seed);

/// Looks up uploaded datasets by name (the server's store); returns the CSV text, or nothing.
using DatasetLookup = std::function<std::optional<std::string>(const std::string& name)>;

/// Where the built-in CSVs live (datasets/ of the source tree or the install); used for "nelson".
std::string builtin_dataset_dir();

/// Resolves a DatasetSpec to the data of one trial (the seed matters for sine and test_fraction).
/// Throws ConfigError for an unknown name, CsvError on field "dataset" for a bad file.
///
/// With a day column (spec.day_column, else the built-in task's) it is taken out of the inputs of the
/// training and the test data and gives train_days and test_days. A test_fraction is then held out
/// per day (round(fraction·n_d) rows of each day's n_d, at least 1, leaving at least 1), so that
/// every day has test rows. Errors on field "dataset.day_column" (CsvErrors with the file, line and
/// column where there is one): a column the header (or a test set's header) lacks, one of the
/// outputs, a cell that is not a number, a test row whose day no training row has.
TrialData load_trial_data(const DatasetSpec& spec, std::uint64_t seed, const DatasetLookup& lookup);

}  // namespace wsmoe
