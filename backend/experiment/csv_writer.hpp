#pragma once
/// The one CSV writer of the project (summary.csv, trials.csv, curves.csv, retention.csv, predictions.csv,
/// sweep.csv, `wsmoe predict`'s output): fields separated by commas, each row ended by "\n", a field quoted
/// as RFC 4180 says when it holds a comma, a double quote, CR or LF (its quotes doubled), numbers as
/// format_number writes them ("nan", "inf", "-inf" for the ones that are not finite).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace wsmoe {

/// A field as RFC 4180 writes it: as it is, or quoted when it holds a comma, a quote, CR or LF.
std::string csv_field(std::string_view text);

/// Builds a CSV one row at a time: the header first, then cell() … end_row() per row.
class CsvWriter {
 public:
  explicit CsvWriter(const std::vector<std::string>& header);
  CsvWriter& cell(std::string_view text);
  CsvWriter& cell(double value);
  CsvWriter& cell(int value);
  CsvWriter& cell(std::uint64_t value);
  /// Every element of `texts` as a cell.
  CsvWriter& cells(const std::vector<std::string>& texts);
  CsvWriter& end_row();
  [[nodiscard]] const std::string& text() const { return out_; }

 private:
  std::string out_;
  bool first_ = true;
};

}  // namespace wsmoe
