#include "experiment/splits.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

#include "core/rng.hpp"
#include "experiment/dataset.hpp"

namespace wsmoe {
namespace {

/// The random split draws its permutation from Rng(seed ^ kRandomSplitSalt), so that it is
/// not the same stream as the trial's other draws from Rng(seed) (the sine sample, the
/// held-out test rows). The constant is the 64-bit golden-ratio increment of splitmix64.
constexpr std::uint64_t kRandomSplitSalt = 0x9E3779B97F4A7C15ULL;

/// The order in which the samples are dealt into days.
std::vector<int> day_order(const Data& train, SplitMode mode, int split_column, std::uint64_t seed) {
  const auto n = static_cast<int>(train.size());
  if (mode == SplitMode::random) return Rng(seed ^ kRandomSplitSalt).permutation(n);
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  const auto column = train.inputs.col(split_column);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return column(a) < column(b); });
  return order;
}

}  // namespace

DaySplit split_days(const Data& train, int days, SplitMode mode, int split_column, std::uint64_t seed,
                    const std::vector<double>& row_days) {
  const auto n = static_cast<int>(train.size());
  if (days < 1) throw std::invalid_argument("days must be at least 1, got " + std::to_string(days));
  if (days > n)
    throw std::invalid_argument("days (" + std::to_string(days) + ") exceeds the number of training samples (" +
                                std::to_string(n) + ")");
  if (split_column < 0 || split_column >= train.input_dim())
    throw std::invalid_argument("split_column " + std::to_string(split_column) + " is out of range: the data has " +
                                std::to_string(train.input_dim()) + " input columns");

  // Each day's rows, in the order the day presents them.
  std::vector<std::vector<int>> day_rows;
  DaySplit split;
  if (mode == SplitMode::column) {
    if (row_days.size() != static_cast<std::size_t>(n))
      throw std::invalid_argument("split column: " + std::to_string(row_days.size()) + " day values for " +
                                  std::to_string(n) + " training samples");
    day_rows = rows_by_day(row_days);
    if (static_cast<int>(day_rows.size()) != days)
      throw std::invalid_argument("split column: days is " + std::to_string(days) + ", the day column has " +
                                  std::to_string(day_rows.size()) + " distinct values");
    split.values = distinct_days(row_days);
  } else {
    const std::vector<int> order = day_order(train, mode, split_column, seed);
    auto begin = order.begin();
    for (int d = 0; d < days; ++d) {
      const int size = n / days + (d < n % days ? 1 : 0);  // the first N mod days days get one more
      day_rows.emplace_back(begin, begin + size);
      begin += size;
    }
  }
  split.days.reserve(static_cast<std::size_t>(days));
  split.ranges.reserve(static_cast<std::size_t>(days));
  for (const std::vector<int>& rows : day_rows) {
    Data day = select_rows(train, rows);
    const auto column = day.inputs.col(split_column);
    split.ranges.emplace_back(column.minCoeff(), column.maxCoeff());
    split.days.push_back(std::move(day));
  }
  return split;
}

}  // namespace wsmoe
