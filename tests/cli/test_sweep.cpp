// wsmoe sweep: sweep.csv and each cell's files, a failing cell, bad input, and byte-identical
// outputs under mpirun -np 1, 2 and 3 (when the binary was built with MPI).
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <vector>

#include "cli/cli_harness.hpp"

using wsmoe_test::lines;
using wsmoe_test::Outcome;
using wsmoe_test::run_wsmoe;
using wsmoe_test::slurp;
using wsmoe_test::split;
using wsmoe_test::TempDir;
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

/// Every file under `root`, relative to it.
std::set<std::string> files_under(const fs::path& root) {
  std::set<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(root))
    if (entry.is_regular_file()) names.insert(fs::relative(entry.path(), root).string());
  return names;
}

/// A file with the timing column blanked (the CSVs that have one).
std::string untimed(const fs::path& path) {
  const std::string text = slurp(path);
  return path.extension() == ".csv" && text.find("seconds") != std::string::npos ? without_column(text, "seconds") : text;
}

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
        "model_size_avg,ll_best,ll_avg,ll_std,rmse_best,rmse_avg,rmse_std,mse_best,mse_avg,mse_std,seconds,status,"
        "message");
  const char* const starts[] = {"1,1e-50,1,sine,wake_sleep,1,1,1e-50,1,", "2,1e-50,2,sine,wake_sleep,2,1,1e-50,1,",
                                "3,1e-60,1,sine,wake_sleep,1,1,1e-60,1,", "4,1e-60,2,sine,wake_sleep,2,1,1e-60,1,"};
  for (std::size_t c = 0; c < 4; ++c) {
    CHECK(csv[c + 1].rfind(starts[c], 0) == 0);
    CHECK(csv[c + 1].ends_with(",finished,"));
    CHECK(split(csv[c + 1]).size() == 22);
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
  CHECK(csv[2].rfind("2,100000,,,,,,,,,,,,,,,,,,failed,", 0) == 0);
  CHECK(csv[2].find("exceeds the number of training samples") != std::string::npos);
  CHECK(fs::exists(files.dir.path() / "out/cell-0001/model.json"));
  CHECK_FALSE(fs::exists(files.dir.path() / "out/cell-0002"));
  CHECK(result.out.find("1 finished, 1 failed") != std::string::npos);
  CHECK(result.out.find("cell-0002 failed: days (100000) exceeds") != std::string::npos);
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

TEST_CASE("under mpirun -np 1, 2 and 3 the outputs are byte-identical to the single-process sweep") {
#ifndef WSMOE_MPIEXEC
  MESSAGE("skipped: this wsmoe was built without MPI (WSMOE_MPI=OFF or MPI not found)");
#else
  // As root Open MPI needs the two variables; vader's single-copy mechanism needs ptrace rights that
  // containers often lack, and copying through shared memory instead works everywhere.
  const std::string mpirun =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none " +
      std::string(WSMOE_MPIEXEC) + " --oversubscribe -np ";
  const SweepFiles files("sweep-mpi", R"({"days": [1, 100000, 2], "online.splitting_threshold": [1e-50, 1e-60]})");
  const Outcome serial = run_wsmoe(files.args("grid", "serial"));
  REQUIRE_MESSAGE(serial.status == 0, serial.err);
  for (const int ranks : {1, 2, 3}) {
    CAPTURE(ranks);
    const std::string out = "np" + std::to_string(ranks);
    const Outcome result = run_wsmoe(files.args("grid", out), mpirun + std::to_string(ranks));
    REQUIRE_MESSAGE(result.status == 0, result.err);
    check_same_outputs(files.dir.path() / "serial", files.dir.path() / out);
    CHECK(result.out.find("6 cell(s), 4 finished, 2 failed") != std::string::npos);
  }
#endif
}
