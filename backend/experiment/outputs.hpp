#pragma once
/// The output files of docs/experiments.md, as text, and writing them to a folder.
/// Identical for the same config and seed apart from the `seconds` columns. Every CSV through CsvWriter.
///   summary.csv     the columns of summary_fields()
///   trials.csv      the columns of trial_fields()
///   curves.csv      trial, step, day, phase, iteration, model_size, ll, rmse, accepted, then the validate
///                   rows' figures of validation_columns() (curve_fields.hpp)
///   retention.csv   trial, after_day, region_day, rmse (R[after_day][region_day], continual_metrics.hpp)
///   output_errors.csv trial, output, rmse, nmse: each output's test RMSE and normalised MSE (empty when the
///                   output's test targets do not vary)
///   predictions.csv the test inputs, targets and the best trial's predictions (pred_<target>)
///   model.json      the best trial's final model
///   config.json     {"config": resolved config, "version", "commit"}
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/number_text.hpp"
#include "experiment/runner.hpp"
#include "experiment/summary_fields.hpp"

namespace wsmoe {

std::string summary_csv(const std::vector<Summary>& rows);
std::string trials_csv(const RunResult& run);
std::string curves_csv(const RunResult& run);
std::string retention_csv(const RunResult& run);
std::string predictions_csv(const RunResult& run);
std::string output_errors_csv(const RunResult& run);
nlohmann::json best_model_json(const RunResult& run);
nlohmann::json config_file_json(const RunConfig& config);
nlohmann::json snapshot_json(const SnapshotRecord& snapshot, const TrialResult& trial);
/// snapshots/trial-T-day-D-cycle-C-before.json / -after.json
std::string snapshot_file_name(const SnapshotRecord& snapshot);

/// The names of the run files, in the order they are listed.
const std::vector<std::string>& run_file_names();
/// The contents of one run file by name ("summary.csv", …); throws std::out_of_range for another name.
std::string run_file(const RunResult& run, const std::string& name);

/// Writes `contents` to `path` through a temporary file, fsync and a rename, so that neither a crash nor a
/// power cut leaves half a file: `path` holds the old contents or the new ones.
void write_file_atomically(const std::string& path, const std::string& contents);
/// Files as (path relative to an output folder, contents).
using OutputFiles = std::vector<std::pair<std::string, std::string>>;
/// Every run file in run_file_names() order, then snapshots/… when the run has them.
OutputFiles run_output_files(const RunResult& run);
/// Writes `files` into `directory` (creating it and any subfolder), each atomically.
void write_output_files(const std::string& directory, const OutputFiles& files);
/// Writes every run file (and snapshots, when the run has them) into `directory`, creating it:
/// write_output_files(directory, run_output_files(run)).
void write_run_outputs(const std::string& directory, const RunResult& run);

}  // namespace wsmoe
