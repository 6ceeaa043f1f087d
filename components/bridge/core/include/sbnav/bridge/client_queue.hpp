#pragma once
/// @file
/// A client's outgoing frames. Control messages (serverInfo, advertise, status) are never
/// dropped: they are few and a client that misses an advertisement cannot decode anything
/// after it. Message data is bounded in count and bytes; when full, the oldest data frame is
/// dropped and counted, so that a client that reads slowly (or not at all) loses its own
/// messages and never holds up DDS or the other clients.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "sbnav/bridge/protocol.hpp"

namespace sbnav::bridge {

using Payload = std::shared_ptr<const std::vector<std::uint8_t>>;

/// One frame to send: text (control) or a message of a channel (binary; the 13-byte header is
/// built when it is sent, since the subscription id is the client's own).
struct Outgoing {
  bool text = false;
  std::string json;  ///< text frames
  ChannelId channel = 0;
  SubscriptionId subscription = 0;
  std::uint64_t receive_ns = 0;
  Payload payload;  ///< shared by every client that gets the message
  std::size_t bytes() const { return text ? json.size() : payload ? payload->size() + 13 : 13; }
};

struct QueueLimits {
  std::size_t max_messages = 10000;
  std::size_t max_bytes = 64u << 20;
};

class ClientQueue {
 public:
  explicit ClientQueue(QueueLimits limits = {}) : limits_(limits) {}
  void push_control(std::string json);
  /// Queues a data frame; drops the oldest data frames while the limits are exceeded.
  void push_data(Outgoing o);
  /// The next frame (control first), or false when empty.
  bool pop(Outgoing& out);
  /// Forgets the queued data of a channel that went away (its subscription is gone).
  void drop_channel(ChannelId channel);
  bool empty() const { return control_.empty() && data_.empty(); }
  std::size_t data_messages() const { return data_.size(); }
  std::uint64_t dropped() const { return dropped_; }

 private:
  QueueLimits limits_;
  std::deque<std::string> control_;
  std::deque<Outgoing> data_;
  std::size_t data_bytes_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace sbnav::bridge
