// The output files of `wsmoe run`, `wsmoe sweep` and `wsmoe reproduce` against the committed golden files
// of tests/golden (made by scripts/update-golden.sh): a change that moves a figure, a column or a key fails
// here unless it updates the golden files on purpose. Figures are compared to 1e-9 relative (plus 1e-12
// absolute), since round-off differs between instruction sets (docs/performance.md); text exactly; the
// `seconds` columns and config.json's version and commit not at all.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "cli/cli_harness.hpp"

using nlohmann::json;
using wsmoe_test::lines;
using wsmoe_test::run_wsmoe;
using wsmoe_test::slurp;
using wsmoe_test::TempDir;

namespace {

const std::filesystem::path kGolden = "tests/golden";

/// The rows of reproduce's report that round-off moves between instruction sets (plain EM on Nelson
/// amplifies it once a gate collapses; docs/reproduction.md), and the timing line.
bool unstable_report_line(const std::string& line) {
  return line.starts_with("Nelson, EM (10 experts)") || line.starts_with("Total time");
}

std::optional<double> as_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

bool close(double a, double b) { return std::abs(a - b) <= 1e-12 + 1e-9 * std::max(std::abs(a), std::abs(b)); }

bool same_cell(const std::string& got, const std::string& want) {
  const auto a = as_number(got), b = as_number(want);
  return a && b ? close(*a, *b) : got == want;
}

/// The first difference between two CSV texts, "" when they agree (a `seconds` column is not compared).
std::string csv_difference(const std::string& got, const std::string& want) {
  const auto got_rows = lines(got), want_rows = lines(want);
  if (got_rows.size() != want_rows.size())
    return std::to_string(got_rows.size()) + " rows, golden " + std::to_string(want_rows.size());
  const auto header = wsmoe_test::split(want_rows.at(0));
  for (std::size_t r = 0; r < want_rows.size(); ++r) {
    const auto a = wsmoe_test::split(got_rows[r]), b = wsmoe_test::split(want_rows[r]);
    if (a.size() != b.size()) return "row " + std::to_string(r) + ": " + got_rows[r] + " | golden " + want_rows[r];
    for (std::size_t c = 0; c < b.size(); ++c) {
      if (r > 0 && c < header.size() && header[c] == "seconds") continue;
      if (!same_cell(a[c], b[c])) return "row " + std::to_string(r) + " column " + header.at(c) + ": " + a[c] + " | golden " + b[c];
    }
  }
  return "";
}

/// The first difference between two JSON values, "" when they agree.
std::string json_difference(const json& got, const json& want, const std::string& path) {
  if (got.is_number() && want.is_number())
    return close(got.get<double>(), want.get<double>()) ? "" : path + ": " + got.dump() + " | golden " + want.dump();
  if (got.type() != want.type()) return path + ": " + got.dump() + " | golden " + want.dump();
  if (got.is_object()) {
    for (const auto& [key, value] : want.items()) {
      if (!got.contains(key)) return path + "." + key + " is missing";
      if (auto d = json_difference(got[key], value, path + "." + key); !d.empty()) return d;
    }
    for (const auto& [key, value] : got.items())
      if (!want.contains(key)) return path + "." + key + " is not in the golden file";
    return "";
  }
  if (got.is_array()) {
    if (got.size() != want.size()) return path + ": " + std::to_string(got.size()) + " items, golden " + std::to_string(want.size());
    for (std::size_t i = 0; i < got.size(); ++i)
      if (auto d = json_difference(got[i], want[i], path + "[" + std::to_string(i) + "]"); !d.empty()) return d;
    return "";
  }
  return got == want ? "" : path + ": " + got.dump() + " | golden " + want.dump();
}

json without_build(json document) {
  document.erase("version");
  document.erase("commit");
  return document;
}

/// Every file under `golden` has its twin under `got`, and no other file is there.
void check_folder(const std::filesystem::path& got, const std::filesystem::path& golden) {
  CHECK(wsmoe_test::files_under(got) == wsmoe_test::files_under(golden));
  for (const std::string& name : wsmoe_test::files_under(golden)) {
    CAPTURE(name);
    const std::string a = slurp(got / name), b = slurp(golden / name);
    std::string difference;
    if (name.ends_with(".csv")) {
      difference = csv_difference(a, b);
    } else if (name.ends_with(".json")) {
      const bool config = std::filesystem::path(name).filename() == "config.json";
      difference = config ? json_difference(without_build(json::parse(a)), without_build(json::parse(b)), "")
                          : json_difference(json::parse(a), json::parse(b), "");
    } else {
      difference = a == b ? "" : "the text differs";
    }
    CHECK_MESSAGE(difference.empty(), difference);
  }
}

}  // namespace

TEST_CASE("wsmoe run writes the golden files for each golden config") {
  for (const auto& entry : std::filesystem::directory_iterator(kGolden / "configs")) {
    const std::string name = entry.path().stem().string();
    CAPTURE(name);
    const TempDir out("golden-" + name);
    const auto result = run_wsmoe("run --config " + entry.path().string() + " --out " + out / "run");
    REQUIRE_MESSAGE(result.status == 0, result.err);
    check_folder(out.path() / "run", kGolden / "outputs" / name);
  }
}

TEST_CASE("wsmoe sweep writes the golden sweep") {
  const TempDir out("golden-sweep");
  const auto result = run_wsmoe("sweep --config " + (kGolden / "sweep-base.json").string() + " --grid " +
                                (kGolden / "sweep-grid.json").string() + " --out " + out / "sweep");
  REQUIRE_MESSAGE(result.status == 0, result.err);
  check_folder(out.path() / "sweep", kGolden / "outputs" / "sweep");
}

TEST_CASE("wsmoe reproduce prints the golden report and writes each preset's golden config.json") {
  const TempDir out("golden-reproduce");
  const auto result = run_wsmoe("reproduce --table all --out " + out / "reproduce");
  REQUIRE_MESSAGE(result.status == 0, result.err);
  const auto got = lines(result.out), want = lines(slurp(kGolden / "reproduce.txt"));
  REQUIRE(got.size() == want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    if (unstable_report_line(want[i])) continue;
    CHECK(got[i] == want[i]);
  }
  for (const auto& entry : std::filesystem::directory_iterator(kGolden / "presets")) {
    CAPTURE(entry.path().string());
    const auto written = out.path() / "reproduce" / entry.path().stem() / "config.json";
    const std::string difference =
        json_difference(without_build(json::parse(slurp(written))), without_build(json::parse(slurp(entry.path()))), "");
    CHECK_MESSAGE(difference.empty(), difference);
  }
}
