#pragma once
/// @file
/// The server's channel table and one client's subscriptions. Both are plain data with no
/// locking: the server guards them with its own mutex.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sbnav/bridge/protocol.hpp"

namespace sbnav::bridge {

/// Channels by id and by topic. A channel that goes away and comes back unchanged gets its old
/// id again, as the spec allows (a client's cached schema stays valid); a changed one a new id.
class ChannelTable {
 public:
  /// Advertises `c` (its id is ignored) and returns it with its id; nullopt when the same
  /// channel is already advertised.
  std::optional<Channel> add(Channel c);
  /// Removes the channel of `topic`; its id, or nullopt when none was advertised.
  std::optional<ChannelId> remove(const std::string& topic);
  const Channel* find(ChannelId id) const;
  const Channel* find(const std::string& topic) const;
  std::vector<Channel> all() const;
  std::size_t size() const { return by_id_.size(); }

 private:
  std::map<ChannelId, Channel> by_id_;
  std::map<std::string, ChannelId> by_topic_;
  std::map<std::string, Channel> retired_;  ///< removed channels, for reusing their ids
  ChannelId next_ = 1;
};

/// One client's subscriptions: at most one per channel, ids chosen by the client.
class Session {
 public:
  struct Outcome {
    std::vector<ChannelId> subscribed, unsubscribed;
    /// Problems to report to the client as status messages (level, text).
    std::vector<std::pair<StatusLevel, std::string>> statuses;
  };
  /// Applies a parsed request against the channels advertised now.
  Outcome apply(const ClientRequest& request, const ChannelTable& channels);
  /// The channel went away: its subscription, if any, ends.
  void drop_channel(ChannelId channel);
  /// The client's subscription on `channel`.
  std::optional<SubscriptionId> subscription(ChannelId channel) const;
  std::size_t size() const { return by_subscription_.size(); }

 private:
  std::map<SubscriptionId, ChannelId> by_subscription_;
  std::map<ChannelId, SubscriptionId> by_channel_;
};

}  // namespace sbnav::bridge
