#pragma once
// Runs the built `wsmoe` binary and captures its exit status, stdout and stderr.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

namespace wsmoe_test {

struct Outcome {
  int status = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

/// A fresh folder under the system temp dir, removed at scope exit.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() / ("wsmoe-test-" + name + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// The lines of a text, without their line breaks.
inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

/// The cells of a CSV line (no quoting).
inline std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

/// The CSV with the named column blanked in every row.
inline std::string without_column(const std::string& csv, const std::string& column) {
  const auto rows = lines(csv);
  const auto header = split(rows.at(0));
  const auto at = std::find(header.begin(), header.end(), column) - header.begin();
  std::string out;
  for (const auto& row : rows) {
    auto cells = split(row);
    if (at < static_cast<long>(cells.size())) cells[static_cast<std::size_t>(at)] = "";
    for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
    out += "\n";
  }
  return out;
}

/// Every regular file under `root`, relative to it (none when it does not exist).
inline std::set<std::string> files_under(const std::filesystem::path& root) {
  std::set<std::string> names;
  if (!std::filesystem::exists(root)) return names;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root))
    if (entry.is_regular_file()) names.insert(std::filesystem::relative(entry.path(), root).string());
  return names;
}

/// A file with its timing column blanked (the CSVs that have one).
inline std::string untimed(const std::filesystem::path& path) {
  const std::string text = slurp(path);
  return path.extension() == ".csv" && text.find("seconds") != std::string::npos ? without_column(text, "seconds") : text;
}

/// The files a `wsmoe` command's stdout and stderr go to (fresh names; removed at scope exit).
class CapturedOutput {
 public:
  CapturedOutput() {
    static int counter = 0;
    const auto base = std::filesystem::temp_directory_path() /
                      ("wsmoe-cli-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    out_ = base.string() + ".out";
    err_ = base.string() + ".err";
  }
  ~CapturedOutput() {
    std::filesystem::remove(out_);
    std::filesystem::remove(err_);
  }
  CapturedOutput(const CapturedOutput&) = delete;
  CapturedOutput& operator=(const CapturedOutput&) = delete;

  /// The shell command running `wsmoe <args>` with its output going to the files;
  /// `launcher` (e.g. "mpirun -np 2") goes before the binary.
  [[nodiscard]] std::string command(const std::string& args, const std::string& launcher) const {
    return launcher + (launcher.empty() ? "" : " ") + std::string(WSMOE_BINARY) + " " + args + " >" + out_ + " 2>" + err_ +
           " </dev/null";
  }
  /// The outcome of a command that exited with the wait status `raw`.
  [[nodiscard]] Outcome outcome(int raw) const {
    return Outcome{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out_), slurp(err_)};
  }

 private:
  std::string out_, err_;
};

/// `wsmoe <args>` with stdout and stderr captured through files.
/// `launcher` (e.g. "mpirun -np 2") goes before the binary.
inline Outcome run_wsmoe(const std::string& args, const std::string& launcher = "") {
  const CapturedOutput output;
  return output.outcome(std::system(output.command(args, launcher).c_str()));
}

/// The processes descending from `root` (its children, theirs, …), from /proc.
inline std::vector<pid_t> descendants(pid_t root) {
  std::multimap<pid_t, pid_t> children;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", error)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || !std::all_of(name.begin(), name.end(), [](unsigned char c) { return std::isdigit(c); })) continue;
    // /proc/PID/stat: "pid (comm) state ppid …", comm may hold spaces and parentheses.
    const std::string stat = slurp(entry.path() / "stat");
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 1));
    char state = 0;
    pid_t parent = 0;
    if (rest >> state >> parent) children.emplace(parent, static_cast<pid_t>(std::stol(name)));
  }
  std::vector<pid_t> found;
  std::vector<pid_t> pending{root};
  while (!pending.empty()) {
    const pid_t pid = pending.back();
    pending.pop_back();
    for (auto [it, end] = children.equal_range(pid); it != end; ++it) {
      found.push_back(it->second);
      pending.push_back(it->second);
    }
  }
  return found;
}

/// `wsmoe <args>` (after `launcher`) started in the background through /bin/sh, stdout and stderr to
/// files, for tests that act on it while it runs. What still runs of it is killed at scope exit.
class BackgroundWsmoe {
 public:
  explicit BackgroundWsmoe(const std::string& args, const std::string& launcher = "") {
    const std::string command = output_.command(args, launcher);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~BackgroundWsmoe() {
    if (pid_ <= 0 || ended_) return;
    kill_all(SIGKILL);
    int raw = 0;
    ::waitpid(pid_, &raw, 0);
  }
  BackgroundWsmoe(const BackgroundWsmoe&) = delete;
  BackgroundWsmoe& operator=(const BackgroundWsmoe&) = delete;

  [[nodiscard]] bool started() const { return pid_ > 0; }

  /// The processes started under it whose environment holds `variable` exactly ("OMPI_COMM_WORLD_RANK=2").
  [[nodiscard]] std::vector<pid_t> processes_with(const std::string& variable) const {
    std::vector<pid_t> found;
    for (const pid_t pid : descendants(pid_)) {
      const std::string environment = slurp("/proc/" + std::to_string(pid) + "/environ");
      std::istringstream in(environment);
      for (std::string entry; std::getline(in, entry, '\0');)
        if (entry == variable) found.push_back(pid);
    }
    return found;
  }

  /// Sends `signal` to it and to every process under it.
  void kill_all(int signal) const {
    for (const pid_t pid : descendants(pid_)) ::kill(pid, signal);
    ::kill(pid_, signal);
  }

  /// Its outcome once it has ended, waiting at most `timeout`; nullopt while it still runs.
  std::optional<Outcome> wait_for(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      int raw = 0;
      if (::waitpid(pid_, &raw, WNOHANG) == pid_) {
        ended_ = true;
        return output_.outcome(raw);
      }
      if (std::chrono::steady_clock::now() > deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

 private:
  CapturedOutput output_;
  pid_t pid_ = -1;
  bool ended_ = false;
};

}  // namespace wsmoe_test
