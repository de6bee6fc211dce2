/// The CSV reader and the datasets built on it (dataset.hpp). Over 500 lines because it holds both: the
/// parser, and the loading of training and test sets with their day column, which quote names and cells
/// as the parser does (shown_text) and raise its CsvErrors.
#include "experiment/dataset.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <system_error>
#include <unordered_map>

#include "core/rng.hpp"
#include "experiment/config_json.hpp"
#include "experiment/number_text.hpp"

namespace wsmoe {
namespace {

// ---------------------------------------------------------------- CSV parsing

std::string located_message(const std::string& source, int line, int column, const std::string& message) {
  std::string out = source;
  if (line > 0) {
    out += ':';
    out += std::to_string(line);
    if (column > 0) {
      out += ':';
      out += std::to_string(column);
    }
  }
  out += ": ";
  out += message;
  return out;
}

bool is_blank_char(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view text) {
  while (!text.empty() && is_blank_char(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_blank_char(text.back())) text.remove_suffix(1);
  return text;
}

/// One field of a record: its text (quotes removed, "" unescaped) and 1-based column.
struct Field {
  std::string text;
  int column = 0;
};

/// Where the parser is, for error messages.
struct Location {
  const std::string& source;
  const std::string& field;
  int line;

  /// `column_name`: the header name of the column, when the error is about one of its cells.
  [[noreturn]] void fail(int column, const std::string& message, const std::string& column_name = "") const {
    throw CsvError(source, line, column, message, field, column_name);
  }
};

/// Splits one line (without its line break) into fields.
std::vector<Field> split_fields(std::string_view line, const Location& where, std::size_t max_columns) {
  std::vector<Field> fields;
  std::size_t pos = 0;
  while (true) {
    const int column = static_cast<int>(fields.size()) + 1;
    if (fields.size() == max_columns)
      where.fail(column, "more than " + std::to_string(max_columns) + " columns");
    const std::size_t comma = line.find(',', pos);
    std::string_view raw = trim(line.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos));
    Field field{{}, column};
    if (!raw.empty() && raw.front() == '"') {
      // A quoted field runs to the matching quote, which may lie beyond `comma`.
      std::size_t i = line.find('"', pos) + 1;  // just past the opening quote
      while (true) {
        if (i >= line.size()) where.fail(column, "unterminated quoted field (a quoted field cannot span lines)");
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field.text += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field.text += line[i++];
      }
      while (i < line.size() && is_blank_char(line[i])) ++i;
      if (i < line.size() && line[i] != ',') where.fail(column, "unexpected text after a closing quote");
      fields.push_back(std::move(field));
      if (i >= line.size()) return fields;
      pos = i + 1;
      continue;
    }
    field.text.assign(raw);
    fields.push_back(std::move(field));
    if (comma == std::string_view::npos) return fields;
    pos = comma + 1;
  }
}

/// A cell or name as a message quotes it: control bytes as \xNN, at most 40 bytes of it.
std::string shown_text(std::string_view text) {
  constexpr std::size_t max_shown = 40;
  std::string out = "'";
  for (const char c : text.substr(0, max_shown)) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte != 0x7f) {
      out += c;
      continue;
    }
    constexpr std::string_view hex = "0123456789abcdef";
    out += "\\x";
    out += hex[byte >> 4];
    out += hex[byte & 0xf];
  }
  if (text.size() > max_shown) out += "...";
  return out + "'";
}

/// A finite double in the whole of `text` (surrounding blanks ignored, one leading '+' allowed).
double parse_number(const Field& field, const Location& where, const std::string& column_name) {
  const std::string_view text = trim(field.text);
  const std::string shown = shown_text(field.text);
  const std::string in_column = " (column " + shown_text(column_name) + ")";
  if (text.empty()) where.fail(field.column, "empty cell" + in_column, column_name);
  std::string_view digits = text;
  if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-' && digits[1] != '+') digits.remove_prefix(1);
  const char* const digits_end = digits.data() + digits.size();
  double value = 0.0;
  const auto [end, error] = std::from_chars(digits.data(), digits_end, value);
  if (end != digits_end || (error != std::errc{} && error != std::errc::result_out_of_range))
    where.fail(field.column, shown + " is not a number" + in_column, column_name);
  if (error == std::errc::result_out_of_range) {
    // from_chars leaves `value` alone on over- and underflow; strtod tells them apart:
    // an underflow gives a subnormal or zero, which is kept, an overflow ±HUGE_VAL.
    value = std::strtod(std::string(digits).c_str(), nullptr);
    if (!std::isfinite(value))
      where.fail(field.column, shown + " is out of the range of a double" + in_column, column_name);
  }
  if (!std::isfinite(value)) where.fail(field.column, shown + " is not a finite number" + in_column, column_name);
  return value;
}

/// Checks the header: at least 2 names, none empty, no two alike.
std::vector<std::string> header_names(std::vector<Field> fields, const Location& where) {
  std::vector<std::string> names;
  std::unordered_map<std::string, int> seen;
  for (auto& field : fields) {
    if (trim(field.text).empty()) where.fail(field.column, "empty column name");
    if (const auto it = seen.find(field.text); it != seen.end())
      where.fail(field.column, "duplicate column name " + shown_text(field.text) + " (also column " + std::to_string(it->second) + ")");
    seen.emplace(field.text, field.column);
    names.push_back(std::move(field.text));
  }
  if (names.size() < 2)
    where.fail(0, "needs at least 2 columns (inputs, then outputs), found " + std::to_string(names.size()));
  return names;
}

// ------------------------------------------------------------------- datasets

constexpr char kBom[] = "\xEF\xBB\xBF";

/// The field of the CsvErrors of load_trial_data: the config key that names the data.
constexpr char kDatasetField[] = "dataset";
/// The field of the errors about the data's day column.
constexpr char kDayColumnField[] = "dataset.day_column";

/// A table together with the name it goes by in messages.
struct SourcedTable {
  Table table;
  std::string source;
};

/// 'a', 'b', 'c': column names for a message.
std::string listed_names(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + shown_text(name);
  return text;
}

/// Column `j` of `values`, which loses it.
std::vector<double> remove_column(Matrix& values, Eigen::Index j) {
  std::vector<double> column(static_cast<std::size_t>(values.rows()));
  for (Eigen::Index n = 0; n < values.rows(); ++n) column[static_cast<std::size_t>(n)] = values(n, j);
  const Eigen::Index right = values.cols() - j - 1;
  Matrix rest(values.rows(), values.cols() - 1);
  rest.leftCols(j) = values.leftCols(j);
  rest.rightCols(right) = values.rightCols(right);
  values = std::move(rest);
  return column;
}

/// The table `read` gives; an error about a cell of the day column is one on dataset.day_column.
template <class Read>
SourcedTable read_with_day_column(Read read, const std::string& day_column) {
  try {
    return read();
  } catch (const CsvError& e) {
    throw as_day_column_error(e, day_column, kDayColumnField);
  }
}

SourcedTable file_table(const std::string& path, const std::string& day_column) {
  return read_with_day_column([&] { return SourcedTable{read_csv_file(path, {}, kDatasetField), path}; }, day_column);
}

/// "one output" or "N outputs": a generated task's fixed number of outputs, for messages.
std::string count_of_outputs(const BuiltinTask& task) {
  const std::size_t n = task.output_names.size();
  return n == 1 ? "one output" : std::to_string(n) + " outputs";
}

/// A named CSV dataset: a built-in CSV (nelson) or an uploaded one. `field` is the config key for errors.
SourcedTable named_table(const std::string& name, const std::string& field, const DatasetLookup& lookup,
                         const std::string& day_column) {
  if (const BuiltinTask* task = find_builtin_dataset(name); task != nullptr && !task->csv_file.empty())
    return file_table((std::filesystem::path(builtin_dataset_dir()) / task->csv_file).string(), day_column);
  if (lookup) {
    if (auto text = lookup(name)) {
      std::string source = "upload '" + name + "'";
      return read_with_day_column([&] { return SourcedTable{parse_csv(*text, source, {}, kDatasetField), source}; },
                                  day_column);
    }
  }
  throw ConfigError(field, "unknown dataset '" + name + "'; built-ins are " + builtin_dataset_names() +
                               (lookup ? ", and no uploaded dataset has that name" : ""));
}

/// Checks that every test row's day has training rows; `fail(row, message)` raises about test row `row`.
template <class Fail>
void check_test_days(const TrialData& data, Fail fail) {
  const std::vector<double> days = distinct_days(data.train_days);
  for (std::size_t n = 0; n < data.test_days.size(); ++n) {
    const double day = data.test_days[n];
    if (!std::binary_search(days.begin(), days.end(), day))
      fail(n, "day " + format_number(day) + " (of the day column " + shown_text(data.day_column) +
                  ", dataset.day_column) has test rows but no training rows");
  }
}

/// Sets the test set of `data` from a test table given by name or path: its columns must be as many as
/// the training data's (`train_columns`, the day column included), and it must have the day column.
void set_test_table(TrialData& data, SourcedTable test, Eigen::Index train_columns, int outputs) {
  const std::vector<std::string>& names = test.table.columns;
  const auto day = std::find(names.begin(), names.end(), data.day_column);
  if (!data.day_column.empty() && day == names.end())
    throw CsvError(test.source, 1, 0,
                   "the test data has no day column " + shown_text(data.day_column) +
                       " (dataset.day_column) and the training data has: retention is measured on each day's own "
                       "test rows",
                   kDayColumnField);
  const int day_field = static_cast<int>(day - names.begin()) + 1;
  const auto columns = static_cast<Eigen::Index>(names.size());
  if (columns != train_columns)
    throw CsvError(test.source, 1, 0,
                   "the test data has " + std::to_string(columns) + " columns, the training data " +
                       std::to_string(train_columns),
                   kDatasetField);
  if (!data.day_column.empty())
    data.test_days = take_day_column(test.table, data.day_column, outputs, test.source, kDayColumnField);
  data.test = table_to_data(test.table, outputs, test.source, kDatasetField);
  check_test_days(data, [&](std::size_t row, const std::string& message) {
    throw CsvError(test.source, static_cast<int>(row) + 2, day_field, message, kDayColumnField);  // line 1: header
  });
}

/// Whether hold_out can split `data`: at least 2 rows in all, and in each day when it has a day column.
bool can_hold_out(const TrialData& data) {
  if (data.train.size() < 2) return false;
  if (data.day_column.empty()) return true;
  const std::vector<std::vector<int>> groups = rows_by_day(data.train_days);
  return std::all_of(groups.begin(), groups.end(), [](const std::vector<int>& rows) { return rows.size() >= 2; });
}

/// Holds out round(fraction·n) rows of each group of n rows (at least 1, leaving at least 1) chosen by
/// Rng(seed); both parts keep the original row order. The groups are the days when the data has a day
/// column, else all the rows.
void hold_out(TrialData& data, double fraction, const std::string& source, std::uint64_t seed) {
  const auto n = static_cast<int>(data.train.size());
  if (!(fraction > 0.0 && fraction < 1.0))
    throw ConfigError("dataset.test_fraction",
                      "test_fraction must be 0 (test on the training points) or lie strictly between 0 and 1");
  if (n < 2) throw ConfigError("dataset.test_fraction", "test_fraction needs at least 2 training rows");
  std::vector<std::vector<int>> groups;
  if (data.day_column.empty()) {
    groups.emplace_back(static_cast<std::size_t>(n));
    std::iota(groups.front().begin(), groups.front().end(), 0);
  } else {
    groups = rows_by_day(data.train_days);
  }
  Rng rng(seed);
  std::vector<int> test_rows, train_rows;
  for (const std::vector<int>& rows : groups) {
    const auto size = static_cast<int>(rows.size());
    if (size < 2)
      throw CsvError(source, 0, 0,
                     "day " + format_number(data.train_days[static_cast<std::size_t>(rows.front())]) +
                         " (of the day column " + shown_text(data.day_column) +
                         ", dataset.day_column) has one row: test_fraction holds out rows of every day and leaves each day training "
                         "rows, so every day needs at least 2",
                     kDayColumnField);
    const int n_test = std::clamp(static_cast<int>(std::lround(fraction * size)), 1, size - 1);
    const std::vector<int> order = rng.permutation(size);
    for (int i = 0; i < size; ++i)
      (i < n_test ? test_rows : train_rows).push_back(rows[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])]);
  }
  std::sort(test_rows.begin(), test_rows.end());
  std::sort(train_rows.begin(), train_rows.end());
  const auto days_of = [&](const std::vector<int>& rows) {
    std::vector<double> days;
    if (!data.train_days.empty())
      for (const int row : rows) days.push_back(data.train_days[static_cast<std::size_t>(row)]);
    return days;
  };
  data.test = select_rows(data.train, test_rows);
  data.test_days = days_of(test_rows);
  data.train = select_rows(data.train, train_rows);
  data.train_days = days_of(train_rows);
}

/// Takes a generated task's day column out of its training and default test inputs.
void take_generated_day_column(TrialData& data, Data& test, const BuiltinTask& task) {
  const std::vector<std::string>& names = data.input_names;
  const auto found = std::find(names.begin(), names.end(), data.day_column);
  if (found == names.end()) {
    const bool output = std::ranges::find(data.output_names, data.day_column) != data.output_names.end();
    throw ConfigError(kDayColumnField, task.name + ": " + shown_text(data.day_column) +
                                           (output ? " is an output; the day column must be neither input nor output"
                                                   : " is not one of its columns; its inputs are " + listed_names(names)));
  }
  const Eigen::Index j = found - names.begin();
  data.train_days = remove_column(data.train.inputs, j);
  data.test_days = remove_column(test.inputs, j);
  data.input_names.erase(found);
  if (data.input_names.empty())
    throw ConfigError(kDayColumnField, task.name + ": with the day column taken out no input is left");
}

}  // namespace

CsvError::CsvError(std::string source, int line, int column, const std::string& message, std::string field,
                   std::string column_name)
    : FieldError(std::move(field), located_message(source, line, column, message)),
      source_(std::move(source)),
      message_(message),
      column_name_(std::move(column_name)),
      line_(line),
      column_(column) {}

Table parse_csv(const std::string& text, const std::string& source, const CsvLimits& limits, const std::string& field) {
  if (text.size() > limits.max_bytes)
    throw CsvError(source, 0, 0, "larger than " + std::to_string(limits.max_bytes) + " bytes", field);
  std::string_view rest(text);
  if (rest.starts_with(kBom)) rest.remove_prefix(std::strlen(kBom));

  Table table;
  std::vector<double> values;  // row-major
  std::size_t rows = 0;
  int first_blank = 0;  // a blank line is an error only if a non-blank one follows
  int line_number = 0;
  int header_line = 0;
  while (!rest.empty()) {
    ++line_number;
    const std::size_t newline = rest.find('\n');
    std::string_view line = rest.substr(0, newline);
    rest.remove_prefix(newline == std::string_view::npos ? rest.size() : newline + 1);
    if (line.ends_with('\r')) line.remove_suffix(1);
    const Location where{source, field, line_number};
    if (line.size() > limits.max_line_length)
      where.fail(0, "line longer than " + std::to_string(limits.max_line_length) + " bytes");
    if (trim(line).empty()) {
      if (first_blank == 0) first_blank = line_number;
      continue;
    }
    if (first_blank != 0)
      Location{source, field, first_blank}.fail(0, "blank line (only blank lines at the end are allowed)");

    std::vector<Field> fields = split_fields(line, where, limits.max_columns);
    if (table.columns.empty()) {
      table.columns = header_names(std::move(fields), where);
      header_line = line_number;
      continue;
    }
    const std::size_t expected = table.columns.size();
    if (fields.size() != expected)
      where.fail(static_cast<int>(std::min(fields.size(), expected)) + 1,
                 "expected " + std::to_string(expected) + " fields, found " + std::to_string(fields.size()));
    if (++rows > limits.max_rows) where.fail(0, "more than " + std::to_string(limits.max_rows) + " data rows");
    for (std::size_t c = 0; c < expected; ++c) values.push_back(parse_number(fields[c], where, table.columns[c]));
  }
  if (table.columns.empty()) throw CsvError(source, 1, 0, "the file is empty (expected a header row)", field);
  if (rows == 0) throw CsvError(source, header_line + 1, 0, "no data rows after the header", field);

  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  table.values = Eigen::Map<const RowMajor>(values.data(), static_cast<Eigen::Index>(rows),
                                            static_cast<Eigen::Index>(table.columns.size()));
  return table;
}

Table read_csv_file(const std::string& path, const CsvLimits& limits, const std::string& field) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw CsvError(path, 0, 0, "cannot open: it is a directory", field);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CsvError(path, 0, 0, std::string("cannot open: ") + std::strerror(errno), field);
  // Read in chunks and stop one byte past the limit, so that parse_csv reports an over-size file
  // without the whole of it being read.
  std::string text;
  std::array<char, 1 << 16> chunk{};
  while (in && text.size() <= limits.max_bytes) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    text.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw CsvError(path, 0, 0, "cannot read the file", field);
  return parse_csv(text, path, limits, field);
}

Data table_to_data(const Table& table, int outputs, const std::string& source, const std::string& field) {
  const auto columns = static_cast<int>(table.values.cols());
  if (outputs < 1 || outputs >= columns)
    throw CsvError(source, 0, 0,
                   "outputs = " + std::to_string(outputs) + " must be at least 1 and less than the " +
                       std::to_string(columns) + " columns (at least one input)",
                   field);
  return {table.values.leftCols(columns - outputs), table.values.rightCols(outputs)};
}

std::vector<double> take_day_column(Table& table, const std::string& name, int outputs, const std::string& source,
                                    const std::string& field) {
  const auto found = std::find(table.columns.begin(), table.columns.end(), name);
  if (found == table.columns.end())
    throw CsvError(source, 1, 0,
                   "no column " + shown_text(name) + " for the day column (" + field + "); the header has " +
                       listed_names(table.columns),
                   field);
  const auto j = static_cast<int>(found - table.columns.begin());
  const auto columns = static_cast<int>(table.columns.size());
  const bool outputs_fit = outputs >= 1 && outputs < columns;  // else table_to_data says what is wrong
  if (outputs_fit && j >= columns - outputs)
    throw CsvError(source, 1, j + 1,
                   "the day column " + shown_text(name) + " (" + field + ") is one of the " + std::to_string(outputs) +
                       " output column(s) (the last ones); it must be neither input nor output",
                   field);
  if (outputs_fit && columns - outputs < 2)
    throw CsvError(source, 1, j + 1,
                   "with the day column " + shown_text(name) + " (" + field + ") taken out no input column is left",
                   field);
  table.columns.erase(found);
  return remove_column(table.values, j);
}

CsvError as_day_column_error(const CsvError& error, const std::string& day_column, const std::string& field) {
  if (day_column.empty() || error.column_name() != day_column) return error;
  return {error.source(), error.line(), error.column(),
          error.message() + "; the day column (" + field + ") must hold a number in every row",
          field, error.column_name()};
}

std::vector<double> distinct_days(const std::vector<double>& row_days) {
  std::vector<double> days = row_days;
  std::sort(days.begin(), days.end());
  days.erase(std::unique(days.begin(), days.end()), days.end());
  return days;
}

std::vector<std::vector<int>> rows_by_day(const std::vector<double>& row_days) {
  std::vector<int> order(row_days.size());
  std::iota(order.begin(), order.end(), 0);
  const auto day = [&](int row) { return row_days[static_cast<std::size_t>(row)]; };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return day(a) < day(b); });
  std::vector<std::vector<int>> groups;
  for (const int row : order) {
    if (groups.empty() || day(groups.back().front()) != day(row)) groups.emplace_back();
    groups.back().push_back(row);
  }
  return groups;
}

Data select_rows(const Data& data, const std::vector<int>& rows) {
  return {data.inputs(rows, Eigen::all), data.targets(rows, Eigen::all)};
}

TrialData generated_task_data(const BuiltinTask& task, std::uint64_t seed) {
  TrialData data;
  data.name = task.name;
  data.input_names = task.input_names;
  data.output_names = task.output_names;
  data.train = task.generate(task.train_rows, seed);
  data.test = task.test_set != nullptr ? task.test_set() : data.train;
  return data;
}

std::string describe(TestSet test_set) {
  switch (test_set) {
    case TestSet::given: return "its test set";
    case TestSet::holdout: return "a holdout of its training rows";
    case TestSet::train: return "its training points";
  }
  return "";
}

std::string builtin_dataset_dir() {
  if (const char* dir = std::getenv("WSMOE_DATASET_DIR"); dir != nullptr && *dir != '\0') return dir;
  return WSMOE_SOURCE_DATASET_DIR;
}

TrialData load_trial_data(const DatasetSpec& spec, std::uint64_t seed, const DatasetLookup& lookup) {
  const int test_options = static_cast<int>(!spec.test_name.empty()) + static_cast<int>(!spec.test_path.empty()) +
                           static_cast<int>(spec.test_fraction.has_value());
  if (test_options > 1) throw ConfigError("dataset", "give at most one of test, test_path and test_fraction");

  TrialData result;
  std::optional<Data> default_test;  // a generated task's own test set; else test = train
  std::vector<double> default_test_days;
  const BuiltinTask* builtin = spec.path.empty() ? find_builtin_dataset(spec.name) : nullptr;
  const std::string day_column = !spec.day_column.empty() ? spec.day_column
                                 : builtin != nullptr     ? builtin->day_column
                                                          : std::string();
  std::string source;              // what the training data's errors name
  Eigen::Index columns = 0;        // the training data's, the day column included
  if (builtin != nullptr && builtin->generate != nullptr) {
    if (spec.outputs != static_cast<int>(builtin->output_names.size()))
      throw ConfigError("dataset.outputs", builtin->name + " has exactly " + count_of_outputs(*builtin));
    result = generated_task_data(*builtin, seed);
    source = builtin->name;
    columns = result.train.input_dim() + result.train.output_dim();
    default_test = std::move(result.test);
    result.day_column = day_column;
    if (!day_column.empty()) {
      take_generated_day_column(result, *default_test, *builtin);
      default_test_days = std::move(result.test_days);
    }
  } else {
    if (spec.path.empty() && spec.name.empty()) throw ConfigError("dataset", "no dataset given (name or path)");
    SourcedTable train = spec.path.empty() ? named_table(spec.name, "dataset.name", lookup, day_column)
                                           : file_table(spec.path, day_column);
    result.name = spec.path.empty() ? spec.name : spec.path;
    source = train.source;
    columns = static_cast<Eigen::Index>(train.table.columns.size());
    result.day_column = day_column;
    if (!day_column.empty())
      result.train_days = take_day_column(train.table, day_column, spec.outputs, train.source, kDayColumnField);
    result.train = table_to_data(train.table, spec.outputs, train.source, kDatasetField);
    const auto split = train.table.columns.begin() + result.train.input_dim();
    result.input_names.assign(train.table.columns.begin(), split);
    result.output_names.assign(split, train.table.columns.end());
  }

  if (!spec.test_name.empty()) {
    set_test_table(result, named_table(spec.test_name, "dataset.test", lookup, day_column), columns, spec.outputs);
  } else if (!spec.test_path.empty()) {
    set_test_table(result, file_table(spec.test_path, day_column), columns, spec.outputs);
  } else if (spec.test_fraction && *spec.test_fraction != 0.0) {
    hold_out(result, *spec.test_fraction, source, seed);
    result.test_set = TestSet::holdout;
  } else if (default_test && !spec.test_fraction) {
    result.test = std::move(*default_test);
    result.test_days = std::move(default_test_days);
    check_test_days(result, [&](std::size_t row, const std::string& message) {
      throw ConfigError(kDayColumnField, source + ": test row " + std::to_string(row + 1) + ": " + message);
    });
  } else if (!spec.test_fraction && spec.untested_holdout > 0.0 && can_hold_out(result)) {
    hold_out(result, spec.untested_holdout, source, seed);
    result.test_set = TestSet::holdout;
  } else {
    result.test = result.train;
    result.test_days = result.train_days;
    result.test_set = TestSet::train;
  }
  return result;
}

}  // namespace wsmoe
