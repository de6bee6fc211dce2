#include "experiment/csv_writer.hpp"

#include "experiment/number_text.hpp"

namespace wsmoe {

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

CsvWriter::CsvWriter(const std::vector<std::string>& header) { cells(header).end_row(); }

CsvWriter& CsvWriter::cell(std::string_view text) {
  if (!first_) out_ += ',';
  first_ = false;
  out_ += csv_field(text);
  return *this;
}

CsvWriter& CsvWriter::cell(double value) { return cell(format_number(value)); }
CsvWriter& CsvWriter::cell(int value) { return cell(std::to_string(value)); }
CsvWriter& CsvWriter::cell(std::uint64_t value) { return cell(std::to_string(value)); }

CsvWriter& CsvWriter::cells(const std::vector<std::string>& texts) {
  for (const std::string& text : texts) cell(text);
  return *this;
}

CsvWriter& CsvWriter::end_row() {
  out_ += '\n';
  first_ = true;
  return *this;
}

}  // namespace wsmoe
