#include "server/executor.hpp"

#include <algorithm>
#include <iostream>

#include "core/learner.hpp"
#include "experiment/config_json.hpp"
#include "experiment/outputs.hpp"
#include "server/api_json.hpp"

namespace wsmoe::server {
namespace {

/// Everything a finished run leaves in the store.
RunOutputs outputs_of(const RunResult& result) {
  RunOutputs outputs;
  outputs.results = results_to_json(result);
  for (const std::string& name : run_file_names()) outputs.files[name] = run_file(result, name);
  for (const TrialResult& trial : result.trials)
    outputs.models.emplace_back(trial.trial, model_to_json(trial.model, trial.standardizer, trial.online).dump());
  return outputs;
}

bool reads_dataset(const RunConfig& config, const std::string& name) {
  return config.dataset.name == name || config.dataset.test_name == name;
}

}  // namespace

Executor::Executor(Store& store, EventHub& hub, DatasetLookup lookup, ExecutorOptions options)
    : store_(store), hub_(hub), lookup_(std::move(lookup)), options_(options) {
  const int workers = std::max(1, options_.max_concurrent_runs);
  for (int w = 0; w < workers; ++w) workers_.emplace_back([this] { work(); });
  ticker_ = std::thread([this] { tick_loop(); });
}

Executor::~Executor() { shutdown(); }

template <class Test>
bool Executor::any_queued(Test test) const {
  return std::any_of(queue_.begin(), queue_.end(),
                     [&](const Entry& entry) { return std::any_of(entry.begin(), entry.end(), test); });
}

bool Executor::dequeue(std::int64_t id) {
  for (auto entry = queue_.begin(); entry != queue_.end(); ++entry) {
    const auto job = std::find_if(entry->begin(), entry->end(), [&](const Job& j) { return j.id == id; });
    if (job == entry->end()) continue;
    entry->erase(job);
    if (entry->empty()) queue_.erase(entry);
    return true;
  }
  return false;
}

std::int64_t Executor::submit(RunRequest request) {
  std::int64_t id = 0;
  {
    const std::lock_guard lock(mutex_);
    if (shutting_down_) throw QueueFull("the server is shutting down");
    if (queue_.size() >= options_.max_queue)
      throw QueueFull("the run queue is full (" + std::to_string(queue_.size()) + " runs waiting); try again later");
    id = store_.create_run(config_to_json(request.config), request.retry_of);
    hub_.open(id);
    Entry entry;
    entry.push_back({id, std::move(request)});
    queue_.push_back(std::move(entry));
  }
  work_ready_.notify_one();
  return id;
}

std::int64_t Executor::submit_sweep(SweepRequest request) {
  std::int64_t sweep = 0;
  {
    const std::lock_guard lock(mutex_);
    if (shutting_down_) throw QueueFull("the server is shutting down");
    if (queue_.size() >= options_.max_queue)
      throw QueueFull("the run queue is full (" + std::to_string(queue_.size()) + " runs waiting); try again later");
    std::vector<nlohmann::json> configs;
    for (const RunRequest& cell : request.cells) configs.push_back(config_to_json(cell.config));
    auto [id, runs] = store_.create_sweep(request.spec, request.values, configs);
    sweep = id;
    Entry entry;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      hub_.open(runs[i]);
      entry.push_back({runs[i], std::move(request.cells[i])});
    }
    if (!entry.empty()) queue_.push_back(std::move(entry));
  }
  work_ready_.notify_all();
  return sweep;
}

Executor::CancelOutcome Executor::cancel(std::int64_t id) { return cancel(std::vector<std::int64_t>{id}).front(); }

std::vector<Executor::CancelOutcome> Executor::cancel(const std::vector<std::int64_t>& ids) {
  std::vector<CancelOutcome> outcomes;
  {
    const std::lock_guard lock(mutex_);
    for (const std::int64_t id : ids) {
      if (const auto live = running_.find(id); live != running_.end()) {
        live->second->request_stop();
        outcomes.push_back(CancelOutcome::stopping);
      } else {
        outcomes.push_back(dequeue(id) ? CancelOutcome::dequeued : CancelOutcome::inactive);
      }
    }
  }
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (outcomes[i] == CancelOutcome::dequeued) end(ids[i], RunStatus::cancelled, "");
  run_ended_.notify_all();
  return outcomes;
}

bool Executor::wait_inactive(std::int64_t id, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return run_ended_.wait_for(lock, timeout, [&] {
    return !running_.contains(id) && !any_queued([&](const Job& job) { return job.id == id; });
  });
}

void Executor::discard_when_done(std::int64_t id) {
  {
    const std::lock_guard lock(mutex_);
    if (running_.contains(id)) {
      discard_.insert(id);
      return;
    }
  }
  store_.delete_run(id);
}

void Executor::discard_sweep_when_done(std::int64_t sweep, const std::vector<std::int64_t>& cells) {
  {
    const std::lock_guard lock(mutex_);
    std::set<std::int64_t> running;
    for (const std::int64_t id : cells)
      if (running_.contains(id)) running.insert(id);
    if (!running.empty()) {
      discard_sweeps_[sweep] = std::move(running);
      return;
    }
  }
  store_.delete_sweep(sweep);
}

std::shared_ptr<LiveRun> Executor::live(std::int64_t id) const {
  const std::lock_guard lock(mutex_);
  const auto found = running_.find(id);
  return found == running_.end() ? nullptr : found->second;
}

bool Executor::uses_dataset(const std::string& name) const {
  const std::lock_guard lock(mutex_);
  return any_queued([&](const Job& job) { return reads_dataset(job.request.config, name); }) ||
         std::any_of(running_.begin(), running_.end(),
                     [&](const auto& entry) { return reads_dataset(entry.second->config(), name); });
}

Executor::Counts Executor::counts() const {
  const std::lock_guard lock(mutex_);
  std::size_t queued = 0;
  for (const Entry& entry : queue_) queued += entry.size();
  return {queued, running_.size()};
}

void Executor::shutdown() {
  std::deque<Entry> queued;
  {
    const std::lock_guard lock(mutex_);
    if (!shutting_down_) {
      shutting_down_ = true;
      queued.swap(queue_);
      for (const auto& [id, live] : running_) live->request_stop();
    }
  }
  work_ready_.notify_all();
  for (const Entry& entry : queued)
    for (const Job& job : entry) end(job.id, RunStatus::interrupted, "");
  for (std::thread& worker : workers_)
    if (worker.joinable()) worker.join();
  {
    const std::lock_guard lock(tick_mutex_);
    ticker_stop_ = true;
  }
  tick_wake_.notify_all();
  if (ticker_.joinable()) ticker_.join();
}

void Executor::work() {
  for (;;) {
    Job job;
    std::shared_ptr<LiveRun> live;
    {
      std::unique_lock lock(mutex_);
      work_ready_.wait(lock, [&] { return shutting_down_ || !queue_.empty(); });
      if (shutting_down_) return;
      // The entry's next job; a sweep with cells left goes back to the end of the queue.
      Entry entry = std::move(queue_.front());
      queue_.pop_front();
      job = std::move(entry.front());
      entry.pop_front();
      if (!entry.empty()) queue_.push_back(std::move(entry));
      live = std::make_shared<LiveRun>(job.id, job.request.config, store_, hub_, options_.live);
      store_.mark_running(job.id);
      running_[job.id] = live;
    }
    execute(job, live);
  }
}

void Executor::execute(const Job& job, const std::shared_ptr<LiveRun>& live) {
  const std::int64_t id = job.id;
  hub_.publish(id, make_event("status", status_to_json(id, RunStatus::running, "")));
  RunOptions options;
  options.lookup = lookup_;
  options.init_model = job.request.init_model;
  options.listener = live.get();

  RunStatus status = RunStatus::finished;
  std::string error;
  std::optional<RunOutputs> outputs;
  nlohmann::json failed_row;  // a failed cell's sweep.csv row
  try {
    if (job.request.cell) {
      CellOutcome outcome = run_sweep_cell(*job.request.cell, options);
      if (outcome.run) {
        outputs = outputs_of(*outcome.run);
        outputs->sweep_row = sweep_row_to_json(outcome.row);
      } else {
        status = RunStatus::failed;
        error = outcome.row.message;
        failed_row = sweep_row_to_json(outcome.row);
      }
    } else {
      outputs = outputs_of(run_experiment(job.request.config, options));
    }
  } catch (const Cancelled&) {
    const std::lock_guard lock(mutex_);
    status = shutting_down_ ? RunStatus::interrupted : RunStatus::cancelled;
  } catch (const std::exception& e) {
    status = RunStatus::failed;
    error = e.what();
  } catch (...) {
    status = RunStatus::failed;
    error = "unknown error";
  }
  try {
    live->flush();  // every point stored before the end is
    live->publish_models();
  } catch (const std::exception& e) {
    std::cerr << "wsmoe serve: run " << id << ": " << e.what() << "\n";
  }
  bool discard = false;
  std::optional<std::int64_t> discard_sweep;
  {
    // Record the end and leave the running set in one step: whoever sees the run ended sees it inactive.
    const std::lock_guard lock(mutex_);
    try {
      if (outputs) store_.finish_run(id, *outputs);
      else store_.end_run(id, status, error, live->progress().fraction, failed_row);
    } catch (const std::exception& e) {
      status = RunStatus::failed;
      error = std::string("cannot store the run's results: ") + e.what();
      std::cerr << "wsmoe serve: run " << id << ": " << error << "\n";
      try {
        store_.end_run(id, status, error, live->progress().fraction);
      } catch (...) {  // the store is unusable; the next start marks the run interrupted
      }
    }
    running_.erase(id);
    discard = discard_.erase(id) > 0;
    for (auto sweep = discard_sweeps_.begin(); sweep != discard_sweeps_.end(); ++sweep) {
      if (sweep->second.erase(id) == 0 || !sweep->second.empty()) continue;
      discard_sweep = sweep->first;
      discard_sweeps_.erase(sweep);
      break;
    }
  }
  if (discard) store_.delete_run(id);
  if (discard_sweep) store_.delete_sweep(*discard_sweep);
  hub_.close(id, make_event("status", status_to_json(id, status, error)));
  run_ended_.notify_all();
}

void Executor::end(std::int64_t id, RunStatus status, const std::string& error) {
  store_.end_run(id, status, error, 0.0);
  hub_.close(id, make_event("status", status_to_json(id, status, error)));
}

void Executor::tick_loop() {
  std::unique_lock lock(tick_mutex_);
  while (!ticker_stop_) {
    tick_wake_.wait_for(lock, options_.tick, [&] { return ticker_stop_; });
    if (ticker_stop_) break;
    std::vector<std::shared_ptr<LiveRun>> runs;
    {
      const std::lock_guard running(mutex_);
      for (const auto& [id, live] : running_) runs.push_back(live);
    }
    lock.unlock();
    for (const auto& live : runs) {
      try {
        live->tick();
      } catch (const std::exception& e) {
        std::cerr << "wsmoe serve: run " << live->id() << ": " << e.what() << "\n";
      }
    }
    lock.lock();
  }
}

}  // namespace wsmoe::server
