// kill -9 during a run: a server in a child process is killed with SIGKILL
// while one run runs and another waits; a new server on the same data folder
// finds the finished run intact, the others interrupted, the store clean.
// (The fork comes first, before this process has any thread.)
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "experiment/outputs.hpp"
#include "server/sqlite.hpp"
#include "server_fixture.hpp"

using namespace wsmoe::test;

namespace {

/// The child: serves on an ephemeral port, writes the port to `fd`, serves until killed.
[[noreturn]] void serve_in_child(const std::string& data_dir, int fd) {
  try {
    wsmoe::server::Server server(test_options(data_dir));
    const int port = server.bind();
    if (::write(fd, &port, sizeof port) != sizeof port) ::_exit(3);
    server.listen();
  } catch (...) {
    ::_exit(4);
  }
  ::_exit(0);
}

}  // namespace

TEST_CASE("SIGKILL mid-run, then a restart on the same data folder") {
  TempDir dir;
  int pipe_fds[2];
  REQUIRE(::pipe(pipe_fds) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::close(pipe_fds[0]);
    serve_in_child(dir.str(), pipe_fds[1]);
  }
  ::close(pipe_fds[1]);
  int port = 0;
  REQUIRE(::read(pipe_fds[0], &port, sizeof port) == static_cast<ssize_t>(sizeof port));
  ::close(pipe_fds[0]);

  std::int64_t finished = 0, running = 0, queued = 0;
  std::map<std::string, std::string> files;
  {
    httplib::Client client("127.0.0.1", port);
    client.set_read_timeout(std::chrono::seconds(30));
    finished = start_run(client, {{"trials", 2}, {"days", 2}});
    wait_until_finished(client, finished);
    for (const std::string& name : wsmoe::run_file_names())
      files[name] = client.Get("/api/runs/" + std::to_string(finished) + "/" + name)->body;
    running = start_run(client, slow_config());
    queued = start_run(client, {{"trials", 1}});
    wait_for_status(client, running, {"running"});
    REQUIRE(eventually([&] {
      return body_of(client.Get("/api/runs/" + std::to_string(running) + "/curves")).at("points").size() > 20;
    }));
  }
  REQUIRE(::kill(child, SIGKILL) == 0);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CHECK(WIFSIGNALED(status));

  {
    wsmoe::server::Database db((dir.path() / "wsmoe.sqlite").string());
    auto check = db.prepare("PRAGMA integrity_check");
    REQUIRE(check.step());
    CHECK(check.text(0) == "ok");
  }

  TestServer server(test_options(dir.str()));
  httplib::Client client = server.client();
  CHECK(get_run(client, finished).at("status") == "finished");
  for (const auto& [name, content] : files) {
    CAPTURE(name);
    CHECK(client.Get("/api/runs/" + std::to_string(finished) + "/" + name)->body == content);
  }
  CHECK(get_run(client, running).at("status") == "interrupted");
  CHECK(get_run(client, queued).at("status") == "interrupted");
  const json points = body_of(client.Get("/api/runs/" + std::to_string(running) + "/curves")).at("points");
  CHECK(points.size() > 0);
  for (std::size_t i = 0; i < points.size(); ++i) CHECK(points[i].at("seq") == static_cast<std::int64_t>(i + 1));

  const auto retried = client.Post("/api/runs/" + std::to_string(queued) + "/retry");
  REQUIRE(retried->status == 202);
  wait_until_finished(client, json::parse(retried->body).at("id").get<std::int64_t>());
}
