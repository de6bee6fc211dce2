#pragma once
/// Runs experiments on worker threads of their own, apart from the HTTP
/// threads: a bounded queue (QueueFull beyond it: 429), `max_concurrent_runs`
/// at a time, each run's trials in parallel with OpenMP as in the CLI.
///
/// Life of a run: submit() stores it `queued` and opens its event channel; a
/// worker marks it `running`, runs it with a LiveRun as listener and stores
/// the outcome: `finished` with its files, models and results; `cancelled`
/// (cancel() → the listener's stop flag → the core throws Cancelled);
/// `failed` with the exception's message; `interrupted` when the server shuts
/// down under it. A ticker thread flushes curve points and publishes progress
/// and model events of the running runs.
///
/// A sweep's cells are runs too, queued together as one place in the queue:
/// a worker takes the sweep's next cell and puts the sweep back at the end,
/// so its cells take turns with the runs and sweeps queued after it. A cell
/// runs through run_sweep_cell, which turns its failure into its sweep.csv row.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "experiment/dataset.hpp"
#include "experiment/model_json.hpp"
#include "experiment/sweep.hpp"
#include "server/event_hub.hpp"
#include "server/live_run.hpp"
#include "server/store.hpp"

namespace wsmoe::server {

struct ExecutorOptions {
  int max_concurrent_runs = 1;
  std::size_t max_queue = 64;           ///< runs waiting (not counting the running ones)
  std::chrono::milliseconds tick{100};  ///< flush and progress period
  LiveRunOptions live;
};

/// The queue is full.
class QueueFull : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A validated run to start.
struct RunRequest {
  RunConfig config;
  std::optional<SavedModel> init_model;  ///< resolved from the config's init_model
  std::optional<std::int64_t> retry_of;
  std::optional<SweepCell> cell;         ///< a sweep's cell (config is cell->config)
};

/// A validated sweep to start: the spec as stored and its cells (with `cell` set), in cell order.
struct SweepRequest {
  std::string spec;
  nlohmann::json values;  ///< per cell, its varied values
  std::vector<RunRequest> cells;
};

class Executor {
 public:
  /// `lookup` resolves uploaded dataset names for the runs.
  Executor(Store& store, EventHub& hub, DatasetLookup lookup, ExecutorOptions options);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  /// Stores the run as queued, opens its channel and queues it; returns its id. Throws QueueFull.
  std::int64_t submit(RunRequest request);
  /// Stores the sweep with its cells queued and queues them as one entry; returns the sweep's id.
  /// Throws QueueFull.
  std::int64_t submit_sweep(SweepRequest request);

  enum class CancelOutcome {
    inactive,  ///< neither queued nor running
    dequeued,  ///< was queued: now cancelled
    stopping,  ///< is running: asked to stop, ends cancelled shortly
  };
  CancelOutcome cancel(std::int64_t id);
  /// Cancels each of the runs at once (a sweep's cells): the outcome of each, in order.
  std::vector<CancelOutcome> cancel(const std::vector<std::int64_t>& ids);
  /// Waits until the run is neither queued nor running; false on timeout.
  bool wait_inactive(std::int64_t id, std::chrono::milliseconds timeout);
  /// Deletes the run from the store as soon as it ends (DELETE of a run that is still stopping).
  void discard_when_done(std::int64_t id);
  /// Deletes the sweep from the store as soon as none of `cells` runs any more.
  void discard_sweep_when_done(std::int64_t sweep, const std::vector<std::int64_t>& cells);

  /// The running run's live state; nullptr when it is not running.
  [[nodiscard]] std::shared_ptr<LiveRun> live(std::int64_t id) const;
  /// Whether a queued or running run reads the uploaded dataset `name`.
  [[nodiscard]] bool uses_dataset(const std::string& name) const;

  struct Counts {
    std::size_t queued = 0, running = 0;
  };
  [[nodiscard]] Counts counts() const;

  /// Stops accepting runs; queued ones and running ones (once they stop) end interrupted. Idempotent.
  void shutdown();

 private:
  struct Job {
    std::int64_t id = 0;
    RunRequest request;
  };
  /// One place in the queue: a run, or the cells of a sweep not yet started.
  using Entry = std::deque<Job>;

  /// Whether a queued job satisfies `test` (under mutex_).
  template <class Test>
  [[nodiscard]] bool any_queued(Test test) const;
  /// Removes the queued job `id`; false when none is queued (under mutex_).
  bool dequeue(std::int64_t id);

  void work();
  void tick_loop();
  void execute(const Job& job, const std::shared_ptr<LiveRun>& live);
  void end(std::int64_t id, RunStatus status, const std::string& error);

  Store& store_;
  EventHub& hub_;
  const DatasetLookup lookup_;
  const ExecutorOptions options_;

  mutable std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable run_ended_;
  std::deque<Entry> queue_;
  std::map<std::int64_t, std::shared_ptr<LiveRun>> running_;
  std::set<std::int64_t> discard_;
  std::map<std::int64_t, std::set<std::int64_t>> discard_sweeps_;  ///< sweep → its cells still running
  bool shutting_down_ = false;

  std::mutex tick_mutex_;
  std::condition_variable tick_wake_;
  bool ticker_stop_ = false;

  std::vector<std::thread> workers_;
  std::thread ticker_;
};

}  // namespace wsmoe::server
