#include <gtest/gtest.h>

#include "sbnav/bridge/session.hpp"

namespace {
using namespace sbnav::bridge;

Channel cdr(const std::string& topic, const std::string& schema = "struct A { long a; };") {
  return {0, topic, "cdr", "A", schema, "omgidl"};
}

TEST(ChannelTable, a_channel_that_comes_back_unchanged_gets_its_old_id_and_a_changed_one_a_new_id) {
  ChannelTable t;
  const ChannelId a = t.add(cdr("a"))->id, b = t.add(cdr("b"))->id;
  EXPECT_NE(a, b);
  EXPECT_FALSE(t.add(cdr("a")).has_value());  // already advertised
  EXPECT_EQ(t.remove("a"), a);
  EXPECT_EQ(t.find(a), nullptr);
  EXPECT_EQ(t.add(cdr("a"))->id, a);
  t.remove("b");
  EXPECT_NE(t.add(cdr("b", "struct B { long b; };"))->id, b);
}

TEST(Session, subscribes_reports_unknown_channels_and_reused_ids_and_unsubscribes) {
  ChannelTable t;
  const ChannelId a = t.add(cdr("a"))->id, b = t.add(cdr("b"))->id;
  Session s;
  ClientRequest r;
  r.kind = ClientRequest::Kind::kSubscribe;
  r.subscribe = {{10, a}, {11, 999}, {10, b}};
  auto o = s.apply(r, t);
  EXPECT_EQ(o.subscribed, std::vector<ChannelId>{a});
  ASSERT_EQ(o.statuses.size(), 2u);
  EXPECT_EQ(o.statuses[0].first, StatusLevel::kError);
  EXPECT_NE(o.statuses[0].second.find("unknown channel id 999"), std::string::npos);
  EXPECT_NE(o.statuses[1].second.find("already in use"), std::string::npos);
  EXPECT_EQ(s.subscription(a), 10u);
  r.subscribe = {{12, a}};
  EXPECT_NE(s.apply(r, t).statuses.at(0).second.find("already subscribed"), std::string::npos);
  ClientRequest u;
  u.kind = ClientRequest::Kind::kUnsubscribe;
  u.unsubscribe = {10, 77};
  o = s.apply(u, t);
  EXPECT_EQ(o.unsubscribed, std::vector<ChannelId>{a});
  EXPECT_EQ(o.statuses.at(0).first, StatusLevel::kWarning);
  EXPECT_FALSE(s.subscription(a).has_value());
}

TEST(Session, a_channel_that_goes_away_ends_its_subscription) {
  ChannelTable t;
  const ChannelId a = t.add(cdr("a"))->id;
  Session s;
  ClientRequest r;
  r.kind = ClientRequest::Kind::kSubscribe;
  r.subscribe = {{1, a}};
  s.apply(r, t);
  s.drop_channel(a);
  EXPECT_EQ(s.size(), 0u);
}

}  // namespace
