// `wsmoe run --out` killed (SIGKILL) at seeded moments, from the start to after its end: every output
// file present is complete, byte for byte the one the uninterrupted run writes (but for the timing
// columns); only `*.tmp` files, which the next write replaces, can be partial.
#include <doctest/doctest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <random>
#include <string>
#include <thread>

#include "cli/cli_harness.hpp"

using namespace wsmoe_test;
namespace fs = std::filesystem;

namespace {

const char* const kArgs = "run --set trials=3 --set days=3 --set threads=1 --snapshots --out ";

}  // namespace

TEST_CASE("a run killed at any moment leaves each output file absent or complete") {
  TempDir dir("run-kill");
  const auto started = std::chrono::steady_clock::now();
  const Outcome reference = run_wsmoe(kArgs + dir / "reference");
  const auto full = std::chrono::steady_clock::now() - started;
  REQUIRE_MESSAGE(reference.status == 0, reference.err);
  const std::set<std::string> expected = files_under(dir.path() / "reference");
  REQUIRE(expected.size() > 7);

  std::mt19937 rng(2026);  // the kill moments: uniform over 0 … 1.2 × the uninterrupted run's time
  std::uniform_int_distribution<long> moment(0, std::chrono::duration_cast<std::chrono::microseconds>(full).count() * 6 / 5);
  int partial = 0, complete = 0, none = 0;
  for (int kill = 0; kill < 16; ++kill) {
    CAPTURE(kill);
    const std::string out = "killed-" + std::to_string(kill);
    BackgroundWsmoe run(kArgs + dir / out);
    REQUIRE(run.started());
    std::this_thread::sleep_for(std::chrono::microseconds(moment(rng)));
    run.kill_all(SIGKILL);
    (void)run.wait_for(std::chrono::seconds(30));
    const std::set<std::string> found = files_under(dir.path() / out);
    int final_files = 0;
    for (const std::string& name : found) {
      if (name.ends_with(".tmp")) continue;  // written before its rename: never read as output
      CAPTURE(name);
      REQUIRE(expected.count(name) == 1);
      CHECK(untimed(dir.path() / out / name) == untimed(dir.path() / "reference" / name));
      ++final_files;
    }
    if (final_files == 0) ++none;
    else if (final_files == static_cast<int>(expected.size())) ++complete;
    else ++partial;
  }
  MESSAGE("kills before any file: " << none << ", between files: " << partial << ", after the last: " << complete);
}
