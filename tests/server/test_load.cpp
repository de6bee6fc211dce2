// Load on loopback, bounded in count and time: 100 run submissions at once (a queue of 64: the rest are
// answered 429) while 50 clients follow the accepted runs' event streams. Every request is answered,
// every accepted run ends finished and is in the store with its curves, every stream sees its run's
// points in order and its final status. The figures are printed (docs/reliability.md quotes them).
// And clients that send a request too slowly are cut off at the read timeout without holding the server.
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <condition_variable>
#include <mutex>

#include "server_fixture.hpp"

using namespace wsmoe::test;

namespace {

constexpr int kPosts = 100;
constexpr int kStreams = 50;

/// A run of a few tens of milliseconds.
json small_run(int i) {
  return {{"trials", 1}, {"days", 1}, {"seed", i + 1}, {"optimization", {{"iterations", 3}}}, {"sleep", {{"max_cycles", 1}}}};
}

/// The ids accepted so far, handed to the stream clients as they come.
class AcceptedIds {
 public:
  void add(std::int64_t id) {
    {
      const std::lock_guard lock(mutex_);
      ids_.push_back(id);
    }
    changed_.notify_all();
  }
  void close() {
    {
      const std::lock_guard lock(mutex_);
      closed_ = true;
    }
    changed_.notify_all();
  }
  /// The `index`-th accepted id modulo how many there are once all are in; nothing when none was accepted.
  std::optional<std::int64_t> at(std::size_t index) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return index < ids_.size() || closed_; });
    if (index < ids_.size()) return ids_[index];
    if (ids_.empty()) return std::nullopt;
    return ids_[index % ids_.size()];
  }
  std::vector<std::int64_t> all() {
    const std::lock_guard lock(mutex_);
    return ids_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::int64_t> ids_;
  bool closed_ = false;
};

/// What one stream client saw.
struct StreamOutcome {
  std::int64_t run = 0;
  int status = 0;
  std::size_t curve_points = 0;
  bool in_order = true;
  std::string final_status;
};

}  // namespace

TEST_CASE("100 concurrent run submissions and 50 event streams: every request answered, every run accounted for") {
  TempDir dir;
  auto options = test_options(dir.str());
  options.http_threads = 16;
  options.events.max_streams = 64;
  options.executor.max_concurrent_runs = 2;
  options.executor.max_queue = 64;
  TestServer server(options);
  const auto start = std::chrono::steady_clock::now();

  AcceptedIds accepted;
  std::vector<int> post_status(kPosts, 0);
  std::vector<char> post_shaped(kPosts, 0);  // not vector<bool>: its elements share words, and threads write them
  std::atomic<int> posts_done{0};
  std::mutex errors_mutex;
  std::vector<std::string> errors;  // the requests that got no answer
  std::vector<std::thread> threads;
  for (int i = 0; i < kPosts; ++i) {
    threads.emplace_back([&, i] {
      httplib::Client client("127.0.0.1", server.port());
      client.set_read_timeout(std::chrono::seconds(60));
      const auto result = client.Post("/api/runs", small_run(i).dump(), "application/json");
      if (!result) {
        const std::lock_guard lock(errors_mutex);
        errors.push_back(httplib::to_string(result.error()));
      }
      if (result) {
        post_status[static_cast<std::size_t>(i)] = result->status;
        const json body = json::parse(result->body, nullptr, false);
        if (result->status == 202 && body.contains("id")) {
          post_shaped[static_cast<std::size_t>(i)] = 1;
          accepted.add(body.at("id").get<std::int64_t>());
        } else if (result->status == 429) {
          post_shaped[static_cast<std::size_t>(i)] = body.contains("error") && body.contains("field");
        }
      }
      if (++posts_done == kPosts) accepted.close();
    });
  }
  std::vector<StreamOutcome> streams(kStreams);
  for (int s = 0; s < kStreams; ++s) {
    threads.emplace_back([&, s] {
      StreamOutcome& outcome = streams[static_cast<std::size_t>(s)];
      const auto id = accepted.at(static_cast<std::size_t>(s));
      if (!id) return;
      outcome.run = *id;
      const StreamResult result = read_events(server.port(), *id);
      outcome.status = result.status;
      std::int64_t last = 0;
      for (const SseEvent& event : result.events) {
        if (event.name == "curve") {
          ++outcome.curve_points;
          const std::int64_t seq = std::stoll(event.id);
          outcome.in_order = outcome.in_order && seq > last;
          last = seq;
        } else if (event.name == "status") {
          outcome.final_status = json::parse(event.data).at("status").get<std::string>();
        }
      }
    });
  }
  for (auto& thread : threads) thread.join();

  int answered = 0, queued = 0, refused = 0;
  for (int i = 0; i < kPosts; ++i) {
    CAPTURE(i);
    CHECK(post_shaped[static_cast<std::size_t>(i)] != 0);  // a 202 with an id or a 429 in the error shape
    answered += post_status[static_cast<std::size_t>(i)] != 0;
    queued += post_status[static_cast<std::size_t>(i)] == 202;
    refused += post_status[static_cast<std::size_t>(i)] == 429;
  }
  for (const std::string& error : errors) INFO(error);
  CHECK_MESSAGE(answered == kPosts, (errors.empty() ? std::string() : errors.front()));
  CHECK(queued + refused == kPosts);
  CHECK(queued >= 64);  // the queue alone holds 64

  httplib::Client client = server.client();
  const std::vector<std::int64_t> ids = accepted.all();
  REQUIRE(static_cast<int>(ids.size()) == queued);
  std::size_t stored_points = 0;
  for (const std::int64_t id : ids) {
    CAPTURE(id);
    const json run = wait_for_status(client, id, {"finished", "failed", "cancelled", "interrupted"});
    CHECK(run.at("status") == "finished");
    stored_points += body_of(client.Get("/api/runs/" + std::to_string(id) + "/curves")).at("points").size();
  }
  CHECK(body_of(client.Get("/api/runs?limit=1000")).at("total") == queued);

  std::size_t streamed_points = 0;
  for (const StreamOutcome& outcome : streams) {
    CAPTURE(outcome.run);
    CHECK(outcome.status == 200);
    CHECK(outcome.in_order);
    CHECK(outcome.curve_points > 0);
    CHECK(outcome.final_status == "finished");
    streamed_points += outcome.curve_points;
  }
  const json health = body_of(client.Get("/api/health"));
  CHECK(health.at("event_streams") == 0);
  CHECK(health.at("runs") == json{{"queued", 0}, {"running", 0}});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  MESSAGE(kPosts << " POSTs: " << queued << " accepted (202), " << refused << " refused (429); " << ids.size()
                 << " runs finished with " << stored_points << " stored curve points; " << kStreams
                 << " streams received " << streamed_points << " points, each ending 'finished'; " << seconds << " s");
}

namespace {

/// A TCP connection to 127.0.0.1:port that sends `text` and then waits; returns the socket.
int open_slow_client(int port, const std::string& text) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0);
  REQUIRE(::send(fd, text.data(), text.size(), 0) == static_cast<ssize_t>(text.size()));
  return fd;
}

/// Whether the server closed `fd` within `timeout` (reads until end of stream or the timeout).
bool closed_within(int fd, std::chrono::seconds timeout) {
  timeval tv{static_cast<time_t>(timeout.count()), 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n == 0) return true;   // closed (after an error answer, if any)
    if (n < 0) return false;   // still open at the timeout
  }
}

}  // namespace

TEST_CASE("slow clients are cut off at the read timeout and do not hold the server") {
  TempDir dir;
  auto options = test_options(dir.str());
  options.http_threads = 2;
  options.events.max_streams = 1;
  options.read_timeout = std::chrono::seconds(1);
  TestServer server(options);
  // More stalled connections than the server has threads: a request line cut short, headers that never
  // end, a body shorter than its Content-Length.
  std::vector<int> stalled;
  for (int i = 0; i < 3; ++i) {
    stalled.push_back(open_slow_client(server.port(), "GET /api/hea"));
    stalled.push_back(open_slow_client(server.port(), "GET /api/health HTTP/1.1\r\nHost: x\r\n"));
    stalled.push_back(open_slow_client(server.port(),
                                       "POST /api/runs HTTP/1.1\r\nHost: x\r\nContent-Length: 100\r\n\r\n{\"tri"));
  }
  for (const int fd : stalled) {
    CHECK(closed_within(fd, std::chrono::seconds(10)));
    ::close(fd);
  }
  httplib::Client client = server.client();
  CHECK(body_of(client.Get("/api/health")).at("status") == "ok");
  CHECK(body_of(client.Get("/api/runs")).at("total") == 0);
}
