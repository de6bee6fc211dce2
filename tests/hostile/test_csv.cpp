// Hostile CSVs (cases/csv.json) at the parser: each rejected one is a CsvError at its line and column
// with its message; each accepted one gives its columns and rows.
#include <doctest/doctest.h>

#include "experiment/dataset.hpp"
#include "hostile_cases.hpp"

using namespace wsmoe;
using namespace wsmoe::hostile;

TEST_CASE("every hostile CSV is refused at its line and column, or read as it should be") {
  const std::vector<json> cases = cases_of(read_table("csv.json"));
  CHECK(cases.size() >= 60);
  for (const json& c : cases) {
    INFO(describe(c));
    const std::string text = text_of(c.at("csv"));
    if (accepted(c)) {
      const Table table = parse_csv(text, "data.csv");
      CHECK(table.columns == c.at("columns").get<std::vector<std::string>>());
      CHECK(table.values.rows() == c.at("rows").get<int>());
      CHECK(table.values.allFinite());
      continue;
    }
    try {
      (void)parse_csv(text, "data.csv");
      FAIL("accepted");
    } catch (const CsvError& e) {
      const auto [line, column] = location_of(c);
      CHECK(e.source() == "data.csv");
      CHECK(e.line() == line);
      CHECK(e.column() == column);
      CHECK_MESSAGE(contains(e.message(), c.at("message").get<std::string>()), e.what());
      CHECK(std::string(e.what()).starts_with(located("data.csv", c)));
    }
  }
}
