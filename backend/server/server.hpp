#pragma once
/// `wsmoe serve`: the store, the executor, the event hub and the routes behind
/// one cpp-httplib server.
///
///   Server server(options);   // opens the store (runs left queued/running → interrupted), starts the workers
///   int port = server.bind(); // the port (an ephemeral one for port 0)
///   server.listen();          // serves until stop()
///   server.stop();            // from any thread: running runs end interrupted, streams end, listen() returns
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "server/event_hub.hpp"
#include "server/executor.hpp"
#include "server/routes.hpp"

namespace wsmoe::server {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                      ///< 0: any free port
  std::string data_dir = "./wsmoe-data";
  std::string token;                    ///< required for a host other than loopback
  std::string static_dir;               ///< empty: the embedded dashboard
  int http_threads = 16;                ///< for requests, on top of one per event stream
  std::chrono::seconds read_timeout{10};
  std::chrono::seconds write_timeout{10};
  std::chrono::seconds keep_alive_timeout{5};
  ExecutorOptions executor;
  EventHubOptions events;
  ApiOptions api;                       ///< api.token is set from `token`
};

/// A setting that cannot work (a non-loopback host without a token, a missing --static-dir,
/// a data folder in use by another server): `wsmoe serve` exits with status 2.
class ServerConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Whether `host` is a loopback address (127.0.0.0/8, ::1, localhost).
bool is_loopback_host(const std::string& host);

class Server {
 public:
  /// Throws ServerConfigError for unusable options, other exceptions when the store cannot be opened.
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds the listening socket; returns the port. Throws ServerConfigError when it cannot.
  int bind();
  /// Serves until stop(). Call after bind().
  void listen();
  /// Stops serving; thread-safe and idempotent.
  void stop();

  [[nodiscard]] int port() const { return port_; }
  /// http://host:port/
  [[nodiscard]] std::string url() const;
  /// How many runs were marked interrupted at start-up.
  [[nodiscard]] int interrupted_at_start() const { return interrupted_at_start_; }
  [[nodiscard]] const StaticAssets& assets() const { return *assets_; }

 private:
  ServerOptions options_;
  int port_ = 0;
  int interrupted_at_start_ = 0;
  int lock_fd_ = -1;  ///< flock on data_dir/wsmoe.lock: one server per data folder
  int listen_fd_ = -1;  ///< the listening socket, once bind() made it
  std::unique_ptr<Store> store_;
  std::unique_ptr<EventHub> hub_;
  std::unique_ptr<Executor> executor_;
  std::unique_ptr<StaticAssets> assets_;
  std::unique_ptr<ServerContext> context_;
  std::unique_ptr<httplib::Server> http_;
  std::mutex stop_mutex_;
  bool stopped_ = false;
  std::atomic<bool> listening_{false};
};

}  // namespace wsmoe::server
