#pragma once
/// Live events of runs for Server-Sent Event streams (docs/api.md).
///
/// The executor opens a channel per run when it is queued, publishes `status`,
/// `progress`, `curve` and `model` events to it and closes it with the final
/// `status` event. Each stream subscribes to a channel and gets its own bounded
/// queue: publishing never blocks. When a client falls behind and its queue is
/// full, the queue keeps only its `status` events and is marked overflowed; the
/// stream then catches up on curve points from the store (every point is stored
/// before it is published), so a slow client loses no point and never slows
/// training or other clients.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace wsmoe::server {

/// One event, formatted once as its SSE frame and shared by every subscriber.
struct Event {
  std::string name;     ///< "status", "progress", "curve", "model"
  std::int64_t id = 0;  ///< the curve point's seq (the SSE `id:`); 0: no id line
  std::string frame;    ///< "event: …\nid: …\ndata: …\n\n"
};
using EventPtr = std::shared_ptr<const Event>;

/// Builds an event; `data` is written as one line of JSON.
EventPtr make_event(const std::string& name, const nlohmann::json& data, std::int64_t id = 0);

struct EventHubOptions {
  std::size_t max_streams = 64;       ///< concurrent streams (beyond: 503)
  std::size_t client_queue = 4096;    ///< events queued per client before it is marked overflowed
};

/// A stream's queue of one run's events.
class Subscription {
 public:
  explicit Subscription(std::size_t capacity) : capacity_(capacity) {}

  struct Batch {
    std::vector<EventPtr> events;
    bool overflowed = false;  ///< events were dropped since the last batch: catch up from the store
    bool ended = false;       ///< nothing more will come (the final event, if any, is the last of `events`)
  };
  /// Waits up to `timeout` for events (or the end) and takes everything queued.
  Batch wait(std::chrono::milliseconds timeout);

 private:
  friend class EventHub;
  void push(const std::vector<EventPtr>& events);
  void end(const EventPtr& final_event);

  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<EventPtr> queue_;
  std::size_t capacity_;
  bool overflowed_ = false;
  bool ended_ = false;
};

class EventHub {
 public:
  explicit EventHub(EventHubOptions options = {});

  /// Opens the channel of a run (queued or running).
  void open(std::int64_t run);
  /// Sends an event to every subscriber of the run's channel (no-op when it is not open).
  void publish(std::int64_t run, const EventPtr& event);
  /// Sends events in order, waking each subscriber once.
  void publish(std::int64_t run, const std::vector<EventPtr>& events);
  /// Sends the final event and closes the channel; its subscribers end after it.
  void close(std::int64_t run, const EventPtr& final_event);
  /// Subscribes to an open channel; nullptr when the run has none (it has ended, or never ran here).
  std::shared_ptr<Subscription> subscribe(std::int64_t run);
  void unsubscribe(std::int64_t run, const std::shared_ptr<Subscription>& subscription);

  /// A place among the concurrent streams, released when the last copy goes.
  using StreamSlot = std::shared_ptr<void>;
  /// nullptr when max_streams streams are open.
  StreamSlot acquire_stream();
  [[nodiscard]] std::size_t open_streams() const;

  /// Ends every subscription (server shutdown); later subscriptions end at once.
  void shutdown();

 private:
  EventHubOptions options_;
  mutable std::mutex mutex_;
  std::map<std::int64_t, std::vector<std::shared_ptr<Subscription>>> channels_;
  std::size_t streams_ = 0;
  bool shut_down_ = false;
};

}  // namespace wsmoe::server
