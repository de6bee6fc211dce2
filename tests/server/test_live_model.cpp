// A running trial's live model (LiveRun::model, served by GET /model and /predict and sent as `model`
// events) carries the statistics its trial standardised with, from the runner itself, before the
// trial ends, and the same ones after.
#include "experiment/config_json.hpp"
#include "experiment/runner.hpp"
#include "server/event_hub.hpp"
#include "server/live_run.hpp"
#include "server/store.hpp"
#include "server_fixture.hpp"

using namespace wsmoe;
using namespace wsmoe::test;

namespace {

/// Forwards to a LiveRun and reads its live model of trial 0 after trial 0's first day.
class Probe final : public RunListener {
 public:
  explicit Probe(server::LiveRun& live) : live_(live) {}
  void on_trial_started(int trial) override { live_.on_trial_started(trial); }
  void on_trial_prepared(int trial, const std::optional<Standardizer>& s, const OnlineOptions& online) override {
    live_.on_trial_prepared(trial, s, online);
  }
  void on_phase(int trial, int day, Phase phase) override { live_.on_phase(trial, day, phase); }
  void on_curve(const CurveRow& row, const Model& model) override { live_.on_curve(row, model); }
  void on_day_done(int trial, int day, const Model& model) override {
    live_.on_day_done(trial, day, model);
    if (trial == 0 && day == 1) during = live_.model(0);
  }
  void on_trial_finished(const TrialResult& result) override { live_.on_trial_finished(result); }

  std::optional<SavedModel> during;

 private:
  server::LiveRun& live_;
};

void check_same(const Standardizer& a, const Standardizer& b) {
  CHECK(a.input_mean == b.input_mean);
  CHECK(a.input_std == b.input_std);
  CHECK(a.output_mean == b.output_mean);
  CHECK(a.output_std == b.output_std);
}

}  // namespace

TEST_CASE("the live model of a standardised trial predicts through that trial's statistics, during and after") {
  TempDir dir;
  server::Store store(dir.str());
  server::EventHub hub;
  const json document = {{"dataset", "nelson"}, {"trials", 2}, {"days", 2}, {"standardize", true}, {"threads", 1}};
  const RunConfig config = parse_config(document, ConfigSource::cli);
  const std::int64_t id = store.create_run(document, std::nullopt);
  server::LiveRun live(id, config, store, hub, {});
  Probe probe(live);
  RunOptions options;
  options.listener = &probe;
  const RunResult result = run_experiment(config, options);

  REQUIRE(probe.during.has_value());
  REQUIRE(probe.during->standardizer.has_value());
  REQUIRE(result.trials[0].standardizer.has_value());
  check_same(*probe.during->standardizer, *result.trials[0].standardizer);
  for (int t = 0; t < 2; ++t) {
    const auto after = live.model(t);
    REQUIRE(after.has_value());
    REQUIRE(after->standardizer.has_value());
    check_same(*after->standardizer, *result.trials[static_cast<std::size_t>(t)].standardizer);
  }
}

TEST_CASE("the live model of a trial without standardize has no statistics") {
  TempDir dir;
  server::Store store(dir.str());
  server::EventHub hub;
  const json document = {{"trials", 1}, {"days", 1}, {"standardize", false}};
  const RunConfig config = parse_config(document, ConfigSource::cli);
  server::LiveRun live(store.create_run(document, std::nullopt), config, store, hub, {});
  RunOptions options;
  options.listener = &live;
  run_experiment(config, options);
  const auto model = live.model(0);
  REQUIRE(model.has_value());
  CHECK_FALSE(model->standardizer.has_value());
}
