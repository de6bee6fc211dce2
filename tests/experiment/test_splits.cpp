// Day splits: block sizes, contiguous order along the split column, ranges, seeded random splits.
#include <doctest/doctest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "experiment/splits.hpp"

using namespace wsmoe;

namespace {

/// N samples with two inputs: column 0 a scrambled 0..N-1 (13 is coprime with the N used
/// here), column 1 = −column 0; the target is the row index, to follow rows through a split.
Data scrambled(int n) {
  Data data;
  data.inputs.resize(n, 2);
  data.targets.resize(n, 1);
  for (int i = 0; i < n; ++i) {
    data.inputs(i, 0) = (13 * i) % n;
    data.inputs(i, 1) = -data.inputs(i, 0);
    data.targets(i, 0) = i;
  }
  return data;
}

std::vector<int> sizes(const DaySplit& split) {
  std::vector<int> out;
  for (const Data& day : split.days) out.push_back(static_cast<int>(day.size()));
  return out;
}

/// The row indices (targets) of all days in order.
std::vector<int> rows_in_order(const DaySplit& split) {
  std::vector<int> rows;
  for (const Data& day : split.days)
    for (Eigen::Index n = 0; n < day.size(); ++n) rows.push_back(static_cast<int>(day.targets(n, 0)));
  return rows;
}

std::string invalid_argument_message(const Data& data, int days, int split_column) {
  try {
    split_days(data, days, SplitMode::contiguous, split_column, 1);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the first N mod days days get one sample more") {
  for (const SplitMode mode : {SplitMode::contiguous, SplitMode::random}) {
    CHECK(sizes(split_days(scrambled(10), 3, mode, 0, 1)) == std::vector<int>{4, 3, 3});
    CHECK(sizes(split_days(scrambled(11), 3, mode, 0, 1)) == std::vector<int>{4, 4, 3});
    CHECK(sizes(split_days(scrambled(12), 3, mode, 0, 1)) == std::vector<int>{4, 4, 4});
    CHECK(sizes(split_days(scrambled(10), 1, mode, 0, 1)) == std::vector<int>{10});
    CHECK(sizes(split_days(scrambled(4), 4, mode, 0, 1)) == std::vector<int>{1, 1, 1, 1});
    CHECK(sizes(split_days(scrambled(23), 5, mode, 0, 1)) == std::vector<int>{5, 5, 5, 4, 4});
  }
}

TEST_CASE("contiguous days are consecutive blocks along the split column") {
  const Data data = scrambled(10);
  const DaySplit split = split_days(data, 3, SplitMode::contiguous, 0, 1);
  REQUIRE(split.days.size() == 3);
  std::vector<double> along;
  for (const Data& day : split.days)
    for (Eigen::Index n = 0; n < day.size(); ++n) along.push_back(day.inputs(n, 0));
  CHECK(along == std::vector<double>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
  // Rows travel whole: inputs and targets stay together.
  for (const Data& day : split.days)
    for (Eigen::Index n = 0; n < day.size(); ++n) {
      const auto row = static_cast<Eigen::Index>(day.targets(n, 0));
      CHECK(day.inputs(n, 0) == data.inputs(row, 0));
      CHECK(day.inputs(n, 1) == data.inputs(row, 1));
    }
  // Split along column 1 (= −column 0) the order reverses.
  const DaySplit reversed = split_days(data, 3, SplitMode::contiguous, 1, 1);
  CHECK(reversed.days[0].inputs(0, 0) == 9.0);
  CHECK(reversed.days[2].inputs(2, 0) == 0.0);
}

TEST_CASE("contiguous sorting is stable: equal split values keep their row order") {
  Data data;
  data.inputs.resize(6, 1);
  data.targets.resize(6, 1);
  data.inputs << 2, 1, 2, 1, 2, 1;
  data.targets << 0, 1, 2, 3, 4, 5;
  const DaySplit split = split_days(data, 2, SplitMode::contiguous, 0, 1);
  CHECK(rows_in_order(split) == std::vector<int>{1, 3, 5, 0, 2, 4});
  // The seed does not matter for a contiguous split.
  CHECK(rows_in_order(split_days(data, 2, SplitMode::contiguous, 0, 99)) == rows_in_order(split));
}

TEST_CASE("ranges are the min and max of the split column in each day") {
  const Data data = scrambled(10);
  const DaySplit contiguous = split_days(data, 3, SplitMode::contiguous, 0, 1);
  REQUIRE(contiguous.ranges.size() == 3);
  CHECK(contiguous.ranges[0] == std::pair{0.0, 3.0});
  CHECK(contiguous.ranges[1] == std::pair{4.0, 6.0});
  CHECK(contiguous.ranges[2] == std::pair{7.0, 9.0});
  const DaySplit along_second = split_days(data, 2, SplitMode::contiguous, 1, 1);
  CHECK(along_second.ranges[0] == std::pair{-9.0, -5.0});
  CHECK(along_second.ranges[1] == std::pair{-4.0, 0.0});

  const DaySplit random = split_days(data, 3, SplitMode::random, 1, 7);
  REQUIRE(random.ranges.size() == 3);
  for (std::size_t d = 0; d < 3; ++d) {
    CHECK(random.ranges[d].first == random.days[d].inputs.col(1).minCoeff());
    CHECK(random.ranges[d].second == random.days[d].inputs.col(1).maxCoeff());
  }
}

TEST_CASE("a random split is a seeded permutation dealt into blocks") {
  const Data data = scrambled(100);
  const DaySplit a = split_days(data, 4, SplitMode::random, 0, 42);
  const DaySplit b = split_days(data, 4, SplitMode::random, 0, 42);
  const DaySplit c = split_days(data, 4, SplitMode::random, 0, 43);
  CHECK(rows_in_order(a) == rows_in_order(b));
  CHECK(rows_in_order(a) != rows_in_order(c));
  // Every row exactly once.
  std::vector<int> rows = rows_in_order(a);
  std::sort(rows.begin(), rows.end());
  std::vector<int> all(100);
  for (int i = 0; i < 100; ++i) all[static_cast<std::size_t>(i)] = i;
  CHECK(rows == all);
  // The documented stream: the permutation of Rng(seed ^ 0x9E3779B97F4A7C15).
  CHECK(rows_in_order(a) == Rng(42 ^ 0x9E3779B97F4A7C15ULL).permutation(100));
  CHECK(rows_in_order(a) != Rng(42).permutation(100));
  // Days are not regions: the first day spans most of the range.
  CHECK(a.ranges[0].second - a.ranges[0].first > 50.0);
}

TEST_CASE("bad days or split_column are invalid arguments naming them") {
  const Data data = scrambled(5);
  CHECK(invalid_argument_message(data, 6, 0).find("days") != std::string::npos);
  CHECK(invalid_argument_message(data, 0, 0).find("days") != std::string::npos);
  CHECK(invalid_argument_message(data, 5, 0).empty());
  CHECK(invalid_argument_message(data, 2, 2).find("split_column") != std::string::npos);
  CHECK(invalid_argument_message(data, 2, -1).find("split_column") != std::string::npos);
  CHECK_THROWS_AS(split_days(data, 2, SplitMode::random, 2, 1), std::invalid_argument);
}
