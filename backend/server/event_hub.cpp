#include "server/event_hub.hpp"

#include <algorithm>

namespace wsmoe::server {

EventPtr make_event(const std::string& name, const nlohmann::json& data, std::int64_t id) {
  auto event = std::make_shared<Event>();
  event->name = name;
  event->id = id;
  event->frame = "event: " + name + "\n";
  if (id > 0) event->frame += "id: " + std::to_string(id) + "\n";
  // dump() escapes control characters, so the data is one line; NaN and ±inf become null.
  event->frame += "data: " + data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n\n";
  return event;
}

// ---- Subscription -------------------------------------------------------------

Subscription::Batch Subscription::wait(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  ready_.wait_for(lock, timeout, [&] { return !queue_.empty() || ended_ || overflowed_; });
  Batch batch;
  batch.events.assign(queue_.begin(), queue_.end());
  queue_.clear();
  batch.overflowed = std::exchange(overflowed_, false);
  batch.ended = ended_;
  return batch;
}

void Subscription::push(const std::vector<EventPtr>& events) {
  {
    const std::lock_guard lock(mutex_);
    if (ended_) return;
    for (const EventPtr& event : events) {
      if (queue_.size() >= capacity_) {
        // Too far behind: keep the status events; the rest is caught up from the store or superseded.
        std::erase_if(queue_, [](const EventPtr& e) { return e->name != "status"; });
        overflowed_ = true;
      }
      if (!overflowed_ || event->name == "status") queue_.push_back(event);
    }
  }
  ready_.notify_one();
}

void Subscription::end(const EventPtr& final_event) {
  {
    const std::lock_guard lock(mutex_);
    if (ended_) return;
    if (final_event) queue_.push_back(final_event);
    ended_ = true;
  }
  ready_.notify_one();
}

// ---- EventHub -----------------------------------------------------------------

EventHub::EventHub(EventHubOptions options) : options_(options) {}

void EventHub::open(std::int64_t run) {
  const std::lock_guard lock(mutex_);
  channels_.try_emplace(run);
}

void EventHub::publish(std::int64_t run, const EventPtr& event) { publish(run, std::vector<EventPtr>{event}); }

void EventHub::publish(std::int64_t run, const std::vector<EventPtr>& events) {
  if (events.empty()) return;
  const std::lock_guard lock(mutex_);
  const auto channel = channels_.find(run);
  if (channel == channels_.end()) return;
  for (const auto& subscription : channel->second) subscription->push(events);
}

void EventHub::close(std::int64_t run, const EventPtr& final_event) {
  const std::lock_guard lock(mutex_);
  const auto channel = channels_.find(run);
  if (channel == channels_.end()) return;
  for (const auto& subscription : channel->second) subscription->end(final_event);
  channels_.erase(channel);
}

std::shared_ptr<Subscription> EventHub::subscribe(std::int64_t run) {
  const std::lock_guard lock(mutex_);
  const auto channel = channels_.find(run);
  if (channel == channels_.end()) return nullptr;
  auto subscription = std::make_shared<Subscription>(options_.client_queue);
  if (shut_down_) subscription->end(nullptr);
  channel->second.push_back(subscription);
  return subscription;
}

void EventHub::unsubscribe(std::int64_t run, const std::shared_ptr<Subscription>& subscription) {
  const std::lock_guard lock(mutex_);
  const auto channel = channels_.find(run);
  if (channel == channels_.end()) return;
  std::erase(channel->second, subscription);
}

EventHub::StreamSlot EventHub::acquire_stream() {
  const std::lock_guard lock(mutex_);
  if (streams_ >= options_.max_streams) return nullptr;
  ++streams_;
  return StreamSlot(static_cast<void*>(this), [](void* hub) {
    auto* self = static_cast<EventHub*>(hub);
    const std::lock_guard release(self->mutex_);
    --self->streams_;
  });
}

std::size_t EventHub::open_streams() const {
  const std::lock_guard lock(mutex_);
  return streams_;
}

void EventHub::shutdown() {
  const std::lock_guard lock(mutex_);
  shut_down_ = true;
  for (auto& [run, subscriptions] : channels_)
    for (const auto& subscription : subscriptions) subscription->end(nullptr);
}

}  // namespace wsmoe::server
