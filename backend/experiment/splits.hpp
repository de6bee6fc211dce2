#pragma once
/// Day splits (DESIGN.md §6): `contiguous` sorts along `split_column` and cuts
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

DaySplit split_days(const Data& train, int days, SplitMode mode, int split_column, std::uint64_t seed);

}  // namespace wsmoe
