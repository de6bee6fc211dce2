#pragma once
/// The `wsmoe` subcommands, thin over backend/experiment. Each returns the
/// process exit status: 0 on success, 2 for bad input (config, CSV, model),
/// 1 for any other failure.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace wsmoe::cli {

struct RunArgs {
  std::string config_path;
  std::vector<std::string> overrides;
  std::string out_dir;
  bool snapshots = false;
  std::string init_model_path;
};

struct PredictArgs {
  std::string model_path;
  std::string input_path;
  std::string out_path;
};

struct ReproduceArgs {
  std::string table = "all";
  int trials = 10;
  int threads = 0;
  std::string out_dir;
};

int run_command(const RunArgs& args);
int predict_command(const PredictArgs& args);
int reproduce_command(const ReproduceArgs& args);

/// The arguments of `subcommand`, owned by its callback (so no static state): bind its options to
/// them; when it is chosen, `dispatch` becomes `command(args)`.
template <class Args, class Command>
Args& command_args(CLI::App& subcommand, std::function<int()>& dispatch, Command command) {
  auto args = std::make_shared<Args>();
  subcommand.callback([args, command, &dispatch] { dispatch = [args, command] { return command(*args); }; });
  return *args;
}

/// Adds the subcommands to `app`; `dispatch` is set to the chosen command's action.
void register_commands(CLI::App& app, std::function<int()>& dispatch);
/// Adds `serve` (serve.cpp).
void register_serve_command(CLI::App& app, std::function<int()>& dispatch);
/// Adds `healthcheck` (healthcheck.cpp).
void register_healthcheck_command(CLI::App& app, std::function<int()>& dispatch);
/// Adds `sweep` (sweep.cpp; sweep_mpi.cpp under mpirun).
void register_sweep_command(CLI::App& app, std::function<int()>& dispatch);
/// Adds `bench` (bench.cpp).
void register_bench_command(CLI::App& app, std::function<int()>& dispatch);

}  // namespace wsmoe::cli
