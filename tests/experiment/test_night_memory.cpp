// Issue 15's d8 set-up: y = sin πx₁ + x₂x₃ + 0.5x₈, four days in order along x₁. With the thesis' night
// (today's points only) the night refitted the experts whose wide gates reach today's points to today's
// data and ended more than twice as bad as online learning alone; with remembered evidence (the default
// profile's) every expert's earlier region keeps pulling on its line, and the night ends no worse than
// the day's learning and forgets less.
#include <doctest/doctest.h>

#include "experiment/config_json.hpp"
#include "experiment/runner.hpp"

using namespace wsmoe;
using nlohmann::json;

namespace {

RunResult run(const std::string& method, const std::string& evidence) {
  const json config = {{"dataset", "d8"},         {"method", method}, {"trials", 3},
                       {"days", 4},               {"split", "contiguous"},
                       {"optimization", {{"evidence", evidence}}}};
  return run_experiment(parse_config(config, ConfigSource::rest), {});
}

}  // namespace

TEST_CASE("d8 in four days along x1: a night that remembers ends no worse than online-only, one that does not does") {
  const RunResult online = run("online", "remembered");
  const RunResult remembered = run("wake_sleep", "remembered");
  const RunResult today = run("wake_sleep", "today");
  MESSAGE("RMSE avg: online ", online.summary.rmse_avg, ", remembered ", remembered.summary.rmse_avg, ", today ",
          today.summary.rmse_avg, "; bwt_rel avg: remembered ", *remembered.summary.bwt_rel_avg, ", today ",
          *today.summary.bwt_rel_avg);
  // Measured (10 trials, docs/continual.md): online 0.219, remembered 0.211, today 0.521.
  CHECK(remembered.summary.rmse_avg <= 1.05 * online.summary.rmse_avg);
  CHECK(today.summary.rmse_avg > 1.25 * online.summary.rmse_avg);  // the defect the option fixes
  CHECK(*remembered.summary.bwt_rel_avg < *today.summary.bwt_rel_avg);
}
