// kill -9 during a run: a server in a child process is killed with SIGKILL
// while one run runs and another waits; a new server on the same data folder
// finds the finished run intact, the others interrupted, the store clean.
// (The fork comes first, before this process has any thread.) Then `wsmoe serve`
// itself, killed at seeded random moments round after round while runs and
// uploads arrive: each restart finds the store intact and every accepted run and
// upload accounted for.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <random>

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
  for (const auto& file : files) {
    const std::string& name = file.first;  // not a structured binding: CAPTURE captures it
    const std::string& content = file.second;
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

namespace {

/// `wsmoe serve --port 0` on `data_dir` in a child process (fork and exec, safe from a threaded parent).
struct ServeProcess {
  pid_t pid = -1;
  int port = 0;
};

ServeProcess spawn_serve(const std::string& data_dir) {
  int out[2];
  REQUIRE(::pipe(out) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    ::close(out[0]);
    ::close(out[1]);
    ::execl(WSMOE_BINARY, WSMOE_BINARY, "serve", "--port", "0", "--data-dir", data_dir.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(out[1]);
  // "wsmoe serve: listening on http://127.0.0.1:PORT/"
  std::string text;
  char c = 0;
  while (text.find('\n') == std::string::npos && ::read(out[0], &c, 1) == 1) text += c;
  ::close(out[0]);
  const std::size_t colon = text.rfind(':');
  REQUIRE_MESSAGE(colon != std::string::npos, text);
  return {pid, std::stoi(text.substr(colon + 1))};
}

void kill_and_reap(pid_t pid) {
  REQUIRE(::kill(pid, SIGKILL) == 0);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  CHECK(WIFSIGNALED(status));
}

std::string integrity_of(const TempDir& dir) {
  wsmoe::server::Database db((dir.path() / "wsmoe.sqlite").string());
  auto check = db.prepare("PRAGMA integrity_check");
  REQUIRE(check.step());
  return check.text(0);
}

}  // namespace

TEST_CASE("wsmoe serve killed at random moments, round after round: nothing accepted is lost") {
  constexpr int kRounds = 6;
  TempDir dir;
  std::mt19937 random(20261213);  // fixed: the same moments every time
  std::map<std::int64_t, std::string> finished_files;  // run → its summary.csv once finished
  std::set<std::int64_t> accepted;
  std::set<std::string> uploads;
  int kills_mid_run = 0;
  for (int round = 0; round < kRounds; ++round) {
    CAPTURE(round);
    const ServeProcess serve = spawn_serve(dir.str());
    {
      httplib::Client client("127.0.0.1", serve.port);
      client.set_read_timeout(std::chrono::seconds(30));
      // Two fast runs, one slow one, an upload; then the kill lands at a random moment up to 1.5 s later.
      for (const json& config : {json{{"trials", 2}, {"seed", round}}, slow_config(), json{{"trials", 1}, {"days", 3}}}) {
        const auto result = client.Post("/api/runs", config.dump(), "application/json");
        REQUIRE(result);
        REQUIRE(result->status == 202);
        accepted.insert(json::parse(result->body).at("id").get<std::int64_t>());
      }
      const std::string name = "upload" + std::to_string(round);
      const auto upload = client.Post("/api/datasets?name=" + name, "x,y\n0,0\n1,1\n2,4\n", "text/csv");
      REQUIRE(upload);
      REQUIRE(upload->status == 201);
      uploads.insert(name);
      std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 1500)(random)));
      kills_mid_run += body_of(client.Get("/api/health")).at("runs").at("running").get<int>() > 0;
    }
    kill_and_reap(serve.pid);
    CHECK(integrity_of(dir) == "ok");

    // A restart: every accepted run is there, finished or interrupted, never still queued or running;
    // runs finished in an earlier round keep their files; every upload is there.
    TestServer restarted(test_options(dir.str()));
    httplib::Client client = restarted.client();
    const json listed = body_of(client.Get("/api/runs?limit=1000"));
    CHECK(listed.at("total") == accepted.size());
    for (const json& run : listed.at("runs")) {
      const auto id = run.at("id").get<std::int64_t>();
      CAPTURE(id);
      CHECK(accepted.contains(id));
      const std::string status = run.at("status").get<std::string>();
      CHECK((status == "finished" || status == "interrupted"));
      if (status != "finished") continue;
      const std::string summary = client.Get("/api/runs/" + std::to_string(id) + "/summary.csv")->body;
      if (const auto before = finished_files.find(id); before != finished_files.end()) CHECK(before->second == summary);
      finished_files[id] = summary;
    }
    for (const std::string& name : uploads) CHECK(client.Get("/api/datasets/" + name)->status == 200);
  }
  CHECK(kills_mid_run > 0);
  MESSAGE(kRounds << " kills (" << kills_mid_run << " with a run running), " << accepted.size()
                  << " accepted runs and " << uploads.size() << " uploads all accounted for, "
                  << finished_files.size() << " finished runs intact; integrity_check ok after each");
}
