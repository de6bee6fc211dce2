#pragma once
/// Day splits (docs/design.md §6): `contiguous` sorts along `split_column` and cuts
/// into `days` consecutive blocks, so each day is a different region;
/// `random` cuts a random permutation (from the trial's seed). When N is not
/// a multiple of days, the first N mod days days get one sample more.
/// `column` makes each distinct value of the rows' day column one day, in ascending order.
#include <cstdint>
#include <vector>

#include "core/types.hpp"
#include "experiment/config.hpp"

namespace wsmoe {

struct DaySplit {
  std::vector<Data> days;
  /// For each day, [min, max] of the split column over its samples (for retention without a day column).
  std::vector<std::pair<double, double>> ranges;
  /// `column`: each day's value of the day column, ascending; empty for the other modes.
  std::vector<double> values;
};

/// Deals `train` into `days` days. Contiguous: a stable sort along `split_column` (ties keep
/// their row order), so each day's samples are in ascending order. Random: the permutation of
/// Rng(seed ^ 0x9E3779B97F4A7C15) (a stream apart from the trial's other draws), so each
/// day's samples are in that order. Column: day d holds the rows whose `row_days` value is the
/// d-th smallest distinct one, in row order. Throws std::invalid_argument when days < 1, days > N,
/// split_column is not an input column (it gives the ranges in every mode), or, for column, when
/// `row_days` does not give each row's day or `days` is not the number of distinct values.
DaySplit split_days(const Data& train, int days, SplitMode mode, int split_column, std::uint64_t seed,
                    const std::vector<double>& row_days = {});

}  // namespace wsmoe
