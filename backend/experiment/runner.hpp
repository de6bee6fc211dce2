#pragma once
/// The deterministic trial runner (docs/design.md §6): `trials` independent trials
/// with seeds seed…seed+trials−1, in parallel with OpenMP across trials (a single trial, or a
/// run with one thread per trial, runs its large EM passes on `threads` threads instead).
/// Each trial owns its data and random generators and writes only its own
/// result, so results are bitwise identical for any thread count.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/learner.hpp"
#include "experiment/continual_metrics.hpp"
#include "experiment/config.hpp"
#include "experiment/dataset.hpp"
#include "experiment/model_json.hpp"
#include "experiment/splits.hpp"
#include "experiment/standardize.hpp"

namespace wsmoe {

/// A row of curves.csv.
struct CurveRow {
  int trial = 0;
  int step = 0;  ///< per-trial counter from 0
  CurvePoint point;
};

/// A per-cycle model of a night (wsmoe run --snapshots).
struct SnapshotRecord {
  int trial = 0;
  int day = 1;
  int cycle = 1;
  bool after = false;
  Model model;
  Vector epsilon;
  int accepted = -1;
};

struct TrialResult {
  int trial = 0;
  std::uint64_t seed = 0;
  int model_size = 0;
  Evaluation evaluation;  ///< on the test set, original units
  ContinualFigures continual;  ///< from `retention` and `predictions` (continual_metrics.hpp)
  double seconds = 0.0;
  Model model;
  std::optional<Standardizer> standardizer;
  OnlineOptions online;  ///< what the trial learned with, its "auto" values resolved (auto_values.hpp)
  std::vector<CurveRow> curves;
  std::vector<RetentionRow> retention;
  std::vector<SnapshotRecord> snapshots;
  Data test;           ///< the trial's test set (original units)
  TestSet test_set = TestSet::given;  ///< which points `test` is
  Matrix predictions;  ///< the model's predictions on test.inputs
};

/// The per-configuration figures of §6 (summary.csv).
struct Summary {
  std::string dataset;
  std::string test_set;  ///< which points the metrics are on (TestSet's name)
  std::string method;
  int days = 1;
  bool bounds = true;
  double splitting_threshold = 0.0;
  int trials = 0;
  double model_size_avg = 0.0;
  double ll_best = 0.0, ll_avg = 0.0, ll_std = 0.0;        ///< best = max
  double rmse_best = 0.0, rmse_avg = 0.0, rmse_std = 0.0;  ///< best = min
  double mse_best = 0.0, mse_avg = 0.0, mse_std = 0.0;     ///< best = min
  double seconds = 0.0;
  /// Means over the trials where the figure is defined (continual_metrics.hpp); nullopt where none is.
  std::optional<double> bwt_avg, bwt_rel_avg, learning_avg, nmse_avg, nmse_max_avg;
};

struct RunResult {
  RunConfig config;
  std::string dataset_name;
  std::vector<std::string> input_names, output_names;
  std::vector<TrialResult> trials;
  Summary summary;
  int best_trial = 0;  ///< lowest RMSE, lowest index on ties
};

/// Receives progress from the trials. Called from the trials' threads: implementations must be thread-safe.
class RunListener {
 public:
  virtual ~RunListener() = default;
  virtual void on_trial_started(int /*trial*/) {}
  /// The statistics trial `trial`'s model works in (none: the data's own units), what its models predict
  /// through, and the online values it learns with ("auto" ones resolved); once known and before the
  /// trial's first curve point.
  virtual void on_trial_prepared(int /*trial*/, const std::optional<Standardizer>& /*standardizer*/,
                                 const OnlineOptions& /*online*/) {}
  virtual void on_phase(int /*trial*/, int /*day*/, Phase /*phase*/) {}
  virtual void on_curve(const CurveRow& /*row*/, const Model& /*model*/) {}
  virtual void on_day_done(int /*trial*/, int /*day*/, const Model& /*model*/) {}
  virtual void on_trial_finished(const TrialResult& /*result*/) {}
  [[nodiscard]] virtual bool stop_requested() const { return false; }
};

struct RunOptions {
  bool snapshots = false;
  DatasetLookup lookup;                   ///< uploaded datasets (server); empty for the CLI
  std::optional<SavedModel> init_model;   ///< resolved init_model
  RunListener* listener = nullptr;
};

/// A trial whose model or figures became NaN or infinite: the run cannot go on (the CLI exits 1, a
/// server run ends `failed` with this message). what() names the trial, day, phase and what broke.
class NumericalFault : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What of `model` is not finite ("expert 3's beta"), or nothing when every parameter is finite.
std::optional<std::string> non_finite_part(const Model& model);

/// Checks that a trial's data fits the config (split_column, days ≤ N, em.experts ≤ N; split: column
/// needs a day column, and a `days` it has must be its number of distinct values) and the init_model,
/// when given, the data's inputs and outputs; throws ConfigError. Days left to the data pass.
void check_data_fits(const RunConfig& config, const TrialData& data, const Model* init_model = nullptr);

/// `config` with `days` left to the data (split: column without days) set to the number of distinct
/// day values of `data`'s training rows; any other config unchanged. Throws ConfigError on
/// dataset.day_column when there are more than ConfigLimits::max_days.
RunConfig with_data_days(RunConfig config, const TrialData& data);

/// The config a run runs: with days left to the data, with_data_days of trial 0's data (loaded, and
/// checked with check_data_fits); any other config as it is, without reading its data. Throws as
/// load_trial_data and check_data_fits do. Trials resolve their own data's days too, so run_experiment
/// needs no resolved config; what resolving first gives is the number of days before the run starts.
RunConfig resolve_days(const RunConfig& config, const DatasetLookup& lookup);

/// Number of days a config runs (em: 1; 0 while they are left to the data).
int effective_days(const RunConfig& config);

/// What a trial learns with, fixed at its start from what it has seen then, its first day (all of the
/// training data for method em, whose one day it is): the statistics its model works in (that day's z-scores
/// under `standardize`; a continued run keeps its model's) and the config with its "auto" online values
/// resolved on that day (a continued run keeps its model's too). `wsmoe run`'s trials and the Python module's
/// estimator start alike through start_trial.
struct TrialStart {
  std::optional<Standardizer> standardizer;
  RunConfig learned;           ///< the config, its `online` resolved (auto_values.hpp)
  std::uint64_t learner_seed;  ///< seeds the learner (or fit_em): the day's order, new experts, the holdout

  [[nodiscard]] const Standardizer* statistics() const { return standardizer ? &*standardizer : nullptr; }
  /// `data` in the units the model learns in.
  [[nodiscard]] Data to_model_units(const Data& data) const;
};

/// The start of a trial whose seed is `trial_seed` (the run's seed + the trial's index), first day
/// `first_day` (original units) and continued model `init_model` (null: a fresh one).
TrialStart start_trial(const RunConfig& config, std::uint64_t trial_seed, const Data& first_day,
                       const SavedModel* init_model);

/// The days a trial with seed `trial_seed` deals its training data `train` into (splits.hpp), by the
/// config's days, split and split_column; `train_days` are the rows' day values for `split: column`.
DaySplit split_trial_days(const RunConfig& config, const Data& train, std::uint64_t trial_seed,
                          const std::vector<double>& train_days);

/// Runs every trial; the result's config has the days its data gave (with_data_days of trial 0's data).
/// Throws ConfigError / CsvError for bad input, Cancelled when the listener stops it,
/// NumericalFault when a trial's model or figures stop being finite (nothing non-finite reaches the
/// listener or the result).
RunResult run_experiment(const RunConfig& config, const RunOptions& options);

/// One run of run_experiments.
struct RunJob {
  RunConfig config;
  RunOptions options;
};

/// Runs several configurations' trials in one pool: every (run, trial) pair is a unit of work, handed
/// out in order (runs in order, each run's trials in order) to `threads` threads (0: all cores;
/// each job's config.threads is not used), so that many short runs keep every thread busy where one
/// run at a time would wait for its slowest trial. Each result is run_experiment's for its job, bitwise
/// (a trial does not depend on the thread that runs it), except `seconds`: the wall time from the
/// start of the pool until the run's last trial ended. Throws the first error in that order.
std::vector<RunResult> run_experiments(const std::vector<RunJob>& jobs, int threads);

/// Aggregates trials as §6 defines (population std; best per column).
Summary summarize(const RunConfig& config, const std::string& dataset_name, const std::vector<TrialResult>& trials,
                  double seconds);

/// Index of the trial with the lowest RMSE (lowest index on ties).
int best_trial(const std::vector<TrialResult>& trials);

}  // namespace wsmoe
