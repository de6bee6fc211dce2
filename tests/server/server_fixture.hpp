#pragma once
// A real `wsmoe serve` inside the test process: a Server on 127.0.0.1 and an
// ephemeral port, a temporary data folder, and an httplib client; plus helpers
// to start runs, wait for them and read event streams.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "server/server.hpp"

namespace wsmoe::test {

using nlohmann::json;
namespace fs = std::filesystem;

/// Turns a store of this version into what schema version 3 was (before the curves' validation columns),
/// for the migration tests; they set the version they simulate.
inline constexpr const char* kToSchemaVersion3 = R"sql(
  ALTER TABLE curves DROP COLUMN val_points;
  ALTER TABLE curves DROP COLUMN val_ll_before;
  ALTER TABLE curves DROP COLUMN val_ll_after;
  ALTER TABLE curves DROP COLUMN val_rmse_before;
  ALTER TABLE curves DROP COLUMN val_rmse_after;
  ALTER TABLE curves DROP COLUMN val_reason;
)sql";

/// A temporary folder, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::random_device seed;
    path_ = fs::temp_directory_path() / ("wsmoe-server-test-" + std::to_string(seed()) + std::to_string(seed()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code error;
    fs::remove_all(path_, error);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }
  [[nodiscard]] std::string str() const { return path_.string(); }

 private:
  fs::path path_;
};

/// Options for tests: loopback, any port, short heartbeats and ticks.
inline server::ServerOptions test_options(const std::string& data_dir) {
  server::ServerOptions options;
  options.host = "127.0.0.1";
  options.port = 0;
  options.data_dir = data_dir;
  options.http_threads = 8;
  options.events.max_streams = 8;
  options.api.heartbeat = std::chrono::milliseconds(300);
  options.executor.tick = std::chrono::milliseconds(20);
  return options;
}

/// A server listening on its own thread until destroyed.
class TestServer {
 public:
  explicit TestServer(server::ServerOptions options) : server_(std::make_unique<server::Server>(std::move(options))) {
    port_ = server_->bind();
    thread_ = std::thread([this] { server_->listen(); });
  }
  ~TestServer() { stop(); }
  TestServer(const TestServer&) = delete;
  TestServer& operator=(const TestServer&) = delete;

  /// Stops and joins; the server's data stays on disk.
  void stop() {
    if (!server_) return;
    server_->stop();
    if (thread_.joinable()) thread_.join();
    server_.reset();
  }

  [[nodiscard]] int port() const { return port_; }
  [[nodiscard]] httplib::Client client() const {
    httplib::Client client("127.0.0.1", port_);
    client.set_read_timeout(std::chrono::seconds(30));
    return client;
  }

 private:
  std::unique_ptr<server::Server> server_;
  int port_ = 0;
  std::thread thread_;
};

/// The parsed JSON body of a response (CHECKs that it is JSON).
inline json body_of(const httplib::Result& result) {
  REQUIRE(result);
  json body;
  CHECK_NOTHROW(body = json::parse(result->body));
  return body;
}

/// CHECKs the status and the error shape {"error": message, "field": path or null} of an answer;
/// returns the error's field (empty for null).
inline std::string expect_error(const httplib::Result& result, int status) {
  REQUIRE(result);
  INFO(result->body.substr(0, 500));
  CHECK(result->status == status);
  CHECK(result->get_header_value("Content-Type") == "application/json");
  json body;
  REQUIRE_NOTHROW(body = json::parse(result->body));
  CHECK(body.at("error").is_string());
  CHECK(!body.at("error").get<std::string>().empty());
  REQUIRE(body.contains("field"));
  CHECK((body.at("field").is_null() || body.at("field").is_string()));
  return body.at("field").is_null() ? "" : body.at("field").get<std::string>();
}

/// POST /api/runs; REQUIREs 202 and returns the new id.
inline std::int64_t start_run(httplib::Client& client, const json& config) {
  const auto result = client.Post("/api/runs", config.dump(), "application/json");
  REQUIRE(result);
  INFO(result->body);
  REQUIRE(result->status == 202);
  return json::parse(result->body).at("id").get<std::int64_t>();
}

/// GET /api/runs/{id}.
inline json get_run(httplib::Client& client, std::int64_t id) {
  const auto result = client.Get("/api/runs/" + std::to_string(id));
  REQUIRE(result);
  REQUIRE(result->status == 200);
  return json::parse(result->body);
}

/// Polls until the run's status is one of `statuses`; FAILs after `timeout`.
inline json wait_for_status(httplib::Client& client, std::int64_t id, const std::set<std::string>& statuses,
                            std::chrono::seconds timeout = std::chrono::seconds(120)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    json run = get_run(client, id);
    if (statuses.contains(run.at("status").get<std::string>())) return run;
    if (std::chrono::steady_clock::now() > deadline) {
      FAIL("run " << id << " is still " << run.at("status") << " after the timeout");
      return run;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

inline json wait_until_finished(httplib::Client& client, std::int64_t id) {
  json run = wait_for_status(client, id, {"finished", "failed", "cancelled", "interrupted"});
  INFO(run.dump());
  REQUIRE(run.at("status") == "finished");
  return run;
}

/// Waits until `condition` holds, polling; false after `timeout`.
inline bool eventually(const std::function<bool()>& condition,
                       std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

/// A run long enough to be seen running, queued and cancelled (about 2 s in a native build on a 2-core
/// EPYC, many times that under the sanitizers); cancellation is quick (every EM iteration checks for it).
/// Six trials on one thread: a night's iterations stop computing once the model settles, so days and
/// iterations alone no longer make a run long.
inline json slow_config() {
  return {{"profile", "thesis"}, {"trials", 6}, {"threads", 1}, {"days", 500}, {"optimization", {{"iterations", 200}}}};
}

/// One parsed Server-Sent Event.
struct SseEvent {
  std::string name;
  std::string id;
  std::string data;
};

/// Splits an SSE byte stream into events (comment lines are counted, not returned).
class SseParser {
 public:
  /// Feeds bytes; complete events are appended to `events`.
  void feed(const char* data, std::size_t size) {
    buffer_.append(data, size);
    for (;;) {
      const std::size_t end = buffer_.find("\n\n");
      if (end == std::string::npos) return;
      const std::string block = buffer_.substr(0, end);
      buffer_.erase(0, end + 2);
      SseEvent event;
      bool any = false;
      std::size_t start = 0;
      while (start <= block.size()) {
        std::size_t stop = block.find('\n', start);
        if (stop == std::string::npos) stop = block.size();
        const std::string line = block.substr(start, stop - start);
        start = stop + 1;
        if (line.empty()) continue;
        if (line.front() == ':') {
          ++comments;
          continue;
        }
        const std::size_t colon = line.find(':');
        const std::string field = line.substr(0, colon);
        std::string value = colon == std::string::npos ? "" : line.substr(colon + 1);
        if (!value.empty() && value.front() == ' ') value.erase(0, 1);
        if (field == "event") event.name = value, any = true;
        else if (field == "id") event.id = value, any = true;
        else if (field == "data") event.data += value, any = true;
      }
      if (any && !event.name.empty()) events.push_back(event);
    }
  }
  std::vector<SseEvent> events;
  int comments = 0;

 private:
  std::string buffer_;
};

/// Reads a run's event stream to its end (or until `stop` returns true for the events so far).
struct StreamResult {
  int status = 0;
  std::vector<SseEvent> events;
  int comments = 0;
  std::string content_type;
};

inline StreamResult read_events(int port, std::int64_t id, const httplib::Headers& headers = {},
                                const std::function<bool(const std::vector<SseEvent>&)>& stop = nullptr) {
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(std::chrono::seconds(60));
  StreamResult out;
  SseParser parser;
  const auto result = client.Get(
      "/api/runs/" + std::to_string(id) + "/events", headers,
      [&](const httplib::Response& response) {
        out.status = response.status;
        out.content_type = response.get_header_value("Content-Type");
        return true;
      },
      [&](const char* data, std::size_t size) {
        parser.feed(data, size);
        return !(stop && stop(parser.events));
      });
  if (result && out.status == 0) out.status = result->status;
  out.events = parser.events;
  out.comments = parser.comments;
  return out;
}

/// The events named `name`.
inline std::vector<SseEvent> named(const std::vector<SseEvent>& events, const std::string& name) {
  std::vector<SseEvent> out;
  for (const auto& e : events)
    if (e.name == name) out.push_back(e);
  return out;
}

/// A CSV with its `seconds` column(s) blanked, for comparing runs.
inline std::string without_seconds(const std::string& csv) {
  std::size_t start = 0;
  std::string out;
  int seconds_column = -1;
  bool header = true;
  while (start < csv.size()) {
    std::size_t end = csv.find('\n', start);
    if (end == std::string::npos) end = csv.size();
    const std::string line = csv.substr(start, end - start);
    start = end + 1;
    std::vector<std::string> cells;
    std::size_t from = 0;
    for (;;) {
      const std::size_t comma = line.find(',', from);
      cells.push_back(line.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
      if (comma == std::string::npos) break;
      from = comma + 1;
    }
    if (header) {
      for (std::size_t c = 0; c < cells.size(); ++c)
        if (cells[c] == "seconds") seconds_column = static_cast<int>(c);
      header = false;
    } else if (seconds_column >= 0 && seconds_column < static_cast<int>(cells.size())) {
      cells[static_cast<std::size_t>(seconds_column)] = "-";
    }
    for (std::size_t c = 0; c < cells.size(); ++c) out += (c ? "," : "") + cells[c];
    out += "\n";
  }
  return out;
}

}  // namespace wsmoe::test
