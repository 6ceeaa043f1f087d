// The vehicle role's ranging cycle, driven by modem bytes through the decoder and a clock, with
// authenticated beacon packets as ping and reply.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "evologics_test_util.hpp"
#include "sbnav/drivers/beacon_packet/packet.hpp"
#include "sbnav/drivers/evologics/encoder.hpp"
#include "sbnav/drivers/evologics/ranging.hpp"

namespace sbnav::drivers::evologics {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kT0 = 1'700'000'000'000'000'000;  // UTC ns
constexpr int kBeacon = 1;

const beacon_packet::Key& key() {
  static const beacon_packet::Key k = beacon_packet::Key::from_hex("00112233445566778899aabbccddeeff");
  return k;
}

// The AUV side: decoder plus cycle, fed the modem's bytes at given instants.
class Vehicle {
 public:
  explicit Vehicle(RangingConfig cfg = {}, RangingCycle::ReplyFilter filter = nullptr,
                   DecoderConfig dcfg = {})
      : decoder_(dcfg), cycle_(cfg, std::move(filter)) {}

  std::string modem(std::string_view bytes, std::int64_t now_ns) {
    std::string written;
    decoder_.feed(bytes, [&](const Event& ev) {
      written += cycle_.on_event(ev, now_ns);
      if (!written.empty() && !decoder_.data_mode()) decoder_.expect_reply(cycle_.awaited_reply());
    });
    return written;
  }

  Decoder& decoder() { return decoder_; }
  RangingCycle& cycle() { return cycle_; }

 private:
  Decoder decoder_;
  RangingCycle cycle_;
};

std::string notification(std::string_view text) { return frame_notification(text, true); }

std::string recvim_from(int source, std::string_view data) {
  InstantMessage im;
  im.source = source;
  im.destination = 2;
  im.duration_us = 1000;
  im.data = data;
  return notification(format_recvim(im));
}

std::string beacon_reply(std::uint32_t seq, std::uint32_t ping_seq) {
  beacon_packet::Packet p;
  p.type = beacon_packet::MessageType::kReply;
  p.sender_id = kBeacon;
  p.flags = beacon_packet::flags::kPositionValid;
  p.sequence = seq;
  p.ping_sequence = ping_seq;
  p.time_ns = kT0 + 666'667'000;
  p.lat_deg = 43.1;
  p.lon_deg = 5.9;
  p.depth_m = 0.5;
  p.accuracy_m = 0.02;
  return std::string(beacon_packet::encode(p, key()).view());
}

TEST(EvologicsRanging, a_full_cycle_gives_the_one_way_range_paired_with_the_beacon_reply) {
  // Ping and reply are authenticated beacon packets; the filter accepts only a reply with a
  // good MAC answering this cycle's ping.
  beacon_packet::Sender auv(key(), 2, 100);
  beacon_packet::Receiver rx(key());
  std::uint32_t ping_seq = 0;
  Vehicle v(RangingConfig{}, [&](std::string_view data) {
    beacon_packet::Packet p;
    return rx.accept(data, kT0, p) == beacon_packet::Verdict::kAccepted &&
           p.type == beacon_packet::MessageType::kReply && p.ping_sequence == ping_seq;
  });

  beacon_packet::Packet ping;
  ping.type = beacon_packet::MessageType::kPing;
  ping.time_ns = kT0;
  ping_seq = auv.next_sequence();
  const beacon_packet::Encoded ping_bytes = auv.send(ping);
  const std::string cmd = v.cycle().start(kT0, ping_bytes.view());
  EXPECT_EQ(cmd, "+++AT*SENDIM,24,1,ack," + std::string(ping_bytes.view()) + "\n");
  EXPECT_TRUE(v.cycle().busy());
  EXPECT_EQ(v.cycle().deadline_ns(), kT0 + 10'000 * kMs);

  EXPECT_EQ(v.modem("+++AT*SENDIM:2:OK\r\n", kT0 + 5 * kMs), "");
  EXPECT_EQ(v.modem(notification("DELIVEREDIM,1"), kT0 + 1400 * kMs), "+++AT?T\n");
  EXPECT_EQ(v.cycle().deadline_ns(), kT0 + 3400 * kMs);
  EXPECT_EQ(v.modem("+++AT?T:6:666667\r\n", kT0 + 1410 * kMs), "");
  EXPECT_TRUE(v.cycle().take_results().empty());  // waiting for the reply
  EXPECT_EQ(v.modem(recvim_from(kBeacon, beacon_reply(7, ping_seq - 1)), kT0 + 2 * 1000 * kMs),
            "");  // answers an older ping: refused
  v.modem(recvim_from(kBeacon, beacon_reply(8, ping_seq)), kT0 + 2100 * kMs);

  const auto results = v.cycle().take_results();
  ASSERT_EQ(results.size(), 1u);
  const CycleResult& r = results[0];
  EXPECT_TRUE(r.measured());
  EXPECT_EQ(r.cycle, 0u);
  EXPECT_DOUBLE_EQ(r.travel_time_s, 0.666667);
  EXPECT_DOUBLE_EQ(r.range_m, 1500.0 * 0.666667);
  EXPECT_EQ(r.transmit_ns, kT0);
  EXPECT_EQ(r.delivered_ns, kT0 + 1400 * kMs);
  EXPECT_EQ(r.stamp_ns, kT0 + 666'667'000);
  EXPECT_EQ(r.reply_ns, kT0 + 2100 * kMs);
  EXPECT_EQ(r.reply_data(), beacon_reply(8, ping_seq));
  EXPECT_FALSE(v.cycle().busy());
  EXPECT_EQ(v.cycle().counters().measured, 1u);
  EXPECT_EQ(v.cycle().counters().replies_rejected, 1u);
  EXPECT_EQ(v.cycle().counters().faulty(), 0u);
}

TEST(EvologicsRanging, a_reply_before_the_time_answer_is_kept_until_the_range_is_known) {
  Vehicle v;
  v.cycle().start(kT0, "p");
  v.modem(notification("DELIVEREDIM,1"), kT0 + 100 * kMs);
  v.modem(recvim_from(kBeacon, "reply"), kT0 + 150 * kMs);
  EXPECT_TRUE(v.cycle().busy());
  v.modem("+++AT?T:5:20000\r\n", kT0 + 160 * kMs);
  const auto results = v.cycle().take_results();
  ASSERT_EQ(results.size(), 1u);
  EXPECT_TRUE(results[0].measured());
  EXPECT_DOUBLE_EQ(results[0].range_m, 30.0);
  EXPECT_EQ(results[0].reply_data(), "reply");
}

TEST(EvologicsRanging, failedim_is_a_faulty_cycle_without_a_range) {
  Vehicle v;
  v.cycle().start(kT0, "p");
  v.modem(notification("FAILEDIM,1"), kT0 + 3000 * kMs);
  const auto results = v.cycle().take_results();
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].outcome, CycleOutcome::kFailedIm);
  EXPECT_TRUE(std::isnan(results[0].range_m));
  EXPECT_EQ(results[0].stamp_ns, -1);
  EXPECT_EQ(v.cycle().counters().failed_im, 1u);
  EXPECT_EQ(v.cycle().counters().faulty(), 1u);
}

TEST(EvologicsRanging, each_deadline_ends_its_cycle_with_its_own_reason) {
  RangingConfig cfg;
  cfg.cycle_timeout_ns = 8000 * kMs;
  cfg.query_timeout_ns = 500 * kMs;
  {
    Vehicle v(cfg);
    v.cycle().start(kT0, "p");
    v.cycle().on_time(kT0 + 7999 * kMs);
    EXPECT_TRUE(v.cycle().busy());
    v.cycle().on_time(kT0 + 8000 * kMs);
    const auto r = v.cycle().take_results();
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(r[0].outcome, CycleOutcome::kDeliveryTimeout);
  }
  {
    Vehicle v(cfg);
    v.cycle().start(kT0, "p");
    v.modem(notification("DELIVEREDIM,1"), kT0 + 1000 * kMs);
    v.cycle().on_time(kT0 + 1500 * kMs);
    const auto r = v.cycle().take_results();
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(r[0].outcome, CycleOutcome::kQueryTimeout);
    EXPECT_TRUE(std::isnan(r[0].range_m));
    // The late answer belongs to no cycle.
    v.modem("+++AT?T:4:1000\r\n", kT0 + 1600 * kMs);
    EXPECT_EQ(v.cycle().counters().unexpected_events, 1u);
  }
  {
    Vehicle v(cfg);
    v.cycle().start(kT0, "p");
    v.modem(notification("DELIVEREDIM,1"), kT0 + 1000 * kMs);
    v.modem("+++AT?T:4:1000\r\n", kT0 + 1010 * kMs);
    v.modem(notification("SENDEND,1,im,1,2"), kT0 + 7000 * kMs);  // events also check time
    EXPECT_TRUE(v.cycle().busy());
    v.modem(notification("SENDEND,1,im,1,2"), kT0 + 8000 * kMs);
    const auto r = v.cycle().take_results();
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(r[0].outcome, CycleOutcome::kNoReply);
    EXPECT_DOUBLE_EQ(r[0].range_m, 1.5);  // measured, but unpaired: not a usable range
    EXPECT_FALSE(r[0].measured());
    EXPECT_EQ(v.cycle().counters().no_reply, 1u);
  }
}

TEST(EvologicsRanging, error_answers_end_the_cycle_in_command_mode_too) {
  DecoderConfig dcfg;
  dcfg.data_mode = false;
  RangingConfig cfg;
  cfg.framing = {false, LineEnding::kCr};
  Vehicle v(cfg, nullptr, dcfg);
  EXPECT_EQ(v.cycle().start(kT0, "p"), "AT*SENDIM,1,1,ack,p\r");
  v.decoder().expect_reply(v.cycle().awaited_reply());
  v.modem("BUSY BACKOFF STATE\r\n", kT0 + 10 * kMs);
  auto r = v.cycle().take_results();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].outcome, CycleOutcome::kSendRejected);

  v.cycle().start(kT0 + 10000 * kMs, "p");
  v.decoder().expect_reply(v.cycle().awaited_reply());
  v.modem("OK\r\n", kT0 + 10010 * kMs);
  EXPECT_EQ(v.modem("DELIVEREDIM,1\r\n", kT0 + 11000 * kMs), "AT?T\r");
  EXPECT_EQ(v.cycle().awaited_reply(), "AT?T");
  v.modem("ERROR NOT ACCEPTED\r\n", kT0 + 11010 * kMs);
  r = v.cycle().take_results();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].outcome, CycleOutcome::kQueryRejected);

  v.cycle().start(kT0 + 20000 * kMs, "p");
  v.decoder().expect_reply(v.cycle().awaited_reply());
  v.modem("OK\r\nDELIVEREDIM,1\r\n", kT0 + 21000 * kMs);
  v.modem("2000\r\n", kT0 + 21010 * kMs);  // a bare line: the answer to AT?T
  v.modem("RECVIM,2,1,2,noack,900,-50,100,0.0,ok\r\n", kT0 + 22000 * kMs);
  r = v.cycle().take_results();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(r[0].measured());
  EXPECT_DOUBLE_EQ(r[0].range_m, 3.0);
}

TEST(EvologicsRanging, implausible_propagation_times_are_refused) {
  for (const char* answer : {"+++AT?T:1:0\r\n", "+++AT?T:8:99000000\r\n"}) {
    Vehicle v;
    v.cycle().start(kT0, "p");
    v.modem(notification("DELIVEREDIM,1"), kT0 + 100 * kMs);
    v.modem(answer, kT0 + 110 * kMs);
    const auto r = v.cycle().take_results();
    ASSERT_EQ(r.size(), 1u) << answer;
    EXPECT_EQ(r[0].outcome, CycleOutcome::kBadPropagationTime);
    EXPECT_TRUE(std::isnan(r[0].range_m));
  }
}

TEST(EvologicsRanging, the_millisecond_unit_scales_the_range) {
  DecoderConfig dcfg;
  dcfg.propagation_time_unit = TimeUnit::kMilliseconds;
  Vehicle v({}, nullptr, dcfg);
  v.cycle().start(kT0, "p");
  v.modem(notification("DELIVEREDIM,1"), kT0 + 100 * kMs);
  v.modem("+++AT?T:3:667\r\n", kT0 + 110 * kMs);
  v.modem(recvim_from(kBeacon, "r"), kT0 + 900 * kMs);
  const auto r = v.cycle().take_results();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_DOUBLE_EQ(r[0].range_m, 1000.5);
}

TEST(EvologicsRanging, others_messages_and_reports_do_not_disturb_the_cycle) {
  Vehicle v;
  v.modem(recvim_from(kBeacon, "before"), kT0 - kMs);  // no cycle running
  v.cycle().start(kT0, "p");
  v.modem(notification("DELIVEREDIM,5") + notification("FAILEDIM,6") + recvim_from(5, "x") +
              "+++AT?T:4:1000\r\n",
          kT0 + 100 * kMs);
  EXPECT_TRUE(v.cycle().busy());
  v.modem(notification("DELIVEREDIM,1"), kT0 + 200 * kMs);
  v.modem("+++AT?T:4:1000\r\n", kT0 + 210 * kMs);
  v.modem(recvim_from(kBeacon, "r"), kT0 + 300 * kMs);
  const auto r = v.cycle().take_results();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(r[0].measured());
  const RangingCounters& c = v.cycle().counters();
  EXPECT_EQ(c.foreign_messages, 2u);
  EXPECT_EQ(c.unexpected_events, 3u);
}

TEST(EvologicsRanging, starting_over_a_running_cycle_counts_an_overrun) {
  Vehicle v;
  v.cycle().start(kT0, "p");
  v.modem(notification("DELIVEREDIM,1") + "+++AT?T:4:1000\r\n", kT0 + 100 * kMs);
  v.cycle().start(kT0 + 5000 * kMs, "q");
  auto r = v.cycle().take_results();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].outcome, CycleOutcome::kOverrun);
  EXPECT_TRUE(std::isnan(r[0].range_m));
  EXPECT_TRUE(v.cycle().busy());
  EXPECT_EQ(v.cycle().counters().cycles, 2u);
  EXPECT_EQ(v.cycle().counters().overruns, 1u);
  EXPECT_THROW(v.cycle().start(kT0, std::string(65, 'x')), std::invalid_argument);
  EXPECT_TRUE(v.cycle().busy());  // the refused start left the running cycle alone
}

TEST(EvologicsRanging, configuration_errors_are_refused) {
  RangingConfig cfg;
  cfg.beacon_address = 0;
  EXPECT_THROW(RangingCycle{cfg}, std::invalid_argument);
  cfg = {};
  cfg.sound_speed_mps = 340.0;
  EXPECT_THROW(RangingCycle{cfg}, std::invalid_argument);
  cfg = {};
  cfg.query_timeout_ns = 0;
  EXPECT_THROW(RangingCycle{cfg}, std::invalid_argument);
}

}  // namespace
}  // namespace sbnav::drivers::evologics
