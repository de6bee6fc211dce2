// wsmoe sweep: sweep.csv and each cell's files, a failing cell, bad input, and — when the binary was
// built with MPI — byte-identical outputs under mpirun -np 1, 2 and 3, and a rank lost mid-sweep.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>
#include <chrono>
#include <csignal>
#include <optional>
#include <set>
#include <vector>

#include "cli/cli_harness.hpp"
#include "experiment/sweep.hpp"

using wsmoe_test::files_under;
using wsmoe_test::lines;
using wsmoe_test::Outcome;
using wsmoe_test::run_wsmoe;
using wsmoe_test::slurp;
using wsmoe_test::split;
using wsmoe_test::TempDir;
using wsmoe_test::untimed;
using wsmoe_test::without_column;
using wsmoe_test::write_text;
namespace fs = std::filesystem;

namespace {

// Tiny cells: one trial, two EM iterations, one sleep cycle.
const char* const kBase = R"({"trials": 1, "threads": 1, "optimization": {"iterations": 2}, "sleep": {"max_cycles": 1}})";

/// A folder with base.json and a spec file.
struct SweepFiles {
  explicit SweepFiles(const std::string& name, const std::string& spec, const std::string& base = kBase) : dir(name) {
    write_text(dir / "base.json", base);
    write_text(dir / "spec.json", spec);
  }
  [[nodiscard]] std::string args(const std::string& kind, const std::string& out) const {
    return "sweep --config " + dir / "base.json" + " --" + kind + " " + dir / "spec.json" + " --out " + dir / out;
  }
  TempDir dir;
};

/// Checks that two output folders hold the same files with the same bytes apart from `seconds`.
void check_same_outputs(const fs::path& a, const fs::path& b) {
  const auto names = files_under(a);
  REQUIRE(names == files_under(b));
  for (const std::string& name : names) CHECK_MESSAGE(untimed(a / name) == untimed(b / name), name);
}

}  // namespace

TEST_CASE("a grid sweep writes sweep.csv and each configuration's own files, identical to wsmoe run") {
  const SweepFiles files("sweep-grid", R"({"online.splitting_threshold": [1e-50, 1e-60], "days": [1, 2]})");
  const Outcome result = run_wsmoe(files.args("grid", "out"));
  REQUIRE_MESSAGE(result.status == 0, result.err);
  const auto csv = lines(slurp(files.dir.path() / "out/sweep.csv"));
  REQUIRE(csv.size() == 5);
  CHECK(csv[0] ==
        "cell,param.online.splitting_threshold,param.days,dataset,method,days,bounds,splitting_threshold,trials,"
        "model_size_avg,ll_best,ll_avg,ll_std,rmse_best,rmse_avg,rmse_std,mse_best,mse_avg,mse_std,seconds,bwt_avg,"
        "bwt_rel_avg,learning_avg,nmse_avg,nmse_max_avg,test_set,status,message");
  const char* const starts[] = {"1,1e-50,1,sine,wake_sleep,1,1,1e-50,1,", "2,1e-50,2,sine,wake_sleep,2,1,1e-50,1,",
                                "3,1e-60,1,sine,wake_sleep,1,1,1e-60,1,", "4,1e-60,2,sine,wake_sleep,2,1,1e-60,1,"};
  for (std::size_t c = 0; c < 4; ++c) {
    CHECK(csv[c + 1].rfind(starts[c], 0) == 0);
    CHECK(csv[c + 1].ends_with(",finished,"));
    CHECK(split(csv[c + 1]).size() == 28);
  }
  // The best configurations, printed as a table.
  CHECK(result.out.find("4 cell(s), 4 finished, 0 failed; best by rmse_avg (lower is better)") != std::string::npos);
  CHECK(result.out.find(" rank cell ") != std::string::npos);

  // cell-0004 is a plain `wsmoe run` of its configuration.
  const auto config = nlohmann::json::parse(slurp(files.dir.path() / "out/cell-0004/config.json")).at("config");
  CHECK(config.at("days") == 2);
  CHECK(config.at("online").at("splitting_threshold") == 1e-60);
  write_text(files.dir / "cell4.json",
             R"({"trials": 1, "threads": 1, "optimization": {"iterations": 2}, "sleep": {"max_cycles": 1},
                 "online": {"splitting_threshold": 1e-60}, "days": 2})");
  REQUIRE(run_wsmoe("run --config " + files.dir / "cell4.json" + " --out " + files.dir / "run4").status == 0);
  check_same_outputs(files.dir.path() / "out/cell-0004", files.dir.path() / "run4");
}

TEST_CASE("a random sweep draws the same points every time") {
  const SweepFiles files("sweep-random", R"({"samples": 3, "ranges": {
      "online.splitting_threshold": {"log_uniform": [1e-100, 1e-40]}, "days": {"int_uniform": [1, 3]}}})");
  REQUIRE(run_wsmoe(files.args("random", "a")).status == 0);
  REQUIRE(run_wsmoe(files.args("random", "b") + " --rank ll_avg").status == 0);
  const std::string a = slurp(files.dir.path() / "a/sweep.csv");
  CHECK(without_column(a, "seconds") == without_column(slurp(files.dir.path() / "b/sweep.csv"), "seconds"));
  const auto rows = lines(a);
  REQUIRE(rows.size() == 4);
  CHECK(rows[0].rfind("cell,param.online.splitting_threshold,param.days,dataset,", 0) == 0);
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const double threshold = std::stod(split(rows[r]).at(1));
    CHECK(threshold >= 1e-100);
    CHECK(threshold <= 1e-40);
  }
}

TEST_CASE("a cell that fails is a failed row; the others still run") {
  const SweepFiles files("sweep-failing", R"({"days": [2, 100000]})");
  const Outcome result = run_wsmoe(files.args("grid", "out"));
  REQUIRE_MESSAGE(result.status == 0, result.err);
  const auto csv = lines(slurp(files.dir.path() / "out/sweep.csv"));
  REQUIRE(csv.size() == 3);
  CHECK(csv[1].ends_with(",finished,"));
  CHECK(csv[2].rfind("2,100000,,,,,,,,,,,,,,,,,,,,,,,,failed,", 0) == 0);
  CHECK(csv[2].find("exceeds the number of training samples") != std::string::npos);
  CHECK(fs::exists(files.dir.path() / "out/cell-0001/model.json"));
  CHECK_FALSE(fs::exists(files.dir.path() / "out/cell-0002"));
  CHECK(result.out.find("1 finished, 1 failed") != std::string::npos);
  CHECK(result.out.find("cell-0002 failed: days (100000) exceeds") != std::string::npos);
}

TEST_CASE("a sweep refuses an --out folder that holds an earlier sweep's files, and leaves them as they were") {
  const SweepFiles files("sweep-reuse", R"({"days": [1, 2]})");
  REQUIRE(run_wsmoe(files.args("grid", "out")).status == 0);
  const std::string before = slurp(files.dir.path() / "out/sweep.csv");
  const Outcome again = run_wsmoe(files.args("grid", "out"));
  CHECK(again.status == 2);
  CHECK(again.err.find("already holds a sweep's files") != std::string::npos);
  CHECK(slurp(files.dir.path() / "out/sweep.csv") == before);
  CHECK(fs::exists(files.dir.path() / "out/cell-0001/model.json"));
  fs::create_directories(files.dir.path() / "other");
  write_text(files.dir / "other/notes.txt", "mine");  // a folder with other files is fine
  CHECK(run_wsmoe(files.args("grid", "other")).status == 0);
  CHECK(slurp(files.dir.path() / "other/notes.txt") == "mine");
}

TEST_CASE("bad input exits with status 2 and names the file and the field") {
  auto error_of = [](const std::string& spec, const std::string& kind, const std::string& base = kBase) {
    const SweepFiles files("sweep-bad", spec, base);
    const Outcome result = run_wsmoe(files.args(kind, "out"));
    CHECK(result.status == 2);
    CHECK_FALSE(fs::exists(files.dir.path() / "out"));
    return result.err;
  };
  std::string err = error_of(R"({"days": [1, 0]})", "grid");
  CHECK(err.find("spec.json: field 'grid.days[1]': cell 2 (days=0): days must be between 1 and") != std::string::npos);
  err = error_of(R"({"samples": 2, "ranges": {"online.splitting_threshold": {"log_uniform": [-1, 1]}}})", "random");
  CHECK(err.find("spec.json: field 'random.ranges.online.splitting_threshold.log_uniform'") != std::string::npos);
  err = error_of(R"({"days": [1]})", "grid", R"({"online": {"window": 0}})");
  CHECK(err.find("base.json: config key 'online.window': online.window must be at least 1") != std::string::npos);
  err = error_of("{\"days\": [1,\n 2", "grid");
  CHECK(err.find("spec.json: not valid JSON") != std::string::npos);
  CHECK(err.find("line 2") != std::string::npos);

  const SweepFiles files("sweep-args", R"({"days": [1]})");
  Outcome result = run_wsmoe("sweep --config " + files.dir / "base.json");
  CHECK(result.status == 2);
  CHECK(result.err.find("exactly one of --grid FILE and --random FILE") != std::string::npos);
  result = run_wsmoe(files.args("grid", "out") + " --rank rmse");
  CHECK(result.status == 2);
  CHECK(result.err.find("--rank must be one of") != std::string::npos);
  result = run_wsmoe("sweep --grid " + files.dir / "missing.json");
  CHECK(result.status == 2);
  CHECK(result.err.find("missing.json: cannot open file") != std::string::npos);
}

#ifdef WSMOE_MPIEXEC
namespace {

/// The launcher for `ranks` processes on this machine. As root Open MPI needs the first two variables;
/// vader's single-copy mechanism needs ptrace rights that containers often lack, and copying through
/// shared memory instead works everywhere.
std::string mpirun(int ranks) {
  return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none " +
         std::string(WSMOE_MPIEXEC) + " --oversubscribe -np " + std::to_string(ranks);
}

}  // namespace
#endif

TEST_CASE("under mpirun -np 1, 2 and 3 the outputs are byte-identical to the single-process sweep") {
#ifndef WSMOE_MPIEXEC
  MESSAGE("skipped: this wsmoe was built without MPI (WSMOE_MPI=OFF or MPI not found)");
#else
  const SweepFiles files("sweep-mpi", R"({"days": [1, 100000, 2], "online.splitting_threshold": [1e-50, 1e-60]})");
  const Outcome serial = run_wsmoe(files.args("grid", "serial"));
  REQUIRE_MESSAGE(serial.status == 0, serial.err);
  for (const int ranks : {1, 2, 3}) {
    CAPTURE(ranks);
    const std::string out = "np" + std::to_string(ranks);
    const Outcome result = run_wsmoe(files.args("grid", out), mpirun(ranks));
    REQUIRE_MESSAGE(result.status == 0, result.err);
    check_same_outputs(files.dir.path() / "serial", files.dir.path() / out);
    CHECK(result.out.find("6 cell(s), 4 finished, 2 failed") != std::string::npos);
  }
#endif
}

TEST_CASE("under mpirun, losing a rank aborts the sweep, naming it, after writing the cells already finished") {
#ifndef WSMOE_MPIEXEC
  MESSAGE("skipped: this wsmoe was built without MPI (WSMOE_MPI=OFF or MPI not found)");
#else
  // Far more cells than run before the kill (minutes of work if nothing stopped it): SIGKILL rank 2 as
  // soon as sweep.csv lists two cells, then the runtime stops the other ranks within about a second.
  constexpr int kCells = 2000;
  nlohmann::json seeds = nlohmann::json::array();
  for (int seed = 1; seed <= kCells; ++seed) seeds.push_back(seed);
  const SweepFiles files("sweep-lost-rank", nlohmann::json{{"seed", seeds}}.dump());
  const fs::path out = files.dir.path() / "out";
  wsmoe_test::BackgroundWsmoe sweep(files.args("grid", "out"), mpirun(3));
  REQUIRE(sweep.started());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  auto listed = [&out] { return lines(slurp(out / "sweep.csv")).size(); };
  std::optional<Outcome> result;
  while (listed() < 3 && !result && std::chrono::steady_clock::now() < deadline)
    result = sweep.wait_for(std::chrono::milliseconds(20));
  REQUIRE_MESSAGE(!result, "the sweep ended before rank 2 was killed: " << result->err);
  REQUIRE_MESSAGE(listed() >= 3, "the sweep wrote no two cells in two minutes");
  const std::vector<pid_t> rank2 = sweep.processes_with("OMPI_COMM_WORLD_RANK=2");
  REQUIRE(rank2.size() == 1);
  REQUIRE(::kill(rank2[0], SIGKILL) == 0);
  result = sweep.wait_for(std::chrono::seconds(60));
  REQUIRE_MESSAGE(result.has_value(), "the sweep still ran a minute after rank 2 was killed");
  INFO(result->err);

  CHECK(result->status != 0);
  // mpirun names the lost rank; rank 0 says how far the sweep got.
  CHECK(result->err.find("process rank 2 ") != std::string::npos);
  CHECK(result->err.find("exited on signal 9") != std::string::npos);
  CHECK(result->err.find("wsmoe sweep: aborted:") != std::string::npos);
  const std::string of = " of " + std::to_string(kCells) + " cells done";
  const auto at = result->err.find(of);
  REQUIRE(at != std::string::npos);
  const auto number = result->err.find_last_not_of("0123456789", at - 1) + 1;
  const std::size_t done = std::stoul(result->err.substr(number, at - number));
  CHECK(done >= 2);
  CHECK(done < static_cast<std::size_t>(kCells));

  // sweep.csv lists exactly those cells, each finished, and each has its complete folder — and nothing else is there.
  const auto csv = lines(slurp(out / "sweep.csv"));
  REQUIRE(csv.size() == done + 1);
  std::set<std::string> expected{"sweep.csv"};
  for (std::size_t r = 1; r < csv.size(); ++r) {
    const auto cells = split(csv[r]);
    CAPTURE(csv[r]);
    REQUIRE(cells.size() == 27);
    CHECK(cells.at(25) == "finished");
    const int cell = std::stoi(cells.at(0));
    const fs::path folder = out / wsmoe::cell_directory(cell);
    for (const char* name : {"config.json", "summary.csv", "trials.csv", "curves.csv", "retention.csv",
                             "predictions.csv", "model.json", "output_errors.csv"})
      expected.insert(fs::relative(folder / name, out).string());
    const auto config = nlohmann::json::parse(slurp(folder / "config.json"));
    CHECK(config.at("config").at("seed") == std::stoi(cells.at(1)));
    CHECK(cells.at(1) == std::to_string(cell));
    CHECK(lines(slurp(folder / "summary.csv")).size() == 2);
    CHECK_NOTHROW(nlohmann::json::parse(slurp(folder / "model.json")));
  }
  CHECK(files_under(out) == expected);
#endif
}
