/// `wsmoe suite`: the continual-learning suite (experiment/suite.hpp, docs/continual.md): every task with
/// every method row, all (task, method, trial) triples in one pool, one table, suite.csv and each run's
/// files under --out/<task>/<method>/.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/input.hpp"
#include "cli/progress.hpp"
#include "experiment/outputs.hpp"
#include "experiment/reproduce.hpp"
#include "experiment/suite.hpp"

namespace wsmoe::cli {
namespace {

struct SuiteArgs {
  std::vector<std::string> tasks;    ///< empty: every task
  std::vector<std::string> methods;  ///< empty: every method row
  std::string config_path;           ///< keys laid over every run's config (empty: none)
  int trials = profile_defaults(Profile::default_).trials;
  int threads = profile_defaults(Profile::default_).threads;
  std::string out_dir;
};

/// Whether `name` is chosen by `chosen` (empty chooses all).
bool chosen_by(const std::vector<std::string>& chosen, const std::string& name) {
  return chosen.empty() || std::find(chosen.begin(), chosen.end(), name) != chosen.end();
}

template <class Row>
std::vector<std::string> names_of(const std::vector<Row>& rows) {
  std::vector<std::string> names;
  for (const Row& row : rows) names.push_back(row.name);
  return names;
}

int suite_command(const SuiteArgs& args) {
  return guarded([&] {
    const nlohmann::json overlay = args.config_path.empty() ? nlohmann::json::object()
                                                            : read_json_file(args.config_path);
    std::vector<Preset> presets;
    std::vector<SuiteRun> runs;
    for (const SuiteEntry& entry : suite_entries())
      if (chosen_by(args.tasks, entry.task->name) && chosen_by(args.methods, entry.method->name)) {
        presets.push_back(entry.preset);
        suite_overlay(presets.back().config, *entry.method, overlay);
        runs.push_back({entry.task->name, entry.method->name, {}});
      }
    std::vector<RunJob> jobs = preset_jobs(presets, args.trials, args.threads);
    ProgressLine progress("suite", static_cast<int>(jobs.size()) * args.trials, trial_days(jobs));
    for (RunJob& job : jobs) job.options.listener = &progress;
    const auto start = std::chrono::steady_clock::now();
    std::vector<RunResult> results = run_experiments(jobs, args.threads);
    const double total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (std::size_t i = 0; i < runs.size(); ++i) {
      runs[i].result = std::move(results[i]);
      if (!args.out_dir.empty())
        write_run_outputs(args.out_dir + "/" + runs[i].task + "/" + runs[i].method, runs[i].result);
    }
    std::cout << "wsmoe suite --trials " << args.trials << "\n" << format_suite_table(runs);
    char timing[64];
    std::snprintf(timing, sizeof timing, "\nTotal time: %.2f s\n", total_seconds);
    std::cout << timing;
    if (!args.out_dir.empty()) {
      write_file_atomically(args.out_dir + "/suite.csv", suite_csv(runs));
      std::cout << "  files in " << args.out_dir << "\n";
    }
    return 0;
  });
}

}  // namespace

void register_suite_command(CLI::App& app, std::function<int()>& dispatch) {
  CLI::App* command = app.add_subcommand(
      "suite", "Run the continual-learning suite: every task with every method row (docs/continual.md)");
  SuiteArgs& args = command_args<SuiteArgs>(*command, dispatch, suite_command);
  command->add_option("--task", args.tasks, "only these tasks (repeatable)")
      ->check(CLI::IsMember(names_of(suite_tasks())));
  command->add_option("--method", args.methods, "only these method rows (repeatable)")
      ->check(CLI::IsMember(names_of(suite_methods())));
  command->add_option("--config", args.config_path,
                      "config JSON whose keys are laid over every run (each row keeps its method and profile)");
  command->add_option("--trials", args.trials, "trials per run")->default_val(args.trials)->check(schema_range("trials"));
  command->add_option("--threads", args.threads, "threads (0 = all cores)")
      ->default_val(args.threads)->check(schema_range("threads"));
  command->add_option("--out", args.out_dir, "folder for suite.csv and each run's files (<task>/<method>/)");
}

}  // namespace wsmoe::cli
