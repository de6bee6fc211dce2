#include "experiment/dataset.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <unordered_map>

#include "core/rng.hpp"
#include "experiment/config_json.hpp"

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

  [[noreturn]] void fail(int column, const std::string& message) const {
    throw CsvError(source, line, column, message, field);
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
  if (text.empty()) where.fail(field.column, "empty cell" + in_column);
  std::string_view digits = text;
  if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-' && digits[1] != '+') digits.remove_prefix(1);
  const char* const digits_end = digits.data() + digits.size();
  double value = 0.0;
  const auto [end, error] = std::from_chars(digits.data(), digits_end, value);
  if (end != digits_end || (error != std::errc{} && error != std::errc::result_out_of_range))
    where.fail(field.column, shown + " is not a number" + in_column);
  if (error == std::errc::result_out_of_range) {
    // from_chars leaves `value` alone on over- and underflow; strtod tells them apart:
    // an underflow gives a subnormal or zero, which is kept, an overflow ±HUGE_VAL.
    value = std::strtod(std::string(digits).c_str(), nullptr);
    if (!std::isfinite(value)) where.fail(field.column, shown + " is out of the range of a double" + in_column);
  }
  if (!std::isfinite(value)) where.fail(field.column, shown + " is not a finite number" + in_column);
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

/// A table together with the name it goes by in messages.
struct SourcedTable {
  Table table;
  std::string source;
};

/// "one output" or "N outputs": a generated task's fixed number of outputs, for messages.
std::string count_of_outputs(const BuiltinTask& task) {
  const std::size_t n = task.output_names.size();
  return n == 1 ? "one output" : std::to_string(n) + " outputs";
}

/// A named CSV dataset: a built-in CSV (nelson) or an uploaded one. `field` is the config key for errors.
SourcedTable named_table(const std::string& name, const std::string& field, const DatasetLookup& lookup) {
  if (const BuiltinTask* task = find_builtin_dataset(name); task != nullptr && !task->csv_file.empty()) {
    const std::string path = (std::filesystem::path(builtin_dataset_dir()) / task->csv_file).string();
    return {read_csv_file(path, {}, kDatasetField), path};
  }
  if (lookup) {
    if (auto text = lookup(name)) {
      std::string source = "upload '" + name + "'";
      return {parse_csv(*text, source, {}, kDatasetField), source};
    }
  }
  throw ConfigError(field, "unknown dataset '" + name + "'; built-ins are " + builtin_dataset_names() +
                               (lookup ? ", and no uploaded dataset has that name" : ""));
}

/// The test table of a spec given by name or path, checked against the training column count.
Data test_table_data(const SourcedTable& test, Eigen::Index train_columns, int outputs) {
  const auto columns = static_cast<Eigen::Index>(test.table.columns.size());
  if (columns != train_columns)
    throw CsvError(test.source, 1, 0,
                   "the test data has " + std::to_string(columns) + " columns, the training data " +
                       std::to_string(train_columns),
                   kDatasetField);
  return table_to_data(test.table, outputs, test.source, kDatasetField);
}

/// Holds out round(fraction·N) rows (at least 1, leaving at least 1) chosen by Rng(seed);
/// both parts keep the original row order.
void hold_out(Data& train, Data& test, double fraction, std::uint64_t seed) {
  const auto n = static_cast<int>(train.size());
  if (!(fraction > 0.0 && fraction < 1.0))
    throw ConfigError("dataset.test_fraction", "test_fraction must lie strictly between 0 and 1");
  if (n < 2) throw ConfigError("dataset.test_fraction", "test_fraction needs at least 2 training rows");
  const int n_test = std::clamp(static_cast<int>(std::lround(fraction * n)), 1, n - 1);
  Rng rng(seed);
  std::vector<int> order = rng.permutation(n);
  std::vector<int> test_rows(order.begin(), order.begin() + n_test);
  std::vector<int> train_rows(order.begin() + n_test, order.end());
  std::sort(test_rows.begin(), test_rows.end());
  std::sort(train_rows.begin(), train_rows.end());
  test = select_rows(train, test_rows);
  train = select_rows(train, train_rows);
}

}  // namespace

CsvError::CsvError(std::string source, int line, int column, const std::string& message, std::string field)
    : FieldError(std::move(field), located_message(source, line, column, message)),
      source_(std::move(source)),
      message_(message),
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
  const BuiltinTask* builtin = spec.path.empty() ? find_builtin_dataset(spec.name) : nullptr;
  if (builtin != nullptr && builtin->generate != nullptr) {
    if (spec.outputs != static_cast<int>(builtin->output_names.size()))
      throw ConfigError("dataset.outputs", builtin->name + " has exactly " + count_of_outputs(*builtin));
    result = generated_task_data(*builtin, seed);
    default_test = std::move(result.test);
  } else {
    if (spec.path.empty() && spec.name.empty()) throw ConfigError("dataset", "no dataset given (name or path)");
    const SourcedTable train = spec.path.empty() ? named_table(spec.name, "dataset.name", lookup)
                                                 : SourcedTable{read_csv_file(spec.path, {}, kDatasetField), spec.path};
    result.name = spec.path.empty() ? spec.name : spec.path;
    result.train = table_to_data(train.table, spec.outputs, train.source, kDatasetField);
    const auto split = train.table.columns.begin() + result.train.input_dim();
    result.input_names.assign(train.table.columns.begin(), split);
    result.output_names.assign(split, train.table.columns.end());
  }

  const Eigen::Index columns = result.train.input_dim() + result.train.output_dim();
  if (!spec.test_name.empty()) {
    result.test = test_table_data(named_table(spec.test_name, "dataset.test", lookup), columns, spec.outputs);
  } else if (!spec.test_path.empty()) {
    result.test = test_table_data({read_csv_file(spec.test_path, {}, kDatasetField), spec.test_path}, columns, spec.outputs);
  } else if (spec.test_fraction) {
    hold_out(result.train, result.test, *spec.test_fraction, seed);
  } else {
    result.test = default_test ? std::move(*default_test) : result.train;
  }
  return result;
}

}  // namespace wsmoe
