// The validation keys in the profiles: the `default` profile validates by per_point_rmse on a holdout,
// the `thesis` profile (and every preset but Table 6.5's improved wake-sleep row) keeps the thesis' relative
// rule on the test set.
#include <doctest/doctest.h>

#include "experiment/config_json.hpp"
#include "experiment/config_schema.hpp"
#include "experiment/presets.hpp"
#include "experiment/runner.hpp"

using namespace wsmoe;

TEST_CASE("the default profile validates by per_point_rmse on a holdout; the thesis profile as the thesis") {
  const RunConfig defaults = profile_defaults(Profile::default_);
  CHECK(defaults.validation.rule == ValidationRule::per_point_rmse);
  CHECK(defaults.validation.data == ValidationData::holdout);
  CHECK(defaults.validation.tolerance == 0.05);
  CHECK(defaults.validation.rmse_tolerance == 0.05);
  CHECK(defaults.validation.holdout_fraction == 0.1);
  const RunConfig thesis = profile_defaults(Profile::thesis);
  CHECK(thesis.validation.rule == ValidationRule::relative);
  CHECK(thesis.validation.data == ValidationData::test);
  for (const Preset& preset : thesis_presets()) {
    CAPTURE(preset.name);
    const RunConfig config = parse_config(preset.config, ConfigSource::rest);
    // Table 6.5's improved wake-sleep row runs the default profile's night beside the thesis' rows, and
    // Table 6.4's improved rows run the default profile.
    const bool improved_night = preset.name == "table-6.5-wake-sleep-improved" || config.profile == Profile::default_;
    CHECK(config.validation.rule == (improved_night ? defaults.validation.rule : ValidationRule::relative));
    CHECK(config.validation.data == (improved_night ? defaults.validation.data : ValidationData::test));
  }
}

TEST_CASE("a default-profile run validates on each day's holdout, a thesis one on the test set") {
  for (const char* profile : {"default", "thesis"}) {
    CAPTURE(profile);
    const RunConfig config = parse_config({{"profile", profile}, {"trials", 1}, {"days", 2},
                                           {"optimization", {{"iterations", 3}}}},
                                          ConfigSource::cli);
    const RunResult result = run_experiment(config, RunOptions{});
    int validate_rows = 0;
    for (const CurveRow& row : result.trials.at(0).curves) {
      if (row.point.phase != Phase::validate) continue;
      ++validate_rows;
      REQUIRE(row.point.validation.has_value());
      // sine: 560 training points, 280 a day, 28 of them held out; 200 test points
      CHECK(row.point.validation->points == (std::string(profile) == "default" ? 28 : 200));
    }
    CHECK(validate_rows >= 2);
  }
}
