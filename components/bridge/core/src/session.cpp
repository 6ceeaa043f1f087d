#include "sbnav/bridge/session.hpp"

namespace sbnav::bridge {

std::optional<Channel> ChannelTable::add(Channel c) {
  if (const auto it = by_topic_.find(c.topic); it != by_topic_.end()) {
    const Channel& old = by_id_.at(it->second);
    if (old == c) return std::nullopt;
    by_id_.erase(it->second);  // same topic, new schema: a new channel
    by_topic_.erase(it);
  }
  const auto r = retired_.find(c.topic);
  if (r != retired_.end() && r->second == c && !by_id_.count(r->second.id)) {
    c.id = r->second.id;
  } else {
    c.id = next_++;
  }
  if (r != retired_.end()) retired_.erase(r);
  by_topic_[c.topic] = c.id;
  by_id_[c.id] = c;
  return c;
}

std::optional<ChannelId> ChannelTable::remove(const std::string& topic) {
  const auto it = by_topic_.find(topic);
  if (it == by_topic_.end()) return std::nullopt;
  const ChannelId id = it->second;
  retired_[topic] = by_id_.at(id);
  by_id_.erase(id);
  by_topic_.erase(it);
  return id;
}

const Channel* ChannelTable::find(ChannelId id) const {
  const auto it = by_id_.find(id);
  return it == by_id_.end() ? nullptr : &it->second;
}

const Channel* ChannelTable::find(const std::string& topic) const {
  const auto it = by_topic_.find(topic);
  return it == by_topic_.end() ? nullptr : &by_id_.at(it->second);
}

std::vector<Channel> ChannelTable::all() const {
  std::vector<Channel> v;
  for (const auto& [id, c] : by_id_) v.push_back(c);
  return v;
}

Session::Outcome Session::apply(const ClientRequest& request, const ChannelTable& channels) {
  Outcome o;
  switch (request.kind) {
    case ClientRequest::Kind::kInvalid:
      o.statuses.emplace_back(StatusLevel::kError, request.problem);
      break;
    case ClientRequest::Kind::kUnsupported:
      o.statuses.emplace_back(StatusLevel::kWarning, request.problem);
      break;
    case ClientRequest::Kind::kSubscribe:
      for (const auto& [id, channel] : request.subscribe) {
        if (!channels.find(channel)) {
          o.statuses.emplace_back(StatusLevel::kError, "subscribe: unknown channel id " + std::to_string(channel));
        } else if (by_subscription_.count(id)) {
          o.statuses.emplace_back(StatusLevel::kError, "subscribe: subscription id " + std::to_string(id) +
                                                           " is already in use");
        } else if (by_channel_.count(channel)) {
          o.statuses.emplace_back(StatusLevel::kError, "subscribe: channel " + std::to_string(channel) +
                                                           " is already subscribed");
        } else {
          by_subscription_[id] = channel;
          by_channel_[channel] = id;
          o.subscribed.push_back(channel);
        }
      }
      break;
    case ClientRequest::Kind::kUnsubscribe:
      for (const SubscriptionId id : request.unsubscribe) {
        const auto it = by_subscription_.find(id);
        if (it == by_subscription_.end()) {
          o.statuses.emplace_back(StatusLevel::kWarning, "unsubscribe: unknown subscription id " + std::to_string(id));
          continue;
        }
        o.unsubscribed.push_back(it->second);
        by_channel_.erase(it->second);
        by_subscription_.erase(it);
      }
      break;
  }
  return o;
}

void Session::drop_channel(ChannelId channel) {
  const auto it = by_channel_.find(channel);
  if (it == by_channel_.end()) return;
  by_subscription_.erase(it->second);
  by_channel_.erase(it);
}

std::optional<SubscriptionId> Session::subscription(ChannelId channel) const {
  const auto it = by_channel_.find(channel);
  if (it == by_channel_.end()) return std::nullopt;
  return it->second;
}

}  // namespace sbnav::bridge
