// wsmoe reproduce: a short run in which each verdict follows from the figures printed with it.
#include <doctest/doctest.h>

#include <regex>

#include "cli/cli_harness.hpp"

using wsmoe_test::run_wsmoe;

namespace {

/// The claim's line and the figures line under it.
std::pair<std::string, std::string> claim(const std::string& out, int number) {
  const std::string key = "  " + std::to_string(number) + ". [";
  const auto at = out.find(key);
  REQUIRE_MESSAGE(at != std::string::npos, "claim ", number, " missing");
  const auto end = out.find('\n', at);
  const auto figures_end = out.find('\n', end + 1);
  return {out.substr(at, end - at), out.substr(end + 1, figures_end - end - 1)};
}

std::vector<double> numbers(const std::string& text) {
  std::vector<double> out;
  const std::regex number(R"(-?\d+(\.\d+)?(e[-+]?\d+)?)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number); it != std::sregex_iterator(); ++it)
    out.push_back(std::stod(it->str()));
  return out;
}

bool held(const std::string& line) { return line.find("[held") != std::string::npos; }

}  // namespace

TEST_CASE("reproduce prints tables beside the thesis and verdicts that follow from their figures") {
  const auto result = run_wsmoe("reproduce --table 6.1 --trials 2 --threads 1");
  REQUIRE_MESSAGE(result.status == 0, result.err);
  CHECK(result.out.find("Table 6.1") != std::string::npos);
  CHECK(result.out.find("Online, 1 epoch, threshold 1e-50") != std::string::npos);
  CHECK(result.out.find("72.43") != std::string::npos);  // the thesis' figure beside ours
  const auto [line1, figures1] = claim(result.out, 1);
  const auto sizes = numbers(figures1);
  REQUIRE(sizes.size() == 3);
  CHECK(held(line1) == (sizes[0] >= sizes[1] && sizes[1] >= sizes[2]));
  // Claims whose tables did not run are marked so.
  CHECK(claim(result.out, 3).first.find("not run") != std::string::npos);
  CHECK(result.out.find("Total time") != std::string::npos);
}

TEST_CASE("reproduce decides claims 4, 5 and 7 from the printed wake-sleep figures") {
  const auto result = run_wsmoe("reproduce --table 6.4 --trials 2");
  REQUIRE_MESSAGE(result.status == 0, result.err);
  const auto [line4, figures4] = claim(result.out, 4);
  const std::regex pattern(R"(1 day ([\d.]+), 4 days ([\d.]+) \(ratio [\d.]+\), 4 days bounds off ([\d.]+))");
  std::smatch m;
  REQUIRE(std::regex_search(figures4, m, pattern));
  const double one = std::stod(m[1]), four = std::stod(m[2]), off = std::stod(m[3]);
  CHECK(held(line4) == (four <= 1.5 * one && off > four));
  const auto [line5, figures5] = claim(result.out, 5);
  const std::regex sizes(R"(size 1 day ([\d.]+), 10 days ([\d.]+))");
  REQUIRE(std::regex_search(figures5, m, sizes));
  CHECK(held(line5) == (std::stod(m[2]) < std::stod(m[1])));
  // Claim 7 is claim 5 and more for the default profile's rows, which the table prints as ours.
  CHECK(result.out.find("Wake-sleep, 10 days, default profile") != std::string::npos);
  CHECK(result.out.find("(improved algorithm; not in the thesis)") != std::string::npos);
  const auto [line7, figures7] = claim(result.out, 7);
  const std::regex figures(
      R"(size 1 day ([\d.]+), 10 days ([\d.]+); avg RMSE 10 days ([\d.]+), online-only ([\d.]+), 1 day ([\d.]+))");
  REQUIRE(std::regex_search(figures7, m, figures));
  const double size1 = std::stod(m[1]), size10 = std::stod(m[2]), rmse10 = std::stod(m[3]),
               online10 = std::stod(m[4]), rmse1 = std::stod(m[5]);
  CHECK(held(line7) == (size10 < size1 && rmse10 <= online10 && rmse10 <= 1.1 * rmse1));
}
