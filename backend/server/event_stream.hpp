#pragma once
/// One client's Server-Sent Event stream of a run (GET /api/runs/{id}/events).
///
/// On connecting it sends the run's current `status`, then (while the run is
/// active) a `progress` event and each trial's latest `model`, then every curve
/// point after Last-Event-ID from the store, then the live events of the run's
/// channel; curve events carry `id: seq`. A stream of an active run ends after
/// the final `status` event; a stream of an ended run replays the stored points
/// and models and ends with its status. Idle streams get a comment line every
/// heartbeat, which is also how a vanished client is noticed. A client that
/// falls behind catches up from the store (see event_hub.hpp).
#include <chrono>
#include <cstdint>
#include <memory>

#include "server/event_hub.hpp"
#include "server/httplib_include.hpp"
#include "server/routes.hpp"

namespace wsmoe::server {

class EventStream {
 public:
  /// `after`: the last seq the client has (Last-Event-ID), 0 for all. `slot`: its place among the streams.
  EventStream(ServerContext& context, std::int64_t run, std::int64_t after, EventHub::StreamSlot slot);
  ~EventStream();
  EventStream(const EventStream&) = delete;
  EventStream& operator=(const EventStream&) = delete;

  /// httplib's chunked content provider: writes what is due, waiting up to a heartbeat; false ends it abruptly.
  bool next(httplib::DataSink& sink);

 private:
  bool start(httplib::DataSink& sink);
  /// Writes the stored points after last_seq_ (all of them, page by page).
  bool replay_curves(httplib::DataSink& sink);
  bool finish_ended_run(httplib::DataSink& sink);
  bool write(httplib::DataSink& sink, const std::string& text);

  ServerContext& context_;
  const std::int64_t run_;
  std::int64_t last_seq_;
  EventHub::StreamSlot slot_;
  std::shared_ptr<Subscription> subscription_;
  bool started_ = false;
};

}  // namespace wsmoe::server
