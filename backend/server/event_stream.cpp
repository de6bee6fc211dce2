#include "server/event_stream.hpp"

#include <limits>

#include "server/api_json.hpp"
#include "server/http_util.hpp"
#include "server/route_groups.hpp"

namespace wsmoe::server {
namespace {

constexpr std::int64_t kReplayPage = 2000;

}  // namespace

EventStream::EventStream(ServerContext& context, std::int64_t run, std::int64_t after, EventHub::StreamSlot slot)
    : context_(context), run_(run), last_seq_(after), slot_(std::move(slot)) {}

EventStream::~EventStream() {
  if (subscription_) context_.hub.unsubscribe(run_, subscription_);
}

bool EventStream::write(httplib::DataSink& sink, const std::string& text) {
  return text.empty() || sink.write(text.data(), text.size());  // an empty write would end the stream
}

bool EventStream::replay_curves(httplib::DataSink& sink) {
  for (;;) {
    const std::vector<CurveRecord> points = context_.store.curves(run_, last_seq_, kReplayPage);
    std::string frames;
    for (const CurveRecord& point : points) frames += make_event("curve", curve_to_json(point), point.seq)->frame;
    if (!write(sink, frames)) return false;
    if (!points.empty()) last_seq_ = points.back().seq;
    if (static_cast<std::int64_t>(points.size()) < kReplayPage) return true;
  }
}

bool EventStream::finish_ended_run(httplib::DataSink& sink) {
  if (!replay_curves(sink)) return false;
  for (const auto& [trial, text] : context_.store.models(run_)) {
    const nlohmann::json data = {{"trial", trial}, {"model", nlohmann::json::parse(text)}};
    if (!write(sink, make_event("model", data)->frame)) return false;
  }
  const auto run = context_.store.run(run_);
  if (run && !write(sink, make_event("status", status_to_json(run_, run->status, run->error))->frame)) return false;
  sink.done();
  return true;
}

bool EventStream::start(httplib::DataSink& sink) {
  if (!write(sink, "retry: 3000\n\n")) return false;
  // Subscribe before reading the state, so nothing falls between the two.
  subscription_ = context_.hub.subscribe(run_);
  if (!subscription_) return finish_ended_run(sink);
  const auto run = context_.store.run(run_);
  const auto live = context_.executor.live(run_);
  const RunStatus status = live ? RunStatus::running : (run ? run->status : RunStatus::queued);
  if (!write(sink, make_event("status", status_to_json(run_, status, ""))->frame)) return false;
  if (live)
    for (const EventPtr& event : live->snapshot_events())
      if (!write(sink, event->frame)) return false;
  return replay_curves(sink);
}

bool EventStream::next(httplib::DataSink& sink) {
  if (!started_) {
    started_ = true;
    return start(sink);
  }
  Subscription::Batch batch = subscription_->wait(context_.options.heartbeat);
  // Fallen behind: dropped points (and those of this batch) are in the store.
  if (batch.overflowed && !replay_curves(sink)) return false;
  if (batch.events.empty() && !batch.ended) return write(sink, ": heartbeat\n\n");
  std::string frames;  // one write (one chunk) for the whole batch
  for (const EventPtr& event : batch.events) {
    if (event->name == "curve") {
      if (event->id <= last_seq_) continue;
      last_seq_ = event->id;
    }
    frames += event->frame;
  }
  if (!write(sink, frames)) return false;
  if (batch.ended) sink.done();
  return true;
}

void add_event_routes(Router& router, ServerContext& context) {
  router.add("GET", R"(/api/runs/(\d+)/events)",
             [&context](const httplib::Request& req, httplib::Response& res, const Router::Captures& c) {
               const RunRecord run = find_run(context, c.at(0));
               std::int64_t after = 0;
               if (req.has_header("Last-Event-ID")) {
                 const auto id = parse_integer(req.get_header_value("Last-Event-ID"), 0,
                                               std::numeric_limits<std::int64_t>::max());
                 if (!id) throw ApiError(400, "Last-Event-ID must be a curve point's seq", "Last-Event-ID");
                 after = *id;
               }
               auto slot = context.hub.acquire_stream();
               if (!slot) {
                 res.set_header("Retry-After", "5");
                 throw ApiError(503, "too many event streams are open; try again later");
               }
               auto stream = std::make_shared<EventStream>(context, run.id, after, std::move(slot));
               res.set_header("Cache-Control", "no-cache");
               res.set_header("X-Accel-Buffering", "no");
               res.set_chunked_content_provider(
                   "text/event-stream",
                   [stream](std::size_t, httplib::DataSink& sink) { return stream->next(sink); },
                   [stream](bool) {});
             });
}

}  // namespace wsmoe::server
