#pragma once
/// `wsmoe reproduce`: the thesis' tables with our figures beside the
/// published ones, and the six claims of docs/design.md §7, each decided by its
/// stated rule from the figures printed with it.
#include <string>
#include <vector>

#include "experiment/presets.hpp"
#include "experiment/runner.hpp"

namespace wsmoe {

struct ReproducedRow {
  Preset preset;
  Summary summary;
};

struct ClaimVerdict {
  int number = 0;
  std::string statement;
  bool evaluated = false;  ///< false when the tables it needs were not run
  bool held = false;
  std::string figures;     ///< the figures that decide it
};

/// The run config of a preset with `trials` trials on `threads` threads (0 = all cores), as `wsmoe reproduce` runs it.
RunConfig preset_config(const Preset& preset, int trials, int threads);
/// A job of run_experiments per preset (preset_config); and the number of trial-days jobs learn between
/// them (Σ trials × days), for a progress display.
std::vector<RunJob> preset_jobs(const std::vector<Preset>& presets, int trials, int threads);
int trial_days(const std::vector<RunJob>& jobs);

/// Claims 1–6 from the rows that were run (a claim whose presets are missing is not evaluated).
std::vector<ClaimVerdict> evaluate_claims(const std::vector<ReproducedRow>& rows);

/// The rows grouped by table, ours beside the thesis'.
std::string format_tables(const std::vector<ReproducedRow>& rows);
std::string format_claims(const std::vector<ClaimVerdict>& claims);

}  // namespace wsmoe
