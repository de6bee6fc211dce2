// wsmoe serve: the HTTP server in the foreground until SIGINT or SIGTERM.
#include <pthread.h>
#include <signal.h>

#include <charconv>
#include <cstdlib>
#include <iostream>
#include <string_view>
#include <thread>

#include "cli/commands.hpp"
#include "server/server.hpp"

namespace wsmoe::cli {
namespace {

constexpr int kBadInput = 2;

struct ServeArgs {
  server::ServerOptions options;
};

/// Blocks SIGINT and SIGTERM in this thread and the threads it starts, so one thread can sigwait() for them.
sigset_t block_stop_signals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return signals;
}

int serve_command(ServeArgs args) {
  server::ServerOptions& options = args.options;
  if (options.token.empty())
    if (const char* token = std::getenv("WSMOE_TOKEN"); token != nullptr) options.token = token;
  const sigset_t signals = block_stop_signals();
  try {
    server::Server server(options);
    server.bind();
    std::cout << "wsmoe serve: listening on " << server.url() << "\n"
              << "  data in   " << options.data_dir << "\n"
              << "  dashboard " << server.assets().describe() << "\n"
              << "  token     " << (options.token.empty() ? "none" : "required for /api") << "\n";
    if (server.interrupted_at_start() > 0)
      std::cout << "  " << server.interrupted_at_start() << " run(s) left unfinished earlier are now interrupted\n";
    std::cout << std::flush;

    std::thread waiter([&] {
      int signal = 0;
      if (sigwait(&signals, &signal) == 0 && signal != 0) {
        std::cerr << "wsmoe serve: stopping (running runs end interrupted)\n";
        server.stop();
      }
    });
    server.listen();
    server.stop();
    pthread_kill(waiter.native_handle(), SIGTERM);  // wakes the waiter if no signal came
    waiter.join();
    return 0;
  } catch (const server::ServerConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

void address_from_environment(const CLI::Option& host_option, std::string& host, const CLI::Option& port_option,
                              int& port, int lowest_port) {
  constexpr int kHighestPort = 65535;
  const char* host_variable = std::getenv("WSMOE_HOST");
  if (host_option.count() == 0 && host_variable != nullptr && *host_variable != '\0') host = host_variable;
  const char* port_variable = std::getenv("WSMOE_PORT");
  if (port_option.count() > 0 || port_variable == nullptr || *port_variable == '\0') return;
  const std::string_view text(port_variable);
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size() || value < lowest_port || value > kHighestPort)
    throw CLI::ValidationError("$WSMOE_PORT", "'" + std::string(text) + "' is not a port from " +
                                                  std::to_string(lowest_port) + " to " + std::to_string(kHighestPort));
  port = value;
}

void register_serve_command(CLI::App& app, std::function<int()>& dispatch) {
  CLI::App* serve = app.add_subcommand("serve", "Serve the dashboard and the REST API (runs are kept in --data-dir)");
  server::ServerOptions& o =
      command_args<ServeArgs>(*serve, dispatch, serve_command, [serve](ServeArgs& given) {
        address_from_environment(*serve->get_option("--host"), given.options.host, *serve->get_option("--port"),
                                 given.options.port, 0);
      }).options;
  serve->add_option("--host", o.host, "address to listen on (default: $WSMOE_HOST if set; not loopback: needs a token)")
      ->default_val(o.host);
  serve->add_option("--port", o.port, "port (default: $WSMOE_PORT if set; 0: any free port)")
      ->default_val(o.port)
      ->check(CLI::Range(0, 65535));
  serve->add_option("--data-dir", o.data_dir, "folder of the SQLite store")->default_val(o.data_dir);
  serve->add_option("--token", o.token, "token every /api route but /api/health requires (default: $WSMOE_TOKEN)");
  serve->add_option("--static-dir", o.static_dir, "serve the dashboard from this folder instead of the embedded files");
  serve->add_option("--concurrent-runs", o.executor.max_concurrent_runs, "runs executed at the same time")
      ->default_val(o.executor.max_concurrent_runs)
      ->check(CLI::Range(1, 64));
  serve->add_option("--max-queue", o.executor.max_queue, "runs that may wait (beyond: 429)")
      ->default_val(o.executor.max_queue)
      ->check(CLI::Range(1, 100000));
  serve->add_option("--max-streams", o.events.max_streams, "concurrent event streams (beyond: 503)")
      ->default_val(o.events.max_streams)
      ->check(CLI::Range(1, 4096));
}

}  // namespace wsmoe::cli
