#include "server/live_run.hpp"

#include <algorithm>

namespace wsmoe::server {

LiveRun::LiveRun(std::int64_t id, RunConfig config, Store& store, EventHub& hub, LiveRunOptions options)
    : id_(id),
      config_(std::move(config)),
      store_(store),
      hub_(hub),
      options_(options),
      trials_(static_cast<std::size_t>(std::max(config_.trials, 0))) {}

// ---- RunListener --------------------------------------------------------------

void LiveRun::on_trial_started(int trial) {
  const std::lock_guard lock(state_mutex_);
  TrialState& state = trials_.at(static_cast<std::size_t>(trial));
  state.running = true;
  ++progress_version_;
}

void LiveRun::on_trial_prepared(int trial, const std::optional<Standardizer>& standardizer,
                                const OnlineOptions& online) {
  const std::lock_guard lock(state_mutex_);
  TrialState& state = trials_.at(static_cast<std::size_t>(trial));
  state.standardizer = standardizer;
  state.online = online;
}

void LiveRun::on_phase(int trial, int day, Phase phase) {
  const std::lock_guard lock(state_mutex_);
  TrialState& state = trials_.at(static_cast<std::size_t>(trial));
  state.day = day;
  state.phase = to_string(phase);
  ++progress_version_;
}

void LiveRun::on_curve(const CurveRow& row, const Model& model) {
  bool full = false;
  {
    const std::lock_guard lock(pending_mutex_);
    pending_.push_back({++last_seq_, row});
    full = pending_.size() >= options_.curve_batch;
  }
  update_model(row.trial, model);
  if (full) flush();
}

void LiveRun::on_day_done(int trial, int /*day*/, const Model& model) {
  {
    const std::lock_guard lock(state_mutex_);
    ++days_done_;
    ++progress_version_;
  }
  update_model(trial, model);
}

void LiveRun::on_trial_finished(const TrialResult& result) {
  const std::lock_guard lock(state_mutex_);
  TrialState& state = trials_.at(static_cast<std::size_t>(result.trial));
  state.running = false;
  state.model = result.model;
  ++state.version;
  ++progress_version_;
}

void LiveRun::update_model(int trial, const Model& model) {
  const std::lock_guard lock(state_mutex_);
  TrialState& state = trials_.at(static_cast<std::size_t>(trial));
  state.model = model;
  ++state.version;
}

// ---- publishing ---------------------------------------------------------------

void LiveRun::flush() {
  const std::lock_guard flushing(flush_mutex_);
  std::vector<CurveRecord> batch;
  {
    const std::lock_guard lock(pending_mutex_);
    batch.swap(pending_);
  }
  if (batch.empty()) return;
  store_.add_curves(id_, batch);  // stored before published: a stream can always catch up from the store
  std::vector<EventPtr> events;
  events.reserve(batch.size());
  for (const CurveRecord& point : batch) events.push_back(make_event("curve", curve_to_json(point), point.seq));
  hub_.publish(id_, events);
}

Progress LiveRun::progress() const {
  const std::lock_guard lock(state_mutex_);
  Progress progress;
  const double total = static_cast<double>(config_.trials) * static_cast<double>(effective_days(config_));
  progress.fraction = total > 0 ? std::min(1.0, static_cast<double>(days_done_) / total) : 0.0;
  for (std::size_t t = 0; t < trials_.size(); ++t)
    if (trials_[t].running) progress.trials.push_back({static_cast<int>(t), trials_[t].day, trials_[t].phase});
  return progress;
}

std::optional<SavedModel> LiveRun::model(int trial) {
  const std::lock_guard lock(state_mutex_);
  if (trial < 0 || trial >= static_cast<int>(trials_.size())) return std::nullopt;
  const TrialState& state = trials_[static_cast<std::size_t>(trial)];
  if (!state.model) return std::nullopt;
  return SavedModel{*state.model, state.standardizer, state.online};
}

EventPtr LiveRun::model_event(int trial, const SavedModel& saved) const {
  return make_event("model", {{"trial", trial}, {"model", model_to_json(saved.model, saved.standardizer, saved.online)}});
}

std::vector<EventPtr> LiveRun::snapshot_events() {
  std::vector<EventPtr> events{make_event("progress", progress_to_json(progress()))};
  for (int t = 0; t < config_.trials; ++t)
    if (auto saved = model(t)) events.push_back(model_event(t, *saved));
  return events;
}

void LiveRun::tick() {
  flush();
  const std::lock_guard ticking(tick_mutex_);
  std::uint64_t progress_version = 0;
  {
    const std::lock_guard lock(state_mutex_);
    progress_version = progress_version_;
  }
  if (progress_version != progress_published_) {
    progress_published_ = progress_version;
    hub_.publish(id_, make_event("progress", progress_to_json(progress())));
  }
  const auto now = std::chrono::steady_clock::now();
  if (now - last_model_event_ < options_.model_interval) return;
  // Round robin over the trials whose model changed since its last event.
  const int trials = config_.trials;
  for (int k = 0; k < trials; ++k) {
    const int trial = (model_cursor_ + k) % trials;
    if (!publish_model_if_changed(trial)) continue;
    model_cursor_ = (trial + 1) % trials;
    last_model_event_ = now;
    return;
  }
}

void LiveRun::publish_models() {
  const std::lock_guard ticking(tick_mutex_);
  for (int trial = 0; trial < config_.trials; ++trial) publish_model_if_changed(trial);
}

bool LiveRun::publish_model_if_changed(int trial) {
  std::uint64_t version = 0;
  {
    const std::lock_guard lock(state_mutex_);
    const TrialState& state = trials_[static_cast<std::size_t>(trial)];
    if (!state.model || state.version == state.published) return false;
    version = state.version;
  }
  const auto saved = model(trial);
  if (!saved) return false;
  hub_.publish(id_, model_event(trial, *saved));
  const std::lock_guard lock(state_mutex_);
  trials_[static_cast<std::size_t>(trial)].published = version;
  return true;
}

}  // namespace wsmoe::server
