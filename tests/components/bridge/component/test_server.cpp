#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <thread>

#include "server.hpp"

// The server alone (no DDS): a Beast client on loopback, as Foxglove would connect.

namespace {
namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using namespace sbnav::bridge;
using json = nlohmann::json;

struct Client {
  explicit Client(int port, bool subprotocol = true) : ws(io) {
    ws.next_layer().connect({net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)});
    ws.set_option(websocket::stream_base::decorator([subprotocol](websocket::request_type& req) {
      if (subprotocol) req.set(beast::http::field::sec_websocket_protocol, "foxglove.websocket.v1");
    }));
    ws.handshake("127.0.0.1", "/");
  }
  /// The next text message as JSON, skipping binary ones.
  json next_text() {
    for (;;) {
      beast::flat_buffer b;
      ws.read(b);
      if (ws.got_text()) return json::parse(beast::buffers_to_string(b.data()));
    }
  }
  std::vector<std::uint8_t> next_binary() {
    for (;;) {
      beast::flat_buffer b;
      ws.read(b);
      if (!ws.got_text()) {
        const auto* p = static_cast<const std::uint8_t*>(b.data().data());
        return {p, p + b.size()};
      }
    }
  }
  void send(const json& j) {
    ws.text(true);
    ws.write(net::buffer(j.dump()));
  }
  net::io_context io;
  websocket::stream<net::ip::tcp::socket> ws;
};

ServerOptions loopback() {
  ServerOptions o;
  o.bind = "127.0.0.1";
  o.port = 0;
  return o;
}

Payload bytes(std::initializer_list<std::uint8_t> b) { return std::make_shared<const std::vector<std::uint8_t>>(b); }

bool eventually(const std::function<bool()>& f) {
  for (int i = 0; i < 500; ++i) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(Server, a_client_gets_server_info_and_the_channels_then_the_messages_it_subscribed_to) {
  Server s(loopback());
  const ChannelId ch = s.advertise({0, "rt/sbnav/auv1/depth", "cdr", "sbnav::msg::Depth", "struct Depth { double d; };", "omgidl"});
  s.start();
  Client c(s.port());
  const json info = c.next_text();
  EXPECT_EQ(info["op"], "serverInfo");
  const json adv = c.next_text();
  ASSERT_EQ(adv["op"], "advertise");
  EXPECT_EQ(adv["channels"][0]["topic"], "rt/sbnav/auv1/depth");
  c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 7}, {"channelId", ch}}}}});
  ASSERT_TRUE(eventually([&] { return s.subscribers(ch) == 1; }));
  s.publish(ch, 0x0102030405060708ull, bytes({0, 1, 0, 0, 42}));
  const auto f = c.next_binary();
  ASSERT_EQ(f.size(), 18u);
  EXPECT_EQ(f[0], 1);
  EXPECT_EQ(f[1], 7);  // the client's subscription id
  EXPECT_EQ(f[5], 0x08);
  EXPECT_EQ(f[17], 42);
  // A channel advertised while the client is connected reaches it; one that goes is unadvertised.
  s.advertise({0, "rt/sbnav/auv1/dvl", "cdr", "sbnav::msg::DvlVelocity", "", "omgidl"});
  EXPECT_EQ(c.next_text()["channels"][0]["topic"], "rt/sbnav/auv1/dvl");
  s.unadvertise("rt/sbnav/auv1/depth");
  const json un = c.next_text();
  EXPECT_EQ(un["op"], "unadvertise");
  EXPECT_EQ(un["channelIds"][0], ch);
  EXPECT_TRUE(eventually([&] { return s.subscribers(ch) == 0; }));
  s.stop();
}

TEST(Server, bad_requests_get_status_messages_and_the_connection_stays) {
  Server s(loopback());
  s.start();
  Client c(s.port());
  c.next_text();
  c.next_text();
  c.ws.text(true);
  c.ws.write(net::buffer(std::string("{not json")));
  json st = c.next_text();
  EXPECT_EQ(st["op"], "status");
  EXPECT_EQ(st["level"], 2);
  c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", 12345}}}}});
  st = c.next_text();
  EXPECT_NE(st["message"].get<std::string>().find("unknown channel id 12345"), std::string::npos);
  c.send({{"op", "nope"}});
  EXPECT_EQ(c.next_text()["message"], "unknown op 'nope'");
  EXPECT_EQ(s.stats().requests_rejected, 3u);
  s.stop();
}

TEST(Server, an_oversize_frame_closes_with_1009_and_others_are_still_served) {
  ServerOptions o = loopback();
  o.max_request_bytes = 1024;
  Server s(o);
  s.start();
  {
    Client c(s.port());
    c.next_text();
    c.next_text();
    c.ws.text(true);
    c.ws.write(net::buffer(std::string(4096, 'x')));
    beast::flat_buffer b;
    beast::error_code ec;
    c.ws.read(b, ec);
    EXPECT_TRUE(ec);  // closed (or the pipe broke while answering the close: the server hung up)
    EXPECT_EQ(c.ws.reason().code, websocket::close_code::too_big) << ec.message();
  }
  Client again(s.port());
  EXPECT_EQ(again.next_text()["op"], "serverInfo");
  s.stop();
}

TEST(Server, a_client_without_the_subprotocol_or_beyond_max_clients_is_refused) {
  ServerOptions o = loopback();
  o.max_clients = 1;
  Server s(o);
  s.start();
  EXPECT_THROW(Client(s.port(), false), boost::system::system_error);
  Client first(s.port());
  first.next_text();
  EXPECT_THROW(Client{s.port()}, boost::system::system_error);
  EXPECT_EQ(s.stats().refused, 2u);
  s.stop();
}

TEST(Server, a_client_that_never_reads_loses_its_oldest_messages_and_the_publisher_never_waits) {
  ServerOptions o = loopback();
  o.queue.max_messages = 100;
  Server s(o);
  const ChannelId ch = s.advertise({0, "t", "cdr", "X", "", "omgidl"});
  s.start();
  Client c(s.port());
  c.next_text();
  c.next_text();
  c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", ch}}}}});
  ASSERT_TRUE(eventually([&] { return s.subscribers(ch) == 1; }));
  // The client reads nothing more: the kernel buffers fill, then its queue drops the oldest.
  const auto big = std::make_shared<const std::vector<std::uint8_t>>(64 * 1024, 0);
  for (int i = 0; i < 2000; ++i) s.publish(ch, static_cast<std::uint64_t>(i), big);
  EXPECT_TRUE(eventually([&] { return s.stats().dropped > 0; }));
  const auto st = s.stats();
  ASSERT_EQ(st.clients.size(), 1u);
  EXPECT_LE(st.clients[0].queued, 100u);
  s.stop(200);  // a client that never reads cannot block the stop
}

TEST(Server, a_taken_port_is_a_listen_error_that_says_so) {
  Server a(loopback());
  ServerOptions o = loopback();
  o.port = a.port();
  try {
    Server b(o);
    FAIL() << "a second server listened on a taken port";
  } catch (const ListenError& e) {
    EXPECT_NE(std::string(e.what()).find("is taken"), std::string::npos) << e.what();
  }
}

}  // namespace
