// CSV parsing: the accepted syntax, messages and the limits at small sizes. The rejected CSVs are the
// table tests/hostile/cases/csv.json (tests/hostile/test_csv.cpp).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include <unistd.h>

#include "experiment/dataset.hpp"

using namespace wsmoe;

namespace {

/// The error parse_csv raises for `text`, if any.
std::optional<CsvError> error_of(const std::string& text, const CsvLimits& limits = {}) {
  try {
    parse_csv(text, "data.csv", limits);
  } catch (const CsvError& e) {
    return e;
  }
  return std::nullopt;
}

/// Checks that `text` fails at `line`:`column` with a message containing `fragment`.
void check_error(const std::string& text, int line, int column, const std::string& fragment,
                 const CsvLimits& limits = {}) {
  const auto error = error_of(text, limits);
  REQUIRE_MESSAGE(error.has_value(), "accepted: " << text);
  CHECK(error->source() == "data.csv");
  CHECK(error->line() == line);
  CHECK(error->column() == column);
  CHECK_MESSAGE(error->message().find(fragment) != std::string::npos, error->what());
}

/// A file in the temporary directory, removed at the end of the scope.
struct TempFile {
  std::filesystem::path path;
  explicit TempFile(const std::string& contents)
      : path(std::filesystem::temp_directory_path() /
             ("wsmoe-test-csv-" + std::to_string(getpid()) + "-" +
              std::to_string(reinterpret_cast<std::uintptr_t>(this)) + ".csv")) {
    std::ofstream(path, std::ios::binary) << contents;
  }
  ~TempFile() { std::filesystem::remove(path); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
};

}  // namespace

TEST_CASE("a plain CSV gives its header and values") {
  const Table t = parse_csv("a,b\n1,2\n3.5,-4e-2\n", "data.csv");
  CHECK(t.columns == std::vector<std::string>{"a", "b"});
  REQUIRE(t.values.rows() == 2);
  REQUIRE(t.values.cols() == 2);
  CHECK(t.values(0, 0) == 1.0);
  CHECK(t.values(0, 1) == 2.0);
  CHECK(t.values(1, 0) == 3.5);
  CHECK(t.values(1, 1) == -4e-2);
}

TEST_CASE("decimal text converts to the nearest double, without a final newline") {
  const Table t = parse_csv("x,y,z\n0.1,1.7976931348623157e308,4.9e-324\n1e-400,-1e-400,.5", "data.csv");
  REQUIRE(t.values.rows() == 2);
  CHECK(t.values(0, 0) == 0.1);
  CHECK(t.values(0, 1) == 1.7976931348623157e308);
  CHECK(t.values(0, 2) == 4.9e-324);
  CHECK(t.values(1, 0) == 0.0);  // underflow, as strtod
  CHECK(t.values(1, 1) == 0.0);
  CHECK(std::signbit(t.values(1, 1)));
  CHECK(t.values(1, 2) == 0.5);
}

TEST_CASE("BOM, CRLF, quotes, blanks around fields and trailing blank lines are accepted") {
  const std::string text =
      "\xEF\xBB\xBFtime , \"temp, C\" ,\"say \"\"hi\"\"\"\r\n"
      " 1 ,\"2.5\", -3e2 \r\n"
      "+4,\t5\t,\" 6 \"\r\n"
      "\r\n"
      "  \n";
  const Table t = parse_csv(text, "data.csv");
  CHECK(t.columns == std::vector<std::string>{"time", "temp, C", "say \"hi\""});
  REQUIRE(t.values.rows() == 2);
  CHECK(t.values(0, 0) == 1.0);
  CHECK(t.values(0, 1) == 2.5);
  CHECK(t.values(0, 2) == -300.0);
  CHECK(t.values(1, 0) == 4.0);
  CHECK(t.values(1, 1) == 5.0);
  CHECK(t.values(1, 2) == 6.0);
}

TEST_CASE("what() names source, line and column") {
  const auto e = error_of("a,b,c\n1,2,3\n4,5,6\n7,8,9\n1,2,abc\n");
  REQUIRE(e.has_value());
  CHECK(std::string(e->what()).starts_with("data.csv:5:3: 'abc' is not a number"));
  const auto whole_line = error_of("a,b\n1,2\n", CsvLimits{.max_line_length = 0});
  REQUIRE(whole_line.has_value());
  CHECK(std::string(whole_line->what()).starts_with("data.csv:1: "));
  const auto whole_file = error_of("a,b\n1,2\n", CsvLimits{.max_bytes = 3});
  REQUIRE(whole_file.has_value());
  CHECK(std::string(whole_file->what()).starts_with("data.csv: "));
}

TEST_CASE("size limits: bytes, line length, rows and columns") {
  check_error("a,b\n1,2\n", 0, 0, "larger than 7 bytes", CsvLimits{.max_bytes = 7});
  CHECK_FALSE(error_of("a,b\n1,2\n", CsvLimits{.max_bytes = 8}).has_value());
  check_error("a,b\n1,2\n10,200\n", 3, 0, "longer than 5 bytes", CsvLimits{.max_line_length = 5});
  CHECK_FALSE(error_of("a,b\n1,2\n10,20\r\n", CsvLimits{.max_line_length = 5}).has_value());
  check_error("a,b\n1,2\n3,4\n5,6\n", 4, 0, "more than 2 data rows", CsvLimits{.max_rows = 2});
  CHECK_FALSE(error_of("a,b\n1,2\n3,4\n", CsvLimits{.max_rows = 2}).has_value());
  check_error("a,b,c\n1,2,3\n", 1, 3, "more than 2 columns", CsvLimits{.max_columns = 2});
  check_error("a,b\n1,2,3\n", 2, 3, "more than 2 columns", CsvLimits{.max_columns = 2});
}

TEST_CASE("read_csv_file reads a file and names it in errors") {
  const TempFile file("\xEF\xBB\xBFu,v\r\n1,2\r\n3,oops\r\n");
  const auto path = file.path.string();
  try {
    read_csv_file(path);
    FAIL("a bad cell was accepted");
  } catch (const CsvError& e) {
    CHECK(e.source() == path);
    CHECK(e.line() == 3);
    CHECK(e.column() == 2);
  }
  const TempFile good("u,v\r\n1,2\r\n");
  const Table t = read_csv_file(good.path.string());
  CHECK(t.columns == std::vector<std::string>{"u", "v"});
  CHECK(t.values.rows() == 1);
  CHECK_THROWS_AS(read_csv_file(good.path.string(), CsvLimits{.max_bytes = 4}), CsvError);
}

TEST_CASE("read_csv_file reports a missing file or a directory at line 0") {
  const std::string missing = "/nonexistent/wsmoe/none.csv";
  try {
    read_csv_file(missing);
    FAIL("a missing file was read");
  } catch (const CsvError& e) {
    CHECK(e.source() == missing);
    CHECK(e.line() == 0);
    CHECK(e.column() == 0);
    CHECK(e.message().starts_with("cannot open"));
    CHECK(std::string(e.what()).starts_with(missing + ": cannot open"));
  }
  try {
    read_csv_file(std::filesystem::temp_directory_path().string());
    FAIL("a directory was read");
  } catch (const CsvError& e) {
    CHECK(e.line() == 0);
    CHECK(e.message().starts_with("cannot open"));
  }
}

TEST_CASE("a CsvError is a FieldError on the field its caller names") {
  const auto field_of = [](const auto& read) -> std::string {
    try {
      read();
    } catch (const FieldError& e) {
      CHECK(e.kind() == FieldErrorKind::invalid);
      return e.field();
    }
    FAIL("accepted");
    return "";
  };
  CHECK(field_of([] { (void)parse_csv("a,b\n1,x\n", "data.csv"); }).empty());
  CHECK(field_of([] { (void)parse_csv("a,b\n1,x\n", "upload 'd'", {}, "body"); }) == "body");
  CHECK(field_of([] { (void)parse_csv("a,b\n", "upload 'd'", {}, "body"); }) == "body");
  CHECK(field_of([] { (void)parse_csv("a,b\n1,2\n", "upload 'd'", CsvLimits{.max_bytes = 4}, "body"); }) == "body");
  CHECK(field_of([] { (void)read_csv_file("/nonexistent/wsmoe/none.csv", {}, "dataset"); }) == "dataset");
  const Table table = parse_csv("a,b\n1,2\n", "t.csv");
  CHECK(field_of([&] { (void)table_to_data(table, 2, "t.csv"); }) == "outputs");
  CHECK(field_of([&] { (void)table_to_data(table, 0, "t.csv", "dataset"); }) == "dataset");
}
