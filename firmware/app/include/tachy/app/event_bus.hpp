// SPDX-License-Identifier: Apache-2.0
// Server events (JSON-RPC notifications) fanned out to the sessions that
// subscribed to their topic. Delivery never blocks: each subscriber queues
// the line or drops it and counts the drop (see Session).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace tachy::app {

enum class Topic { angles, measurements, progress, state };
inline constexpr std::array<std::string_view, 4> kTopicNames{"angles", "measurements", "progress", "state"};

std::optional<Topic> topic_from_string(std::string_view name);
std::string_view to_string(Topic topic);

class EventSubscriber {
 public:
  virtual ~EventSubscriber() = default;
  virtual bool subscribed(Topic topic) const = 0;
  /// Hands over one serialised notification line (without "\n").
  virtual void deliver_event(Topic topic, const std::string& line) = 0;
};

class EventBus {
 public:
  void add(EventSubscriber* subscriber);
  void remove(EventSubscriber* subscriber);

  /// Serialises {"jsonrpc":"2.0","method":"event.<topic>","params":…} once
  /// and hands it to every subscriber of the topic.
  void publish(Topic topic, nlohmann::json params);

  /// True when anyone listens (so producers can skip building events).
  bool has_subscribers(Topic topic) const;

 private:
  std::vector<EventSubscriber*> subscribers_;
};

}  // namespace tachy::app
