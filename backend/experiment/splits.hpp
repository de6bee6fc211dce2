#pragma once
/// Day splits (docs/design.md §6): `contiguous` sorts along `split_column` and cuts
/// into `days` consecutive blocks, so each day is a different region;
/// `random` cuts a random permutation (from the trial's seed). When N is not
/// a multiple of days, the first N mod days days get one sample more.
#include <cstdint>
#include <vector>

#include "core/types.hpp"
#include "experiment/config.hpp"

namespace wsmoe {

struct DaySplit {
  std::vector<Data> days;
  /// For each day, [min, max] of the split column over its samples (for retention).
  std::vector<std::pair<double, double>> ranges;
};

/// Deals `train` into `days` days. Contiguous: a stable sort along `split_column` (ties keep
/// their row order), so each day's samples are in ascending order. Random: the permutation of
/// Rng(seed ^ 0x9E3779B97F4A7C15) (a stream apart from the trial's other draws), so each
/// day's samples are in that order. Throws std::invalid_argument when days < 1, days > N or
/// split_column is not an input column (it gives the ranges in both modes).
DaySplit split_days(const Data& train, int days, SplitMode mode, int split_column, std::uint64_t seed);

}  // namespace wsmoe
