#include "experiment/runner.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>

#include "core/row_figures_cache.hpp"
#include "experiment/auto_values.hpp"
#include "experiment/config_json.hpp"
#include "experiment/outputs.hpp"
#include "experiment/splits.hpp"

#ifdef WSMOE_HAVE_OPENMP
#include <omp.h>
#endif

namespace wsmoe {
namespace {

/// An independent seed for one use (`stream`) of a trial's seed, so that the
/// data, the split and the learner never share a random sequence.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
constexpr std::uint64_t kLearnerStream = 1;
constexpr std::uint64_t kSplitStream = 2;

/// Whether every coefficient is finite: an exponent of all ones is an infinity or a NaN. The answers are
/// ORed rather than tested one by one (as Eigen's allFinite does), so the loop has no branch and vectorises;
/// non_finite_part runs it over the whole model after every EM iteration.
template <typename Dense>
bool all_finite(const Dense& values) {
  constexpr std::uint64_t exponent = 0x7ff0000000000000ULL;
  const double* data = values.data();
  std::uint64_t non_finite = 0;
  for (Eigen::Index i = 0; i < values.size(); ++i)
    non_finite |= static_cast<std::uint64_t>((std::bit_cast<std::uint64_t>(data[i]) & exponent) == exponent);
  return non_finite == 0;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// Collects one trial's curves, snapshots and retention and forwards them to the listener.
class TrialObserver final : public Observer {
 public:
  /// `regions`: for each day of the run, the rows of `test` its retention is measured on.
  TrialObserver(TrialResult& result, RunListener* listener, bool snapshots, const Standardizer* standardizer,
                const Data& test, std::vector<std::vector<Eigen::Index>> regions)
      : result_(result),
        listener_(listener),
        snapshots_(snapshots),
        standardizer_(standardizer),
        test_(test),
        regions_(std::move(regions)) {}

  void on_phase(int day, Phase phase) override {
    position_ = "day " + std::to_string(day) + ", " + to_string(phase);
    if (listener_ != nullptr) listener_->on_phase(result_.trial, day, phase);
  }

  /// Where the trial is ("day 2, optimize").
  [[nodiscard]] const std::string& position() const { return position_; }

  void on_curve(const CurvePoint& point, const Model& model) override {
    const std::string where = "day " + std::to_string(point.day) + ", " + to_string(point.phase) + " " +
                              std::to_string(point.iteration);
    check_finite(model, where);
    if (!std::isfinite(point.ll) || !std::isfinite(point.rmse))
      fail(where, "the test log likelihood (" + format_number(point.ll) + ") or RMSE (" + format_number(point.rmse) +
                      ") is not finite");
    const CurveRow row{result_.trial, static_cast<int>(result_.curves.size()), point};
    result_.curves.push_back(row);
    if (listener_ != nullptr) listener_->on_curve(row, model);
  }

  [[nodiscard]] bool wants_snapshots() const override { return snapshots_; }

  void on_snapshot(const Snapshot& s) override {
    result_.snapshots.push_back({result_.trial, s.day, s.cycle, s.after, *s.model, *s.epsilon, s.accepted});
  }

  void on_day_end(int day, const Model& model) override {
    check_finite(model, "the end of day " + std::to_string(day));
    record_retention(day, model);
    if (listener_ != nullptr) listener_->on_day_done(result_.trial, day, model);
  }

  [[nodiscard]] bool stop_requested() const override { return listener_ != nullptr && listener_->stop_requested(); }

  /// Throws NumericalFault "trial T, <where>: <what>; the run cannot go on".
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw NumericalFault("trial " + std::to_string(result_.trial) + ", " + where + ": " + what +
                         "; the run cannot go on");
  }

  void check_finite(const Model& model, const std::string& where) const {
    if (const auto part = non_finite_part(model)) fail(where, *part + " is not finite");
  }

  /// Retention after `day`: the RMSE on the test region of each day the run has learned so far. The
  /// days are numbered as the model counts them: after an init_model of day d0 the run's first is d0+1.
  void record_retention(int day, const Model& model) {
    ++days_learned_;
    const int first_day = day - days_learned_ + 1;
    const int regions = std::min<int>(days_learned_, static_cast<int>(regions_.size()));
    for (int region = 0; region < regions; ++region) {
      const std::vector<Eigen::Index>& rows = regions_[static_cast<std::size_t>(region)];
      if (rows.empty()) continue;
      const int region_day = first_day + region;
      const Matrix inputs = test_.inputs(rows, Eigen::all);
      const Matrix targets = test_.targets(rows, Eigen::all);
      const double mse = mean_squared_error(predict_original(model, standardizer_, inputs), targets);
      if (!std::isfinite(mse))
        fail("the end of day " + std::to_string(day), "the retention RMSE of day " + std::to_string(region_day) +
                                                          "'s region is not finite");
      result_.retention.push_back({result_.trial, day, region_day, std::sqrt(mse)});
    }
  }

 private:
  TrialResult& result_;
  RunListener* listener_;
  bool snapshots_;
  const Standardizer* standardizer_;
  const Data& test_;
  std::vector<std::vector<Eigen::Index>> regions_;
  int days_learned_ = 0;  ///< days this run has ended so far
  std::string position_ = "the start";
};

}  // namespace

std::optional<std::string> non_finite_part(const Model& model) {
  for (int k = 0; k < model.size(); ++k) {
    const Expert& e = model.expert(k);
    const char* part = nullptr;  // the name is built only for a part that fails: this runs after every EM iteration
    if (!std::isfinite(e.alpha)) part = "prior";
    else if (!all_finite(e.gate.mean())) part = "gate mean";
    else if (!all_finite(e.gate.covariance())) part = "gate covariance";
    else if (!all_finite(e.beta)) part = "beta";
    else if (!std::isfinite(e.variance) || !(e.variance > 0.0)) part = "variance";
    else if (!all_finite(e.rls_p) || !std::isfinite(e.rls_denominator)) part = "RLS state";
    else if (!all_finite(e.evidence.gram) || !all_finite(e.evidence.cross) || !std::isfinite(e.evidence.target_energy))
      part = "remembered evidence";
    if (part != nullptr) return "expert " + std::to_string(k) + "'s " + part;
  }
  return std::nullopt;
}

void check_data_fits(const RunConfig& config, const TrialData& data, const Model* init_model) {
  const auto d = data.train.input_dim();
  if (config.split == SplitMode::column) {
    if (data.day_column.empty())
      throw ConfigError("split", "split: column makes one day of each value of the data's day column, and '" +
                                     data.name +
                                     "' has none: set dataset.day_column to the header name of the column that "
                                     "labels each row's day");
    const std::size_t count = distinct_days(data.train_days).size();
    if (config.days && static_cast<std::size_t>(*config.days) != count)
      throw ConfigError("days",
                        "days (" + std::to_string(*config.days) + ") disagrees with the day column '" +
                            data.day_column + "' of '" + data.name + "', which has " + std::to_string(count) +
                            " distinct values; leave days out to take them all",
                        FieldErrorKind::conflict);
  } else if (!config.days) {
    throw ConfigError("days", "days may be left to the data only with split: column", FieldErrorKind::missing);
  }
  if (init_model != nullptr && (init_model->input_dim() != d || init_model->output_dim() != data.train.output_dim()))
    throw ConfigError("init_model", "init_model: the model has " + std::to_string(init_model->input_dim()) +
                                        " input(s) and " + std::to_string(init_model->output_dim()) +
                                        " output(s), the data " + std::to_string(d) + " and " +
                                        std::to_string(data.train.output_dim()));
  if (config.split_column < 0 || config.split_column >= d)
    throw ConfigError("split_column", "split_column " + std::to_string(config.split_column) + " is out of range: '" +
                                          data.name + "' has " + std::to_string(d) + " input column(s)");
  if (config.method != MethodKind::em && config.days && *config.days > data.train.size())
    throw ConfigError("days", "days (" + std::to_string(*config.days) + ") exceeds the number of training samples (" +
                                  std::to_string(data.train.size()) + ")");
  if (config.method == MethodKind::em && config.em.experts > data.train.size())
    throw ConfigError("em.experts", "em.experts (" + std::to_string(config.em.experts) +
                                        ") exceeds the number of training samples (" +
                                        std::to_string(data.train.size()) + ")");
}

RunConfig with_data_days(RunConfig config, const TrialData& data) {
  if (config.days || config.split != SplitMode::column || data.day_column.empty()) return config;
  const std::size_t count = distinct_days(data.train_days).size();
  if (count > static_cast<std::size_t>(ConfigLimits::max_days))
    throw ConfigError("dataset.day_column", "the day column '" + data.day_column + "' of '" + data.name + "' has " +
                                                std::to_string(count) + " distinct values, more than the " +
                                                std::to_string(ConfigLimits::max_days) + " days a run may have");
  config.days = static_cast<int>(count);
  return config;
}

RunConfig resolve_days(const RunConfig& config, const DatasetLookup& lookup) {
  if (config.days) return config;
  const TrialData data = load_trial_data(config.dataset, config.seed, lookup);
  RunConfig resolved = with_data_days(config, data);
  check_data_fits(resolved, data);
  return resolved;
}

namespace {

std::vector<std::pair<double, double>> column_range(const Data& data, int column) {
  return {{data.inputs.col(column).minCoeff(), data.inputs.col(column).maxCoeff()}};
}

/// For each day (one range each), the test rows its retention is measured on: those whose day value is
/// the day's (`values`, split: column), otherwise those inside the day's range of the split column.
std::vector<std::vector<Eigen::Index>> retention_regions(const TrialData& data, int split_column,
                                                         const std::vector<std::pair<double, double>>& ranges,
                                                         const std::vector<double>& values) {
  std::vector<std::vector<Eigen::Index>> regions;
  const Data& test = data.test;
  for (std::size_t d = 0; d < ranges.size(); ++d) {
    std::vector<Eigen::Index>& rows = regions.emplace_back();
    for (Eigen::Index n = 0; n < test.size(); ++n) {
      const bool in_day = values.empty() ? test.inputs(n, split_column) >= ranges[d].first &&
                                               test.inputs(n, split_column) <= ranges[d].second
                                         : data.test_days[static_cast<std::size_t>(n)] == values[d];
      if (in_day) rows.push_back(n);
    }
  }
  return regions;
}

/// One trial of a run whose config is `run_config`; trial 0 records in `run` the dataset's names and the
/// days its data gave (nullptr for the other trials).
TrialResult run_trial(const RunConfig& run_config, const RunOptions& options, int trial, RunResult* run) {
  const auto start = std::chrono::steady_clock::now();
  TrialResult result;
  result.trial = trial;
  result.seed = run_config.seed + static_cast<std::uint64_t>(trial);
  if (options.listener != nullptr) options.listener->on_trial_started(trial);

  TrialData data = load_trial_data(run_config.dataset, result.seed, options.lookup);
  const RunConfig config = with_data_days(run_config, data);
  check_data_fits(config, data, options.init_model ? &options.init_model->model : nullptr);
  if (run != nullptr) {
    run->dataset_name = data.name;
    run->input_names = data.input_names;
    run->output_names = data.output_names;
    run->config.days = config.days;
  }
  const bool em = config.method == MethodKind::em;
  const DaySplit split = em ? DaySplit{} : split_trial_days(config, data.train, result.seed, data.train_days);
  const TrialStart trial_start = start_trial(config, result.seed, em ? data.train : split.days.front(),
                                             options.init_model ? &*options.init_model : nullptr);
  result.standardizer = trial_start.standardizer;
  result.online = trial_start.learned.online;
  if (options.listener != nullptr) options.listener->on_trial_prepared(trial, result.standardizer, result.online);
  const Standardizer* standardizer = trial_start.statistics();
  const Data test_units = trial_start.to_model_units(data.test);
  // The curves evaluate the test set after every step; most steps move a few experts or none.
  RowFiguresCache test_figures(test_units);
  const Evaluator evaluator = [&](const Model& m) {
    return evaluate_original(test_figures.figures(m), standardizer, data.test);
  };

  TrialObserver observer(result, options.listener, !em && options.snapshots, standardizer, data.test,
                         retention_regions(data, config.split_column,
                                           em ? column_range(data.train, config.split_column) : split.ranges,
                                           split.values));
  try {
    if (em) {
      result.model = fit_em(trial_start.to_model_units(data.train), em_options(trial_start.learned),
                            trial_start.learner_seed, evaluator, &observer);
      observer.on_day_end(1, result.model);
    } else {
      WakeSleepLearner learner(learner_options(trial_start.learned), static_cast<int>(data.train.input_dim()),
                               static_cast<int>(data.train.output_dim()), trial_start.learner_seed, &test_units,
                               &observer);
      learner.set_evaluator(evaluator);
      if (options.init_model) learner.start_from(options.init_model->model);
      for (const Data& day : split.days) learner.learn_day(trial_start.to_model_units(day));
      result.model = learner.model();
    }
  } catch (const Cancelled&) {
    throw;
  } catch (const NumericalFault&) {
    throw;
  } catch (const std::runtime_error& e) {
    // The core's runtime errors (a matrix that no longer factorises) are numerical faults of this trial.
    observer.fail(observer.position(), e.what());
  }
  result.model_size = result.model.size();
  result.evaluation = evaluate_original(result.model, standardizer, data.test);
  result.predictions = predict_original(result.model, standardizer, data.test.inputs);
  result.continual = continual_figures(result.retention, result.predictions, data.test.targets);
  const std::string fault = "trial " + std::to_string(trial) + ", the final model: ";
  if (const auto part = non_finite_part(result.model))
    throw NumericalFault(fault + *part + " is not finite; the run cannot go on");
  const Evaluation& e = result.evaluation;
  if (!std::isfinite(e.log_likelihood) || !std::isfinite(e.rmse) || !std::isfinite(e.mse) ||
      first_non_finite_row(result.predictions))
    throw NumericalFault(fault + "its test figures or predictions are not finite; the run cannot go on");
  result.test = std::move(data.test);
  result.test_set = data.test_set;
  result.seconds = seconds_since(start);
  if (options.listener != nullptr) options.listener->on_trial_finished(result);
  return result;
}

struct Moments {
  double best_min, best_max, mean, std;
};

Moments moments(const std::vector<double>& values) {
  Moments m{values.front(), values.front(), 0.0, 0.0};
  for (const double v : values) {
    m.best_min = std::min(m.best_min, v);
    m.best_max = std::max(m.best_max, v);
    m.mean += v;
  }
  m.mean /= static_cast<double>(values.size());
  for (const double v : values) m.std += (v - m.mean) * (v - m.mean);
  m.std = std::sqrt(m.std / static_cast<double>(values.size()));  // population std
  return m;
}

}  // namespace

Data TrialStart::to_model_units(const Data& data) const { return standardizer ? standardizer->apply(data) : data; }

TrialStart start_trial(const RunConfig& config, std::uint64_t trial_seed, const Data& first_day,
                       const SavedModel* init_model) {
  TrialStart start{std::nullopt, config, derive_seed(trial_seed, kLearnerStream)};
  if (init_model != nullptr) start.standardizer = init_model->standardizer;
  else if (config.standardize) start.standardizer = Standardizer::fit(first_day);
  start.learned.online = resolve_online(config, {start.to_model_units(first_day), effective_days(config)},
                                        init_model != nullptr && init_model->online ? &*init_model->online : nullptr);
  return start;
}

DaySplit split_trial_days(const RunConfig& config, const Data& train, std::uint64_t trial_seed,
                          const std::vector<double>& train_days) {
  return split_days(train, config.days.value(), config.split, config.split_column,
                    derive_seed(trial_seed, kSplitStream), train_days);
}

int effective_days(const RunConfig& config) {
  return config.method == MethodKind::em ? 1 : config.days.value_or(0);
}

int best_trial(const std::vector<TrialResult>& trials) {
  int best = 0;
  for (int t = 1; t < static_cast<int>(trials.size()); ++t)
    if (trials[static_cast<std::size_t>(t)].evaluation.rmse < trials[static_cast<std::size_t>(best)].evaluation.rmse)
      best = t;
  return best;
}

Summary summarize(const RunConfig& config, const std::string& dataset_name, const std::vector<TrialResult>& trials,
                  double seconds) {
  Summary s;
  s.dataset = dataset_name;
  s.method = to_string(config.method);
  s.days = effective_days(config);
  s.bounds = config.optimization.bounds;
  s.splitting_threshold = config.online.splitting_threshold;
  s.trials = static_cast<int>(trials.size());
  s.seconds = seconds;
  if (trials.empty()) return s;
  s.test_set = to_string(trials.front().test_set);
  std::vector<double> size, ll, rmse, mse;
  for (const auto& t : trials) {
    size.push_back(t.model_size);
    ll.push_back(t.evaluation.log_likelihood);
    rmse.push_back(t.evaluation.rmse);
    mse.push_back(t.evaluation.mse);
  }
  s.model_size_avg = moments(size).mean;
  const Moments l = moments(ll), r = moments(rmse), e = moments(mse);
  s.ll_best = l.best_max, s.ll_avg = l.mean, s.ll_std = l.std;
  s.rmse_best = r.best_min, s.rmse_avg = r.mean, s.rmse_std = r.std;
  s.mse_best = e.best_min, s.mse_avg = e.mean, s.mse_std = e.std;
  const auto defined_mean = [&](std::optional<double> ContinualFigures::*figure) -> std::optional<double> {
    std::vector<double> values;
    for (const auto& t : trials)
      if (const std::optional<double>& v = t.continual.*figure) values.push_back(*v);
    if (values.empty()) return std::nullopt;
    return moments(values).mean;
  };
  s.bwt_avg = defined_mean(&ContinualFigures::bwt);
  s.bwt_rel_avg = defined_mean(&ContinualFigures::bwt_rel);
  s.learning_avg = defined_mean(&ContinualFigures::learning);
  s.nmse_avg = defined_mean(&ContinualFigures::nmse);
  s.nmse_max_avg = defined_mean(&ContinualFigures::nmse_max);
  return s;
}

std::vector<RunResult> run_experiments(const std::vector<RunJob>& jobs, int threads) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<RunResult> runs(jobs.size());
  // The units of work: every (run, trial) pair, runs in order and each run's trials in order.
  std::vector<std::pair<std::size_t, int>> units;
  for (std::size_t r = 0; r < jobs.size(); ++r) {
    runs[r].config = jobs[r].config;
    runs[r].trials.resize(static_cast<std::size_t>(jobs[r].config.trials));
    for (int t = 0; t < jobs[r].config.trials; ++t) units.emplace_back(r, t);
  }
  std::vector<std::exception_ptr> errors(units.size());
  std::vector<double> finished(jobs.size(), 0.0);  // when each run's last trial ended
#ifdef WSMOE_HAVE_OPENMP
  if (threads <= 0) threads = omp_get_max_threads();
#endif
  threads = std::max(1, threads);
  // OpenMP across trials when there are several; inside the trial's EM passes (core/batch.hpp) when the
  // trials run one at a time; never both. Either way the results do not depend on the thread count.
  const auto count = static_cast<int>(units.size());
  const int trial_threads = std::max(1, std::min(threads, count));
  [[maybe_unused]] const int inner_threads = trial_threads == 1 ? threads : 1;
  // Trial 0 of each run also records the dataset's names and days; every unit writes only its own slots.
#ifdef WSMOE_HAVE_OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(trial_threads)
#endif
  for (int u = 0; u < count; ++u) {
#ifdef WSMOE_HAVE_OPENMP
    omp_set_num_threads(inner_threads);  // the nested regions this trial starts
#endif
    const auto [r, t] = units[static_cast<std::size_t>(u)];
    RunResult& run = runs[r];
    try {
      run.trials[static_cast<std::size_t>(t)] = run_trial(jobs[r].config, jobs[r].options, t, t == 0 ? &run : nullptr);
    } catch (...) {
      errors[static_cast<std::size_t>(u)] = std::current_exception();
    }
    const double now = seconds_since(start);
#ifdef WSMOE_HAVE_OPENMP
#pragma omp critical(wsmoe_run_finished)
#endif
    finished[r] = std::max(finished[r], now);
  }
  for (const auto& error : errors)
    if (error) std::rethrow_exception(error);
  for (std::size_t r = 0; r < runs.size(); ++r) {
    runs[r].best_trial = best_trial(runs[r].trials);
    runs[r].summary = summarize(runs[r].config, runs[r].dataset_name, runs[r].trials, finished[r]);
  }
  return runs;
}

RunResult run_experiment(const RunConfig& config, const RunOptions& options) {
  return std::move(run_experiments({RunJob{config, options}}, config.threads).front());
}

}  // namespace wsmoe
