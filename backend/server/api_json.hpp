#pragma once
/// The JSON shapes of the REST API and of the event stream (docs/api.md):
/// curve points, progress, run records, results and datasets. Figures that are
/// not finite are written as number_to_json writes them: "nan", "inf", "-inf".
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/runner.hpp"
#include "experiment/sweep.hpp"
#include "server/store.hpp"

namespace wsmoe::server {

/// A running trial's position.
struct TrialProgress {
  int trial = 0;
  int day = 1;
  std::string phase = "starting";  ///< a curve phase once the trial has one
};

/// Progress: the fraction of trials × days done, and each running trial's day and phase.
struct Progress {
  double fraction = 0.0;
  std::vector<TrialProgress> trials;
};

/// {seq, trial, step, day, phase, iteration, model_size, ll, rmse, accepted, then validation_columns()'s
/// fields (curve_fields.hpp)}; accepted and those fields are null off validate rows.
nlohmann::json curve_to_json(const CurveRecord& point);
/// {fraction, trials: [{trial, day, phase}]}
nlohmann::json progress_to_json(const Progress& progress);
/// {"summary": summary_to_json, "best_trial", "trials": [trial_to_json…]}: what a finished run records.
nlohmann::json results_to_json(const RunResult& run);
/// A status event's data: {id, status, error}; error is null unless the run failed.
nlohmann::json status_to_json(std::int64_t id, RunStatus status, const std::string& error);
/// GET /api/runs/{id}: id, status, config, created/started/finished (null until then), progress,
/// error (null unless failed), retry_of, sweep ({id, cell} for a sweep's cell, else null), and once
/// finished summary, best_trial and trials.
nlohmann::json run_to_json(const RunRecord& run, const Progress& progress);
/// What a sweep's JSON is made of.
struct SweepView {
  const SweepRecord& sweep;
  const SweepSpec& spec;              ///< sweep.spec parsed
  const nlohmann::ordered_json& body; ///< sweep.spec as JSON
  const std::vector<RunRecord>& cells;   ///< in cell order
  const std::vector<double>& fractions;  ///< each cell's progress
};
/// GET /api/sweeps/{id}: id, status (sweep_status), created, started (when its first cell started) and
/// finished (when its last cell ended, once all have; null until then), spec (the POST body), kind,
/// keys (the varied key paths in the spec's order), rank (the metric) and rank_order (ascending or
/// descending), parameters ([{key, values}] of a grid, [{key, range}] of a random search), progress
/// {fraction, cells, queued, running, finished, failed, cancelled, interrupted}, best (the best finished
/// cell: {cell, run, value}; null before one finished) and, `with_cells`, cells [{cell, run, status,
/// values: {key: value}, progress, error, summary}] and ranked (the finished cells, best first).
/// GET /api/sweeps lists them without cells and ranked.
nlohmann::json sweep_to_json(const SweepView& view, bool with_cells);
/// An uploaded dataset's description: {name, builtin: false, outputs, rows, columns, bytes, created,
/// day_column (null when it has none)}.
nlohmann::json dataset_to_json(const DatasetRecord& dataset);

}  // namespace wsmoe::server
