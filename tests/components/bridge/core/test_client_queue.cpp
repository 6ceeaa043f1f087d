#include <gtest/gtest.h>

#include "sbnav/bridge/client_queue.hpp"

namespace {
using namespace sbnav::bridge;

Outgoing data(ChannelId c, std::uint64_t t, std::size_t bytes = 10) {
  Outgoing o;
  o.channel = c;
  o.receive_ns = t;
  o.payload = std::make_shared<const std::vector<std::uint8_t>>(bytes, 0);
  return o;
}

TEST(ClientQueue, a_full_queue_drops_the_oldest_data_and_counts_it_but_never_a_control_message) {
  ClientQueue q({3, 1u << 20});
  q.push_control("advertise");
  for (std::uint64_t t = 1; t <= 5; ++t) q.push_data(data(1, t));
  EXPECT_EQ(q.dropped(), 2u);
  Outgoing o;
  ASSERT_TRUE(q.pop(o));
  EXPECT_TRUE(o.text);
  EXPECT_EQ(o.json, "advertise");
  for (std::uint64_t t = 3; t <= 5; ++t) {
    ASSERT_TRUE(q.pop(o));
    EXPECT_EQ(o.receive_ns, t);
  }
  EXPECT_FALSE(q.pop(o));
}

TEST(ClientQueue, the_byte_limit_drops_too_but_keeps_the_newest_message) {
  ClientQueue q({100, 100});
  q.push_data(data(1, 1, 60));
  q.push_data(data(1, 2, 60));
  EXPECT_EQ(q.dropped(), 1u);
  q.push_data(data(1, 3, 500));  // larger than the limit alone: kept
  EXPECT_EQ(q.data_messages(), 1u);
  Outgoing o;
  ASSERT_TRUE(q.pop(o));
  EXPECT_EQ(o.receive_ns, 3u);
}

TEST(ClientQueue, a_removed_channel_loses_its_queued_data) {
  ClientQueue q;
  q.push_data(data(1, 1));
  q.push_data(data(2, 2));
  q.drop_channel(1);
  Outgoing o;
  ASSERT_TRUE(q.pop(o));
  EXPECT_EQ(o.channel, 2u);
  EXPECT_FALSE(q.pop(o));
  EXPECT_EQ(q.dropped(), 0u);  // not a slow-client drop
}

}  // namespace
