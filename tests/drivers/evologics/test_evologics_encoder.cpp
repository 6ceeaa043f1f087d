// Encoders of the EvoLogics AT interface (commands and, for the emulator, notifications and
// replies), checked against literal bytes and round-tripped through the decoders.
#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <string>

#include "evologics_test_util.hpp"
#include "sbnav/drivers/evologics/encoder.hpp"

namespace sbnav::drivers::evologics {
namespace {

using test::decode;

const std::string kBinary("a,\r\n\0", 5);

TEST(EvologicsEncoder, send_im_writes_raw_data_with_its_framing) {
  EXPECT_EQ(encode_send_im(3, kBinary, true, {true, LineEnding::kLf}),
            std::string("+++AT*SENDIM,5,3,ack,a,\r\n\0\n", 27));
  EXPECT_EQ(encode_send_im(12, "hi", false, {false, LineEnding::kCr}), "AT*SENDIM,2,12,noack,hi\r");
  EXPECT_EQ(encode_send_im(1, "", true, {false, LineEnding::kCrLf}), "AT*SENDIM,0,1,ack,\r\n");
  EXPECT_EQ(encode_command("AT?T", {true, LineEnding::kLf}), "+++AT?T\n");
  EXPECT_EQ(encode_command("AT&V", {false, LineEnding::kCr}), "AT&V\r");
}

TEST(EvologicsEncoder, send_im_refuses_what_the_modem_cannot_send) {
  const CommandFraming f;
  EXPECT_THROW(encode_send_im(0, "x", true, f), std::invalid_argument);
  EXPECT_THROW(encode_send_im(256, "x", true, f), std::invalid_argument);
  EXPECT_THROW(encode_send_im(1, std::string(65, 'x'), true, f), std::invalid_argument);
  EXPECT_NO_THROW(encode_send_im(1, std::string(64, 'x'), true, f));
  EXPECT_THROW(encode_command("HELLO", f), std::invalid_argument);
  EXPECT_THROW(encode_command(std::string("AT\0", 3), f), std::invalid_argument);
}

TEST(EvologicsEncoder, replies_and_notifications_are_framed_for_each_mode) {
  EXPECT_EQ(frame_reply("AT?T", "1234", true), "+++AT?T:4:1234\r\n");
  EXPECT_EQ(frame_reply("AT?T", "1234", false), "1234\r\n");
  EXPECT_EQ(frame_notification("DELIVEREDIM,2", true), "+++AT:13:DELIVEREDIM,2\r\n");
  EXPECT_EQ(frame_notification(format_failed_im(7), false), "FAILEDIM,7\r\n");
  InstantMessage im;
  im.source = 2;
  im.destination = 1;
  im.ack = true;
  im.duration_us = 1234;
  im.rssi_db = -47;
  im.integrity = 113;
  im.velocity_mps = 0.0312;
  im.data = kBinary;
  EXPECT_EQ(format_recvim(im), std::string("RECVIM,5,2,1,ack,1234,-47,113,0.0312,a,\r\n\0", 42));
}

TEST(EvologicsEncoder, every_notification_round_trips_through_the_decoder_in_both_modes) {
  InstantMessage im;
  im.source = 9;
  im.destination = 4;
  im.ack = false;
  im.timestamp_us = 123456789012;
  im.duration_us = 4321;
  im.rssi_db = -80;
  im.integrity = 77;
  im.velocity_mps = -1.5;
  im.data = kBinary;
  UsblLong u;
  u.current_time_s = 1700000000.25;
  u.measurement_time_s = 1699999999.75;
  u.remote_address = 3;
  u.x_m = 10.5;
  u.y_m = -2.25;
  u.z_m = 30.0;
  u.yaw_rad = 1.5;
  u.propagation_time_raw = 21000;
  u.rssi_db = -60;
  u.integrity = 150;
  u.accuracy_m = 0.5;
  for (const bool data_mode : {true, false}) {
    DecoderConfig cfg;
    cfg.data_mode = data_mode;
    const std::string bytes = frame_notification(format_recvim(im), data_mode) +
                              frame_notification(format_recvims(im), data_mode) +
                              frame_notification(format_recvpbm(im), data_mode) +
                              frame_notification(format_delivered_im(4), data_mode) +
                              frame_notification(format_usbllong(u), data_mode);
    const auto events = decode(bytes, cfg, 3);
    ASSERT_EQ(events.size(), 5u) << data_mode;
    EXPECT_EQ(events[0].ev.kind, EventKind::kRecvIm);
    EXPECT_EQ(events[1].ev.kind, EventKind::kRecvIms);
    EXPECT_EQ(events[2].ev.kind, EventKind::kRecvPbm);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(events[i].data, kBinary);
      EXPECT_EQ(events[i].ev.im.source, 9);
      EXPECT_EQ(events[i].ev.im.destination, 4);
      EXPECT_EQ(events[i].ev.im.duration_us, 4321);
      EXPECT_EQ(events[i].ev.im.rssi_db, -80);
      EXPECT_DOUBLE_EQ(events[i].ev.im.velocity_mps, -1.5);
    }
    EXPECT_FALSE(events[0].ev.im.ack);
    EXPECT_EQ(events[1].ev.im.timestamp_us, 123456789012);
    EXPECT_EQ(events[3].ev.kind, EventKind::kDeliveredIm);
    EXPECT_EQ(events[3].ev.address, 4);
    const UsblLong& got = events[4].ev.usbl;
    EXPECT_DOUBLE_EQ(got.current_time_s, 1700000000.25);
    EXPECT_DOUBLE_EQ(got.z_m, 30.0);
    EXPECT_DOUBLE_EQ(got.yaw_rad, 1.5);
    EXPECT_EQ(got.propagation_time_raw, 21000);
    EXPECT_DOUBLE_EQ(got.propagation_time_s, 0.021);
    EXPECT_EQ(got.integrity, 150);
  }
}

std::vector<Command> commands(std::string_view bytes, std::size_t chunk, CommandDecoder& d,
                              std::vector<std::string>& data) {
  std::vector<Command> out;
  for (std::size_t i = 0; i < bytes.size(); i += chunk) {
    d.feed(bytes.substr(i, chunk), [&](const Command& c) {
      Command copy = c;
      data.emplace_back(c.data);
      data.emplace_back(c.name);
      copy.name = copy.args = copy.data = {};
      out.push_back(copy);
    });
  }
  return out;
}

TEST(EvologicsCommandDecoder, decodes_what_the_driver_writes_in_every_framing_and_split) {
  for (const bool data_mode : {true, false}) {
    for (const LineEnding eol : {LineEnding::kLf, LineEnding::kCr, LineEnding::kCrLf}) {
      const CommandFraming f{data_mode, eol};
      const std::string bytes = encode_send_im(5, kBinary, true, f) + encode_command("AT?T", f) +
                                encode_send_im(6, "x", false, f);
      for (const std::size_t chunk : {std::size_t{1}, std::size_t{4}, bytes.size()}) {
        CommandDecoder d;
        std::vector<std::string> owned;
        const auto got = commands(bytes, chunk, d, owned);
        ASSERT_EQ(got.size(), 3u);
        EXPECT_EQ(owned[0], kBinary);
        EXPECT_EQ(owned[1], "AT*SENDIM");
        EXPECT_EQ(got[0].destination, 5);
        EXPECT_TRUE(got[0].ack);
        EXPECT_EQ(got[0].data_mode, data_mode);
        EXPECT_EQ(owned[3], "AT?T");
        EXPECT_EQ(owned[4], "x");
        EXPECT_FALSE(got[2].ack);
        EXPECT_EQ(d.counters().bad_command + d.counters().bad_terminator, 0u);
      }
    }
  }
}

TEST(EvologicsCommandDecoder, bad_commands_are_counted_and_skipped) {
  CommandDecoder d;
  std::vector<std::string> owned;
  const auto got = commands(
      "HELLO\n"
      "+++AT*SENDIM,65,1,ack,x\n"
      "+++AT*SENDIM,3,1,ack,abcdef\n"
      "+++AT*SENDIM,2,0,ack,ab\n"
      "+++AT*SENDIM,2,1,maybe,ab\n"
      "+++AT?T\n",
      2, d, owned);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(owned[1], "AT?T");
  EXPECT_EQ(d.counters().bad_command, 3u);
  EXPECT_EQ(d.counters().oversize_length, 1u);
  EXPECT_EQ(d.counters().bad_terminator, 1u);
}

// Regression (found by fuzz.evologics): a line waiting for its end was scanned again from its
// start on every push (a long line fed a byte at a time cost its length squared). Resumed
// scans must give the same commands and counters in every split.
TEST(EvologicsCommandDecoder, lines_resumed_after_a_partial_push_decode_as_in_one_push) {
  const std::string bytes = "+++AT?T\r\n" + std::string(300, 'A') + "\n" + "AT" +
                            std::string(200, 'x') + ",arg\r\n" + "+++AT*SENDIM,2,1,ack,\n\r\n" +
                            "\r\nHELLO\n" + "AT+" + std::string(260, 'y') + "\n";
  CommandDecoder whole;
  std::vector<std::string> expected_data;
  const auto expected = commands(bytes, bytes.size(), whole, expected_data);
  ASSERT_EQ(expected.size(), 3u);
  EXPECT_EQ(expected_data[3], "AT" + std::string(200, 'x'));
  EXPECT_EQ(expected_data[4], "\n\r");
  EXPECT_EQ(whole.counters().line_too_long, 2u);
  EXPECT_EQ(whole.counters().bad_command, 1u);
  for (std::size_t chunk = 1; chunk <= 13; ++chunk) {
    CommandDecoder d;
    std::vector<std::string> data;
    const auto got = commands(bytes, chunk, d, data);
    ASSERT_EQ(got.size(), expected.size()) << chunk;
    EXPECT_EQ(data, expected_data) << chunk;
    EXPECT_EQ(d.counters().commands, whole.counters().commands) << chunk;
    EXPECT_EQ(d.counters().line_too_long, whole.counters().line_too_long) << chunk;
    EXPECT_EQ(d.counters().bad_command, whole.counters().bad_command) << chunk;
    EXPECT_EQ(d.counters().discarded_bytes, whole.counters().discarded_bytes) << chunk;
  }
}

TEST(EvologicsCommandDecoder, a_long_line_fed_one_byte_at_a_time_decodes_once) {
  // 250 lines of 8000 bytes, one byte per push (see the decoder's twin test).
  CommandDecoder d(8000);
  const std::string line = "AT" + std::string(7996, 'Z') + "\r\n";
  std::size_t got = 0;
  for (int i = 0; i < 250; ++i) {
    for (const char c : line) d.feed(std::string_view(&c, 1), [&](const Command&) { ++got; });
  }
  EXPECT_EQ(got, 250u);
}

}  // namespace
}  // namespace sbnav::drivers::evologics
