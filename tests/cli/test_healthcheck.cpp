// wsmoe healthcheck: exit 0 for a server that answers ok, 1 for none or an unhealthy one, 2 for bad options.
#include <doctest/doctest.h>

#include <cstdlib>
#include <mutex>

#include "cli/cli_harness.hpp"
#include "server/server_fixture.hpp"

using wsmoe_test::run_wsmoe;

namespace {

/// An HTTP server on a free loopback port answering /api/health with `status` and `body`,
/// recording the Authorization header it last received.
class FakeHealth {
 public:
  FakeHealth(int status, std::string body) {
    server_.Get("/api/health", [this, status, body](const httplib::Request& req, httplib::Response& res) {
      const std::lock_guard lock(mutex_);
      authorization_ = req.get_header_value("Authorization");
      res.status = status;
      res.set_content(body, "application/json");
    });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    while (!server_.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ~FakeHealth() {
    server_.stop();
    thread_.join();
  }
  FakeHealth(const FakeHealth&) = delete;
  FakeHealth& operator=(const FakeHealth&) = delete;

  [[nodiscard]] int port() const { return port_; }
  [[nodiscard]] std::string authorization() {
    const std::lock_guard lock(mutex_);
    return authorization_;
  }

 private:
  httplib::Server server_;
  int port_ = 0;
  std::thread thread_;
  std::mutex mutex_;
  std::string authorization_;
};

std::string port_option(int port) { return " --port " + std::to_string(port); }

}  // namespace

TEST_CASE("a running wsmoe serve is healthy, with and without a token") {
  wsmoe::test::TempDir dir;
  auto options = wsmoe::test::test_options(dir.str());
  options.token = "s3cret";
  wsmoe::test::TestServer server(options);

  const auto healthy = run_wsmoe("healthcheck" + port_option(server.port()));
  CHECK_MESSAGE(healthy.status == 0, healthy.err);
  CHECK(healthy.out.rfind("ok: wsmoe ", 0) == 0);
  CHECK(healthy.out.find("0 run(s) running, 0 queued\n") != std::string::npos);
  CHECK(healthy.err.empty());

  const auto with_token = run_wsmoe("healthcheck --host 127.0.0.1 --token s3cret" + port_option(server.port()));
  CHECK_MESSAGE(with_token.status == 0, with_token.err);
}

TEST_CASE("the token comes from --token or WSMOE_TOKEN and is sent as a bearer token") {
  FakeHealth fake(200, R"({"status":"ok","version":"9.9.9","runs":{"queued":2,"running":1}})");
  ::unsetenv("WSMOE_TOKEN");
  const auto plain = run_wsmoe("healthcheck" + port_option(fake.port()));
  CHECK(plain.status == 0);
  CHECK(plain.out == "ok: wsmoe 9.9.9 at 127.0.0.1:" + std::to_string(fake.port()) + ", 1 run(s) running, 2 queued\n");
  CHECK(fake.authorization().empty());

  CHECK(run_wsmoe("healthcheck --token abc" + port_option(fake.port())).status == 0);
  CHECK(fake.authorization() == "Bearer abc");

  ::setenv("WSMOE_TOKEN", "from-env", 1);
  CHECK(run_wsmoe("healthcheck" + port_option(fake.port())).status == 0);
  CHECK(fake.authorization() == "Bearer from-env");
  CHECK(run_wsmoe("healthcheck --token given" + port_option(fake.port())).status == 0);
  CHECK(fake.authorization() == "Bearer given");
  ::unsetenv("WSMOE_TOKEN");
}

TEST_CASE("the address comes from --host and --port, else from WSMOE_HOST and WSMOE_PORT, as wsmoe serve's") {
  FakeHealth fake(200, R"({"status":"ok","version":"9.9.9","runs":{"queued":0,"running":0}})");
  const std::string port = std::to_string(fake.port());
  const std::string healthy = "ok: wsmoe 9.9.9 at 127.0.0.1:" + port + ", 0 run(s) running, 0 queued\n";
  ::setenv("WSMOE_PORT", port.c_str(), 1);
  const auto from_port = run_wsmoe("healthcheck");
  CHECK_MESSAGE(from_port.status == 0, from_port.err);
  CHECK(from_port.out == healthy);
  // docker/Dockerfile's setting: a server listening on every address is asked on loopback.
  ::setenv("WSMOE_HOST", "0.0.0.0", 1);
  const auto from_both = run_wsmoe("healthcheck");
  CHECK_MESSAGE(from_both.status == 0, from_both.err);
  CHECK(from_both.out == healthy);

  // A given option wins over its variable (the fake listens on 127.0.0.1 only, not on ::1).
  ::setenv("WSMOE_HOST", "::1", 1);
  CHECK(run_wsmoe("healthcheck --timeout 2").status == 1);
  CHECK(run_wsmoe("healthcheck --host 0.0.0.0").status == 0);
  ::unsetenv("WSMOE_HOST");

  // A variable that is not a port is bad input for both commands, and the message names it. (serve would
  // refuse 0.0.0.0 without a token if it ignored the variable, rather than listen.)
  ::setenv("WSMOE_PORT", "70000", 1);
  ::unsetenv("WSMOE_TOKEN");
  wsmoe::test::TempDir dir;
  const std::vector<std::string> commands{"healthcheck", "serve --host 0.0.0.0 --data-dir " + dir.str()};
  for (const std::string& command : commands) {
    const auto outcome = run_wsmoe(command);
    INFO(command);
    CHECK(outcome.status == 2);
    CHECK(outcome.err.find("$WSMOE_PORT") != std::string::npos);
  }
  // A given --port wins: the variable is then read neither for this command nor for serve's --port.
  CHECK(run_wsmoe("healthcheck" + port_option(fake.port())).status == 0);
  ::unsetenv("WSMOE_PORT");
}

TEST_CASE("no server, an error status or an answer that is not ok: exit 1 with one line saying why") {
  int closed_port = 0;
  {
    wsmoe::test::TempDir dir;
    wsmoe::test::TestServer server(wsmoe::test::test_options(dir.str()));
    closed_port = server.port();
  }
  const auto none = run_wsmoe("healthcheck --timeout 2" + port_option(closed_port));
  CHECK(none.status == 1);
  CHECK(none.out.empty());
  CHECK(none.err.rfind("unhealthy: wsmoe serve at 127.0.0.1:" + std::to_string(closed_port) + ": no answer: ", 0) == 0);

  struct Case {
    int status;
    std::string body;
    std::string reason;
  };
  for (const Case& c : std::vector<Case>{{503, R"({"status":"ok"})", "HTTP status 503"},
                                         {200, "<html>", "the answer is not JSON"},
                                         {200, R"({"status":"starting"})", "the answer's status is not \"ok\""},
                                         {200, "[1]", "the answer's status is not \"ok\""}}) {
    FakeHealth fake(c.status, c.body);
    const auto outcome = run_wsmoe("healthcheck" + port_option(fake.port()));
    INFO(c.body);
    CHECK(outcome.status == 1);
    CHECK(outcome.err == "unhealthy: wsmoe serve at 127.0.0.1:" + std::to_string(fake.port()) + ": " + c.reason + "\n");
  }
}

TEST_CASE("bad options exit with status 2") {
  CHECK(run_wsmoe("healthcheck --port 0").status == 2);
  CHECK(run_wsmoe("healthcheck --port 70000").status == 2);
  CHECK(run_wsmoe("healthcheck --timeout 0").status == 2);
}
