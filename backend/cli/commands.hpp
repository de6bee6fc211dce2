#pragma once
/// The `wsmoe` subcommands, thin over backend/experiment. Each returns the
/// process exit status: 0 on success, 2 for bad input (config, CSV, model),
/// 1 for any other failure.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "experiment/config_json.hpp"

namespace wsmoe::cli {

/// The check of an option that sets the integer config key `key`: the range the config schema gives it.
CLI::Validator schema_range(const std::string& key);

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

/// The presets run with the thesis profile, so these start at its trials and threads.
struct ReproduceArgs {
  std::string table = "all";
  int trials = profile_defaults(Profile::thesis).trials;
  int threads = profile_defaults(Profile::thesis).threads;
  std::string out_dir;
};

int run_command(const RunArgs& args);
int predict_command(const PredictArgs& args);
int reproduce_command(const ReproduceArgs& args);

/// The arguments of `subcommand`, owned by its callback (so no static state): bind its options to
/// them; when it is chosen, `prepare(args)` runs (when given: e.g. the environment filling what the
/// command line left) and `dispatch` becomes `command(args)`.
template <class Args, class Command>
Args& command_args(CLI::App& subcommand, std::function<int()>& dispatch, Command command,
                   std::function<void(Args&)> prepare = {}) {
  auto args = std::make_shared<Args>();
  subcommand.callback([args, command, prepare, &dispatch] {
    if (prepare) prepare(*args);
    dispatch = [args, command] { return command(*args); };
  });
  return *args;
}

/// Adds the subcommands to `app`; `dispatch` is set to the chosen command's action.
void register_commands(CLI::App& app, std::function<int()>& dispatch);
/// Adds `serve` (serve.cpp).
void register_serve_command(CLI::App& app, std::function<int()>& dispatch);
/// For the --host and --port options of `serve`, or of `healthcheck` (which asks the server they configure),
/// that were not given: $WSMOE_HOST and $WSMOE_PORT when set, so that one setting of the variables moves both
/// (docker/Dockerfile sets them). Called from the command's callback; a port outside [lowest_port, 65535]
/// throws CLI::ValidationError naming the variable.
void address_from_environment(const CLI::Option& host_option, std::string& host, const CLI::Option& port_option,
                              int& port, int lowest_port);
/// Adds `healthcheck` (healthcheck.cpp).
void register_healthcheck_command(CLI::App& app, std::function<int()>& dispatch);
/// Adds `sweep` (sweep.cpp; sweep_mpi.cpp under mpirun).
void register_sweep_command(CLI::App& app, std::function<int()>& dispatch);
/// Adds `bench` (bench.cpp).
void register_bench_command(CLI::App& app, std::function<int()>& dispatch);
/// Adds `suite` (suite.cpp).
void register_suite_command(CLI::App& app, std::function<int()>& dispatch);
/// Adds `schema` (schema.cpp).
void register_schema_command(CLI::App& app, std::function<int()>& dispatch);

}  // namespace wsmoe::cli
