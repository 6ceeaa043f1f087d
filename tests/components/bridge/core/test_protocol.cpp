#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "sbnav/bridge/protocol.hpp"

namespace {
using namespace sbnav::bridge;
using json = nlohmann::json;

TEST(Protocol, message_data_frame_is_opcode_subscription_and_receive_time_little_endian_then_payload) {
  const std::uint8_t payload[] = {0xaa, 0xbb};
  const auto f = message_data_frame(0x01020304u, 0x1122334455667788ull, payload, 2);
  const std::vector<std::uint8_t> want = {0x01, 0x04, 0x03, 0x02, 0x01, 0x88, 0x77, 0x66, 0x55,
                                          0x44, 0x33, 0x22, 0x11, 0xaa, 0xbb};
  EXPECT_EQ(f, want);
}

TEST(Protocol, server_messages_carry_the_fields_of_the_spec) {
  const json info = json::parse(server_info_json("n", {}, "42", json::object()));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_TRUE(info["capabilities"].is_array());
  EXPECT_EQ(info["sessionId"], "42");
  const json adv = json::parse(advertise_json({{7, "rt/sbnav/auv1/dvl", "cdr", "sbnav::msg::DvlVelocity", "idl", "omgidl"}}));
  EXPECT_EQ(adv["op"], "advertise");
  EXPECT_EQ(adv["channels"][0]["id"], 7);
  EXPECT_EQ(adv["channels"][0]["schemaEncoding"], "omgidl");
  EXPECT_EQ(adv["channels"][0]["schemaName"], "sbnav::msg::DvlVelocity");
  EXPECT_EQ(json::parse(unadvertise_json({7, 8}))["channelIds"], json::array({7, 8}));
  const json st = json::parse(status_json(StatusLevel::kError, "bad \xff byte"));
  EXPECT_EQ(st["level"], 2);  // a non-UTF-8 byte is replaced, not thrown on
}

TEST(Protocol, subscribe_and_unsubscribe_parse) {
  auto r = parse_client_text(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":1,"channelId":5}]})");
  ASSERT_EQ(r.kind, ClientRequest::Kind::kSubscribe);
  ASSERT_EQ(r.subscribe.size(), 2u);
  EXPECT_EQ(r.subscribe[1], std::make_pair(1u, 5u));
  r = parse_client_text(R"({"op":"unsubscribe","subscriptionIds":[0,1]})");
  ASSERT_EQ(r.kind, ClientRequest::Kind::kUnsubscribe);
  EXPECT_EQ(r.unsubscribe, (std::vector<SubscriptionId>{0, 1}));
  // JavaScript sends 3.0 for 3 at times: a whole number is an id.
  EXPECT_EQ(parse_client_text(R"({"op":"subscribe","subscriptions":[{"id":2.0,"channelId":3}]})").kind,
            ClientRequest::Kind::kSubscribe);
}

TEST(Protocol, bad_frames_give_a_reason_and_never_throw) {
  for (const char* bad : {"", "{", "[]", "{\"op\":1}", "{\"op\":\"subscribe\"}",
                          R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})",
                          R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})",
                          R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})",
                          R"({"op":"unsubscribe","subscriptionIds":["a"]})", R"({"op":"fly"})"}) {
    const auto r = parse_client_text(bad);
    EXPECT_EQ(r.kind, ClientRequest::Kind::kInvalid) << bad;
    EXPECT_FALSE(r.problem.empty()) << bad;
  }
  EXPECT_EQ(parse_client_text(R"({"op":"fly"})").problem, "unknown op 'fly'");
}

TEST(Protocol, ops_that_need_a_capability_we_lack_are_unsupported_not_invalid) {
  EXPECT_EQ(parse_client_text(R"({"op":"getParameters","parameterNames":[]})").kind, ClientRequest::Kind::kUnsupported);
  const std::uint8_t b[] = {1, 0, 0, 0, 0};
  EXPECT_EQ(parse_client_binary(b, sizeof b).kind, ClientRequest::Kind::kUnsupported);
  EXPECT_EQ(parse_client_binary(nullptr, 0).kind, ClientRequest::Kind::kUnsupported);
}

}  // namespace
