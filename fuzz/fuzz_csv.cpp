// libFuzzer target: the CSV loader (parse_csv, then table_to_data with one output).
// Bad input may only ever be a CsvError naming a line and column within the text; what parses is finite.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include "experiment/dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Small limits, so that the fuzzer reaches them too.
  const wsmoe::CsvLimits limits{.max_bytes = 1u << 16, .max_rows = 64, .max_columns = 16, .max_line_length = 256};
  try {
    const wsmoe::Table table = wsmoe::parse_csv(text, "fuzz", limits);
    if (!table.values.allFinite() || table.columns.size() < 2 ||
        table.values.cols() != static_cast<Eigen::Index>(table.columns.size()))
      __builtin_trap();
    const wsmoe::Data split = wsmoe::table_to_data(table, 1, "fuzz");
    if (split.output_dim() != 1 || split.size() != table.values.rows()) __builtin_trap();
  } catch (const wsmoe::CsvError& e) {
    const auto lines = static_cast<long>(std::count(text.begin(), text.end(), '\n')) + 2;
    if (e.line() < 0 || e.line() > lines || e.column() < 0) __builtin_trap();
  }
  return 0;
}
