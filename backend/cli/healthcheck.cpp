// wsmoe healthcheck: asks a running `wsmoe serve` for GET /api/health (Docker's HEALTHCHECK uses it).
#include <cstdlib>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "server/httplib_include.hpp"
#include "server/server.hpp"

namespace wsmoe::cli {
namespace {

struct HealthcheckArgs {
  std::string host = server::ServerOptions{}.host;
  int port = server::ServerOptions{}.port;
  std::string token;
  int timeout_seconds = 5;
};

/// Where to connect to reach a server listening on `host`: loopback for the wildcard addresses.
std::string reachable(const std::string& host) {
  if (host == "0.0.0.0") return "127.0.0.1";
  if (host == "::") return "::1";
  return host;
}

/// Why the answer is not a healthy server's; empty when it is one.
std::string unhealthy_reason(const httplib::Result& result, nlohmann::json& body) {
  if (!result) return "no answer: " + httplib::to_string(result.error());
  if (result->status != 200) return "HTTP status " + std::to_string(result->status);
  try {
    body = nlohmann::json::parse(result->body);
  } catch (const nlohmann::json::exception&) {
    return "the answer is not JSON";
  }
  if (!body.is_object() || body.value("status", "") != "ok") return "the answer's status is not \"ok\"";
  return {};
}

int healthcheck_command(HealthcheckArgs args) {
  if (args.token.empty())
    if (const char* token = std::getenv("WSMOE_TOKEN"); token != nullptr) args.token = token;
  const std::string host = reachable(args.host);
  const std::string where = host + ":" + std::to_string(args.port);
  httplib::Client client(host, args.port);
  client.set_connection_timeout(std::chrono::seconds(args.timeout_seconds));
  client.set_read_timeout(std::chrono::seconds(args.timeout_seconds));
  httplib::Headers headers;
  if (!args.token.empty()) headers.emplace("Authorization", "Bearer " + args.token);
  const httplib::Result result = client.Get("/api/health", headers);
  nlohmann::json body;
  if (const std::string reason = unhealthy_reason(result, body); !reason.empty()) {
    std::cerr << "unhealthy: wsmoe serve at " << where << ": " << reason << "\n";
    return 1;
  }
  const nlohmann::json runs = body.value("runs", nlohmann::json::object());
  std::cout << "ok: wsmoe " << body.value("version", "?") << " at " << where << ", " << runs.value("running", 0)
            << " run(s) running, " << runs.value("queued", 0) << " queued\n";
  return 0;
}

}  // namespace

void register_healthcheck_command(CLI::App& app, std::function<int()>& dispatch) {
  CLI::App* command = app.add_subcommand(
      "healthcheck", "Ask a running wsmoe serve for /api/health: exit 0 when it answers ok, 1 otherwise");
  HealthcheckArgs& args = command_args<HealthcheckArgs>(*command, dispatch, healthcheck_command, [command](HealthcheckArgs& given) {
    address_from_environment(*command->get_option("--host"), given.host, *command->get_option("--port"), given.port, 1);
  });
  command->add_option("--host", args.host, "the server's address (default: $WSMOE_HOST if set; 0.0.0.0, :: mean loopback)")
      ->default_val(args.host);
  command->add_option("--port", args.port, "the server's port (default: $WSMOE_PORT if set)")
      ->default_val(args.port)
      ->check(CLI::Range(1, 65535));
  command->add_option("--token", args.token, "sent as 'Authorization: Bearer' (default: $WSMOE_TOKEN)");
  command->add_option("--timeout", args.timeout_seconds, "seconds to wait for the connection and the answer")
      ->default_val(args.timeout_seconds)
      ->check(CLI::Range(1, 600));
}

}  // namespace wsmoe::cli
