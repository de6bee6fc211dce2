// The event hub on its own: channels, per-subscriber bounded queues that keep
// status events when they overflow, the final event, shutdown, stream slots.
#include <chrono>
#include <cmath>

#include <doctest/doctest.h>

#include "server/event_hub.hpp"

using wsmoe::server::EventHub;
using wsmoe::server::EventPtr;
using wsmoe::server::make_event;

namespace {

constexpr std::chrono::milliseconds kNoWait{0};

EventPtr curve(std::int64_t seq) { return make_event("curve", {{"seq", seq}}, seq); }

}  // namespace

TEST_CASE("events are framed once as SSE") {
  const EventPtr event = make_event("curve", {{"seq", 3}, {"ll", std::nan("")}}, 3);
  CHECK(event->frame == "event: curve\nid: 3\ndata: {\"ll\":null,\"seq\":3}\n\n");
  CHECK(make_event("status", {{"s", "a\nb"}})->frame == "event: status\ndata: {\"s\":\"a\\nb\"}\n\n");
}

TEST_CASE("subscribers of an open channel get its events, then the final one") {
  EventHub hub;
  CHECK(hub.subscribe(1) == nullptr);  // no channel
  hub.open(1);
  const auto a = hub.subscribe(1);
  const auto b = hub.subscribe(1);
  REQUIRE(a);
  hub.publish(1, curve(1));
  hub.publish(1, std::vector<EventPtr>{curve(2), curve(3)});
  hub.publish(2, curve(99));  // another run: nobody listens
  auto batch = a->wait(kNoWait);
  REQUIRE(batch.events.size() == 3);
  CHECK(batch.events[2]->id == 3);
  CHECK(!batch.ended);
  CHECK(!batch.overflowed);
  CHECK(a->wait(kNoWait).events.empty());

  hub.unsubscribe(1, b);
  hub.close(1, make_event("status", {{"status", "finished"}}));
  batch = a->wait(std::chrono::seconds(1));
  CHECK(batch.ended);
  REQUIRE(batch.events.size() == 1);
  CHECK(batch.events[0]->name == "status");
  CHECK(b->wait(kNoWait).events.size() == 3);  // it left before the end
  CHECK(hub.subscribe(1) == nullptr);
}

TEST_CASE("an overflowing queue keeps its status events and says it overflowed") {
  EventHub hub({.max_streams = 4, .client_queue = 3});
  hub.open(7);
  const auto slow = hub.subscribe(7);
  hub.publish(7, make_event("status", {{"status", "running"}}));
  for (int i = 1; i <= 10; ++i) hub.publish(7, curve(i));
  const auto batch = slow->wait(kNoWait);
  CHECK(batch.overflowed);
  REQUIRE(!batch.events.empty());
  CHECK(batch.events[0]->name == "status");
  CHECK(batch.events.size() <= 3);
  // After the catch-up the queue works as before.
  hub.publish(7, curve(11));
  const auto next = slow->wait(kNoWait);
  CHECK(!next.overflowed);
  REQUIRE(next.events.size() == 1);
  CHECK(next.events[0]->id == 11);
}

TEST_CASE("shutdown ends every subscription; stream slots are capped and released") {
  EventHub hub({.max_streams = 2, .client_queue = 16});
  hub.open(1);
  const auto subscription = hub.subscribe(1);
  hub.shutdown();
  CHECK(subscription->wait(std::chrono::seconds(1)).ended);

  auto first = hub.acquire_stream();
  auto second = hub.acquire_stream();
  CHECK(first);
  CHECK(second);
  CHECK(hub.acquire_stream() == nullptr);
  CHECK(hub.open_streams() == 2);
  first.reset();
  CHECK(hub.open_streams() == 1);
  CHECK(hub.acquire_stream() != nullptr);  // released again at once
  CHECK(hub.open_streams() == 1);
}
