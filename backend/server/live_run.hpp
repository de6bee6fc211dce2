#pragma once
/// The state of one executing run, fed by the trial runner (a RunListener,
/// called from the trials' OpenMP threads):
/// - curve points get a per-run seq, wait in a batch, are stored in one
///   transaction per batch and only then published as `curve` events;
/// - progress (days done, each running trial's day and phase), published as
///   `progress` events when it changed;
/// - the latest model of each trial, copied under a lock, served live by
///   GET /model and /predict and published as `model` events, throttled;
/// - the stop flag that cancels the run.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <vector>

#include "experiment/model_json.hpp"
#include "experiment/runner.hpp"
#include "server/api_json.hpp"
#include "server/event_hub.hpp"
#include "server/store.hpp"

namespace wsmoe::server {

struct LiveRunOptions {
  std::size_t curve_batch = 256;                    ///< store and publish once this many points wait
  std::chrono::milliseconds model_interval{250};   ///< at most one `model` event per interval and run
};

class LiveRun final : public RunListener {
 public:
  LiveRun(std::int64_t id, RunConfig config, Store& store, EventHub& hub, LiveRunOptions options);

  // ---- RunListener ----
  void on_trial_started(int trial) override;
  void on_trial_prepared(int trial, const std::optional<Standardizer>& standardizer, const OnlineOptions& online) override;
  void on_phase(int trial, int day, Phase phase) override;
  void on_curve(const CurveRow& row, const Model& model) override;
  void on_day_done(int trial, int day, const Model& model) override;
  void on_trial_finished(const TrialResult& result) override;
  [[nodiscard]] bool stop_requested() const override { return stop_.load(); }

  void request_stop() { stop_ = true; }
  /// Stores the waiting curve points, then publishes them.
  void flush();
  /// Called periodically: flush, a `progress` event when it changed, a `model` event when one is due.
  void tick();
  /// Publishes every trial's model that changed since its last event, unthrottled (at the end of the run).
  void publish_models();

  [[nodiscard]] std::int64_t id() const { return id_; }
  [[nodiscard]] const RunConfig& config() const { return config_; }
  [[nodiscard]] Progress progress() const;
  /// The trial's latest model with the standardizer it predicts through; nothing before its first point.
  [[nodiscard]] std::optional<SavedModel> model(int trial);
  /// What a new subscriber needs at once: a progress event and each trial's latest model.
  [[nodiscard]] std::vector<EventPtr> snapshot_events();

 private:
  struct TrialState {
    bool running = false;
    int day = 1;
    std::string phase = "starting";
    std::optional<Model> model;
    std::optional<Standardizer> standardizer;  ///< what the trial's models predict through
    std::optional<OnlineOptions> online;       ///< what the trial learns with
    std::uint64_t version = 0;                       ///< bumped per model update
    std::uint64_t published = 0;                     ///< version of the last `model` event
  };

  void update_model(int trial, const Model& model);
  EventPtr model_event(int trial, const SavedModel& saved) const;
  /// Publishes the trial's model when it changed since its last event; false when it had not.
  bool publish_model_if_changed(int trial);

  const std::int64_t id_;
  const RunConfig config_;
  Store& store_;
  EventHub& hub_;
  const LiveRunOptions options_;
  std::atomic<bool> stop_{false};

  std::mutex pending_mutex_;  ///< seq and the waiting batch
  std::int64_t last_seq_ = 0;
  std::vector<CurveRecord> pending_;
  std::mutex flush_mutex_;    ///< one flush at a time, so batches are published in seq order

  mutable std::mutex state_mutex_;  ///< trials_, days_done_
  std::vector<TrialState> trials_;
  int days_done_ = 0;
  std::uint64_t progress_version_ = 0;

  std::mutex tick_mutex_;  ///< the ticker's own state
  std::uint64_t progress_published_ = 0;
  std::chrono::steady_clock::time_point last_model_event_{};
  int model_cursor_ = 0;

};

}  // namespace wsmoe::server
