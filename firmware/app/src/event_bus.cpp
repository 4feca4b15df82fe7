// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/event_bus.hpp"

#include <algorithm>

#include "tachy/protocol/json_rpc.hpp"

namespace tachy::app {

std::optional<Topic> topic_from_string(std::string_view name) {
  for (std::size_t i = 0; i < kTopicNames.size(); ++i) {
    if (kTopicNames[i] == name) return static_cast<Topic>(i);
  }
  return std::nullopt;
}

std::string_view to_string(Topic topic) { return kTopicNames[static_cast<std::size_t>(topic)]; }

void EventBus::add(EventSubscriber* subscriber) {
  if (std::find(subscribers_.begin(), subscribers_.end(), subscriber) == subscribers_.end()) {
    subscribers_.push_back(subscriber);
  }
}

void EventBus::remove(EventSubscriber* subscriber) {
  subscribers_.erase(std::remove(subscribers_.begin(), subscribers_.end(), subscriber), subscribers_.end());
}

bool EventBus::has_subscribers(Topic topic) const {
  return std::any_of(subscribers_.begin(), subscribers_.end(),
                     [topic](const EventSubscriber* s) { return s->subscribed(topic); });
}

void EventBus::publish(Topic topic, nlohmann::json params) {
  if (!has_subscribers(topic)) return;
  const std::string line =
      protocol::serialise(protocol::make_notification("event." + std::string{to_string(topic)}, std::move(params)));
  // Copy: a delivery may not unsubscribe re-entrantly, but be safe anyway.
  const auto targets = subscribers_;
  for (auto* subscriber : targets) {
    if (subscriber->subscribed(topic)) subscriber->deliver_event(topic, line);
  }
}

}  // namespace tachy::app
