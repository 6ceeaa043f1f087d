#include "sbnav/bridge/client_queue.hpp"

#include <algorithm>

namespace sbnav::bridge {

void ClientQueue::push_control(std::string json) { control_.push_back(std::move(json)); }

void ClientQueue::push_data(Outgoing o) {
  data_bytes_ += o.bytes();
  data_.push_back(std::move(o));
  // The newest message is kept even when it alone exceeds the byte limit: a client always
  // gets the latest state of a topic.
  while (data_.size() > 1 && (data_.size() > limits_.max_messages || data_bytes_ > limits_.max_bytes)) {
    data_bytes_ -= data_.front().bytes();
    data_.pop_front();
    ++dropped_;
  }
}

bool ClientQueue::pop(Outgoing& out) {
  if (!control_.empty()) {
    out = Outgoing{};
    out.text = true;
    out.json = std::move(control_.front());
    control_.pop_front();
    return true;
  }
  if (data_.empty()) return false;
  out = std::move(data_.front());
  data_.pop_front();
  data_bytes_ -= out.bytes();
  return true;
}

void ClientQueue::drop_channel(ChannelId channel) {
  const auto keep_end = std::remove_if(data_.begin(), data_.end(), [&](const Outgoing& o) {
    if (o.channel != channel) return false;
    data_bytes_ -= o.bytes();
    return true;
  });
  data_.erase(keep_end, data_.end());
}

}  // namespace sbnav::bridge
