#include "server/server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <thread>

#include "server/httplib_include.hpp"

namespace wsmoe::server {

bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  in_addr address{};
  if (inet_pton(AF_INET, host.c_str(), &address) == 1) return (ntohl(address.s_addr) >> 24) == 127;
  return false;
}

namespace {

/// Takes an exclusive lock on data_dir/wsmoe.lock; returns the descriptor that holds it.
int lock_data_dir(const std::string& data_dir) {
  std::error_code error;
  std::filesystem::create_directories(data_dir, error);
  if (error) throw ServerConfigError("cannot create the data folder " + data_dir + ": " + error.message());
  const std::string path = (std::filesystem::path(data_dir) / "wsmoe.lock").string();
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw ServerConfigError("cannot open " + path + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    throw ServerConfigError("the data folder " + data_dir + " is in use by another wsmoe serve");
  }
  return fd;
}

}  // namespace

Server::Server(ServerOptions options) : options_(std::move(options)) {
  if (!is_loopback_host(options_.host) && options_.token.empty())
    throw ServerConfigError("refusing to listen on " + options_.host +
                            " without a token: pass --token or set WSMOE_TOKEN (then every /api route but "
                            "/api/health needs 'Authorization: Bearer <token>'), or listen on 127.0.0.1");
  try {
    assets_ = std::make_unique<StaticAssets>(options_.static_dir.empty() ? StaticAssets::embedded()
                                                                         : StaticAssets::directory(options_.static_dir));
  } catch (const std::runtime_error& e) {
    throw ServerConfigError(e.what());
  }
  lock_fd_ = lock_data_dir(options_.data_dir);
  try {
    store_ = std::make_unique<Store>(options_.data_dir);
    interrupted_at_start_ = store_->interrupt_unfinished();
  } catch (...) {
    ::close(lock_fd_);
    throw;
  }
  hub_ = std::make_unique<EventHub>(options_.events);
  Store& store = *store_;
  DatasetLookup lookup = [&store](const std::string& name) { return store.dataset_csv(name); };
  executor_ = std::make_unique<Executor>(store, *hub_, lookup, options_.executor);

  options_.api.token = options_.token;
  // Built in place: the context holds a mutex and cannot be moved.
  context_.reset(new ServerContext{options_.api, store, *executor_, *hub_, *assets_, lookup});

  http_ = std::make_unique<httplib::Server>();
  // One thread per event stream plus the request threads; beyond, connections wait for a thread.
  const std::size_t threads = options_.events.max_streams + static_cast<std::size_t>(std::max(1, options_.http_threads));
  http_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  http_->set_read_timeout(options_.read_timeout);
  http_->set_write_timeout(options_.write_timeout);
  http_->set_keep_alive_timeout(options_.keep_alive_timeout.count());
  http_->set_keep_alive_max_count(1000);
  // Some slack over the largest limit: bodies just over a limit reach the route, which names the limit.
  http_->set_payload_max_length(std::max(options_.api.max_body_bytes, options_.api.max_upload_bytes) + (64u << 10));
  http_->set_tcp_nodelay(true);
  // httplib 0.11 listens with a backlog of 5: a burst of connections overflows it and the kernel drops
  // them unanswered. Keep the listening socket, so that bind() can widen its backlog.
  http_->set_socket_options([this](socket_t sock) {
    httplib::default_socket_options(sock);
    listen_fd_ = sock;
  });
  register_routes(*http_, *context_);
}

Server::~Server() {
  stop();
  http_.reset();
  context_.reset();
  executor_.reset();
  hub_.reset();
  store_.reset();
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

int Server::bind() {
  if (options_.port == 0) {
    port_ = http_->bind_to_any_port(options_.host);
    if (port_ <= 0) throw ServerConfigError("cannot listen on " + options_.host);
  } else {
    if (!http_->bind_to_port(options_.host, options_.port))
      throw ServerConfigError("cannot listen on " + options_.host + ":" + std::to_string(options_.port) +
                              " (in use, or not an address of this machine)");
    port_ = options_.port;
  }
  constexpr int kListenBacklog = 1024;  // the kernel caps it at net.core.somaxconn
  if (listen_fd_ >= 0 && ::listen(listen_fd_, kListenBacklog) != 0)
    throw ServerConfigError(std::string("cannot listen: ") + std::strerror(errno));
  return port_;
}

void Server::listen() {
  {
    const std::lock_guard lock(stop_mutex_);
    if (stopped_) return;
    listening_ = true;
  }
  http_->listen_after_bind();
}

void Server::stop() {
  {
    const std::lock_guard lock(stop_mutex_);
    if (stopped_) return;
    stopped_ = true;
  }
  // Runs first, so their streams still get the final `interrupted` status; then the streams; then the sockets.
  executor_->shutdown();
  hub_->shutdown();
  if (listening_) {
    // listen() may not have started the loop yet: httplib's stop() only stops a running server.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!http_->is_running() && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    http_->stop();
  }
}

std::string Server::url() const {
  const bool ipv6 = options_.host.find(':') != std::string::npos && options_.host.front() != '[';
  return "http://" + (ipv6 ? "[" + options_.host + "]" : options_.host) + ":" + std::to_string(port_) + "/";
}

}  // namespace wsmoe::server
