#include "cli/commands.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <limits>
#include <stdexcept>

#include "cli/input.hpp"
#include "cli/progress.hpp"
#include "experiment/config_json.hpp"
#include "experiment/csv_writer.hpp"
#include "experiment/dataset.hpp"
#include "experiment/model_json.hpp"
#include "experiment/outputs.hpp"
#include "experiment/presets.hpp"
#include "experiment/reproduce.hpp"
#include "experiment/runner.hpp"

namespace wsmoe::cli {

CLI::Validator schema_range(const std::string& key) {
  const ConfigKey* config_key = find_config_key(key);
  if (config_key == nullptr || !config_key->integer_range) throw std::logic_error("no integer config key " + key);
  const IntRange& range = *config_key->integer_range;
  return CLI::Range(range.low, range.high.value_or(std::numeric_limits<std::int64_t>::max()));
}

namespace {

std::string summary_table(const RunResult& run) {
  const Summary& s = run.summary;
  const TrialResult& best = run.trials[static_cast<std::size_t>(run.best_trial)];
  char buffer[1024];
  std::snprintf(buffer, sizeof buffer,
                "%s, %s, %d day(s), %d trial(s) in %.2f s\n"
                "  tested on   %s (%lld points)\n"
                "  model size  %.2f (mean)\n"
                "  test LL     best %.6g  avg %.6g  std %.4g\n"
                "  RMSE        best %.6g  avg %.6g  std %.4g\n"
                "  MSE         best %.6g  avg %.6g  std %.4g\n"
                "  best trial  %d (seed %llu)\n",
                s.dataset.c_str(), s.method.c_str(), s.days, s.trials, s.seconds, describe(best.test_set).c_str(),
                static_cast<long long>(best.test.size()), s.model_size_avg, s.ll_best, s.ll_avg, s.ll_std, s.rmse_best,
                s.rmse_avg, s.rmse_std, s.mse_best, s.mse_avg, s.mse_std, run.best_trial,
                static_cast<unsigned long long>(best.seed));
  return buffer;
}

RunResult run_with_progress(const RunConfig& config, RunOptions options, const std::string& label) {
  ProgressLine progress(label, config.trials, config.trials * effective_days(config));
  options.listener = &progress;
  return run_experiment(config, options);
}

}  // namespace

int run_command(const RunArgs& args) {
  return guarded([&] {
    nlohmann::json document = args.config_path.empty() ? nlohmann::json::object() : read_json_file(args.config_path);
    if (!document.is_object()) throw InputError(args.config_path + ": the config must be an object");
    for (const auto& assignment : args.overrides) apply_override(document, assignment);
    if (!args.init_model_path.empty()) document["init_model"] = args.init_model_path;
    // Days left to the data are counted first, so that the progress line knows how many there are.
    const RunConfig config = resolve_days(parse_config(document, ConfigSource::cli), {});
    RunOptions options;
    options.snapshots = args.snapshots;
    if (config.init_model) options.init_model = read_model_file(config.init_model->path, config.online.p_init, config.online.rls_centre);
    const RunResult run = run_with_progress(config, options, "run");
    if (!args.out_dir.empty()) write_run_outputs(args.out_dir, run);
    std::cout << summary_table(run);
    if (!args.out_dir.empty()) std::cout << "  files in    " << args.out_dir << "\n";
    return 0;
  });
}

int predict_command(const PredictArgs& args) {
  return guarded([&] {
    // P only matters for learning on; predicting takes the default profile's.
    const SavedModel saved = read_model_file(args.model_path, profile_defaults(Profile::default_).online.p_init);
    const Table table = read_csv_file(args.input_path);
    const int d = saved.model.input_dim();
    if (table.values.cols() < d)
      throw InputError(args.input_path + ": has " + std::to_string(table.values.cols()) +
                       " column(s), the model needs " + std::to_string(d) + " input(s)");
    const Matrix inputs = table.values.leftCols(d);
    const Matrix predictions =
        predict_original(saved.model, saved.standardizer ? &*saved.standardizer : nullptr, inputs);
    if (const auto row = first_non_finite_row(predictions))
      throw CsvError(args.input_path, static_cast<int>(*row) + 2, 0,
                     "the prediction is not finite (an input too far outside the model's data)");
    std::vector<std::string> header(table.columns.begin(), table.columns.begin() + d);
    for (Eigen::Index m = 0; m < predictions.cols(); ++m) header.push_back("pred_" + std::to_string(m));
    CsvWriter csv(header);
    for (Eigen::Index n = 0; n < inputs.rows(); ++n) {
      for (int i = 0; i < d; ++i) csv.cell(inputs(n, i));
      for (Eigen::Index m = 0; m < predictions.cols(); ++m) csv.cell(predictions(n, m));
      csv.end_row();
    }
    if (args.out_path.empty()) std::cout << csv.text();
    else write_file_atomically(args.out_path, csv.text());
    return 0;
  });
}

namespace {
/// reproduce's --table values: the thesis' tables, then "all".
std::string table_choices() {
  std::string joined;
  for (const std::string& table : preset_tables()) joined += table + ", ";
  return joined + "all";
}
}  // namespace

int reproduce_command(const ReproduceArgs& args) {
  return guarded([&] {
    const std::vector<Preset> presets = presets_for_table(args.table);
    if (presets.empty()) throw InputError("--table must be one of " + table_choices() + " (got '" + args.table + "')");
    // Every preset's trials in one pool (run_experiments), so that no thread waits for a preset's last trial.
    std::vector<RunJob> jobs = preset_jobs(presets, args.trials, args.threads);
    ProgressLine progress("reproduce", static_cast<int>(presets.size()) * args.trials, trial_days(jobs));
    for (RunJob& job : jobs) job.options.listener = &progress;
    const auto start = std::chrono::steady_clock::now();
    const std::vector<RunResult> runs = run_experiments(jobs, args.threads);
    const double total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::vector<ReproducedRow> rows;
    std::vector<Summary> summaries;
    for (std::size_t i = 0; i < presets.size(); ++i) {
      rows.push_back({presets[i], runs[i].summary});
      summaries.push_back(runs[i].summary);
      if (!args.out_dir.empty()) write_run_outputs(args.out_dir + "/" + presets[i].name, runs[i]);
    }
    std::ostringstream report;
    report << "wsmoe reproduce --table " << args.table << " --trials " << args.trials << "\n";
    report << format_tables(rows) << format_claims(evaluate_claims(rows));
    char timing[128];
    std::snprintf(timing, sizeof timing, "\nTotal time: %.2f s\n", total_seconds);
    report << timing;
    std::cout << report.str();
    if (!args.out_dir.empty()) {
      write_file_atomically(args.out_dir + "/reproduction.txt", report.str());
      write_file_atomically(args.out_dir + "/summary.csv", summary_csv(summaries));
    }
    return 0;
  });
}

void register_commands(CLI::App& app, std::function<int()>& dispatch) {
  CLI::App* run = app.add_subcommand("run", "Run one configuration's trials and write its result files");
  RunArgs& run_args = command_args<RunArgs>(*run, dispatch, run_command);
  run->add_option("--config", run_args.config_path, "config JSON file (every key optional)");
  run->add_option("--set", run_args.overrides, "override a key: key.path=value (repeatable)");
  run->add_option("--out", run_args.out_dir, "folder for the output files");
  run->add_flag("--snapshots", run_args.snapshots, "also write each night's before/after models");
  run->add_option("--init-model", run_args.init_model_path, "start from a saved model.json");

  CLI::App* predict = app.add_subcommand("predict", "Predict with a saved model");
  PredictArgs& predict_args = command_args<PredictArgs>(*predict, dispatch, predict_command);
  predict->add_option("--model", predict_args.model_path, "model.json")->required();
  predict->add_option("--input", predict_args.input_path, "CSV of inputs (header row; first D columns)")->required();
  predict->add_option("--out", predict_args.out_path, "predictions CSV (default: standard output)");

  CLI::App* reproduce = app.add_subcommand("reproduce", "Run the thesis' Tables 6.1-6.5 and check its claims");
  ReproduceArgs& reproduce_args = command_args<ReproduceArgs>(*reproduce, dispatch, reproduce_command);
  reproduce->add_option("--table", reproduce_args.table, table_choices())->default_val("all");
  reproduce->add_option("--trials", reproduce_args.trials, "trials per configuration")
      ->default_val(reproduce_args.trials)->check(schema_range("trials"));
  reproduce->add_option("--threads", reproduce_args.threads, "threads (0 = all cores)")
      ->default_val(reproduce_args.threads)->check(schema_range("threads"));
  reproduce->add_option("--out", reproduce_args.out_dir, "folder for each configuration's files and the report");

  register_serve_command(app, dispatch);
  register_healthcheck_command(app, dispatch);
  register_sweep_command(app, dispatch);
  register_bench_command(app, dispatch);
  register_schema_command(app, dispatch);
  register_suite_command(app, dispatch);
}

}  // namespace wsmoe::cli
