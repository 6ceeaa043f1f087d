// The EvoLogics modem output decoder on hand-written byte fixtures, the real captures of
// drivers-usbl_evologics (tests/drivers/data/evologics) and bad input.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <string>

#include "evologics_test_util.hpp"
#include "sbnav/drivers/evologics/decoder.hpp"

namespace sbnav::drivers::evologics {
namespace {

using test::command_mode;
using test::decode;
using test::notification_frame;
using test::read_file;

const std::string kData = SBNAV_DRIVERS_DATA "/evologics/";

// 8 data bytes holding a comma, CR, LF and NUL.
const std::string kNastyPayload("a,b\r\nc\0d", 8);

std::string recvim_text(std::string_view data) {
  return "RECVIM," + std::to_string(data.size()) + ",2,1,ack,1234,-47,113,0.0312," +
         std::string(data);
}

TEST(EvologicsDecoder, data_mode_recvim_takes_len_bytes_holding_commas_cr_lf_and_nul) {
  const auto events = decode(notification_frame(recvim_text(kNastyPayload)));
  ASSERT_EQ(events.size(), 1u);
  const Event& ev = events[0].ev;
  EXPECT_EQ(ev.kind, EventKind::kRecvIm);
  EXPECT_TRUE(ev.framed);
  EXPECT_EQ(events[0].data, kNastyPayload);
  EXPECT_EQ(ev.im.source, 2);
  EXPECT_EQ(ev.im.destination, 1);
  EXPECT_TRUE(ev.im.ack);
  EXPECT_EQ(ev.im.duration_us, 1234);
  EXPECT_EQ(ev.im.rssi_db, -47);
  EXPECT_EQ(ev.im.integrity, 113);
  EXPECT_DOUBLE_EQ(ev.im.velocity_mps, 0.0312);
}

TEST(EvologicsDecoder, recvims_and_recvpbm_parse_their_own_header_fields) {
  const std::string ims = "RECVIMS,3,7,1,987654321,2000,-60,90,-0.5,x,y";
  const std::string pbm("RECVPBM,4,9,1,1500,-70,80,1.25,\n\r\0z", 35);
  const auto events = decode(notification_frame(ims) + notification_frame(pbm));
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].ev.kind, EventKind::kRecvIms);
  EXPECT_EQ(events[0].ev.im.timestamp_us, 987654321);
  EXPECT_EQ(events[0].ev.im.source, 7);
  EXPECT_EQ(events[0].data, "x,y");
  EXPECT_EQ(events[1].ev.kind, EventKind::kRecvPbm);
  EXPECT_EQ(events[1].ev.im.source, 9);
  EXPECT_EQ(events[1].ev.im.duration_us, 1500);
  EXPECT_DOUBLE_EQ(events[1].ev.im.velocity_mps, 1.25);
  EXPECT_EQ(events[1].data, std::string("\n\r\0z", 4));
}

TEST(EvologicsDecoder, every_split_point_of_a_frame_gives_the_same_single_event) {
  const std::string frame = notification_frame(recvim_text(kNastyPayload));
  for (std::size_t cut = 0; cut <= frame.size(); ++cut) {
    Decoder d;
    std::vector<test::Owned> events = decode(d, frame.substr(0, cut), 1 << 20);
    const auto rest = decode(d, frame.substr(cut), 1 << 20);
    events.insert(events.end(), rest.begin(), rest.end());
    ASSERT_EQ(events.size(), 1u) << "cut at " << cut;
    EXPECT_EQ(events[0].data, kNastyPayload) << "cut at " << cut;
    EXPECT_EQ(d.counters().stray_bytes + d.counters().discarded_bytes, 0u);
  }
  const auto byte_by_byte = decode(frame, {}, 1);
  ASSERT_EQ(byte_by_byte.size(), 1u);
  EXPECT_EQ(byte_by_byte[0].data, kNastyPayload);
}

TEST(EvologicsDecoder, run_together_frames_come_out_in_order) {
  const std::string bytes = "+++AT:13:DELIVEREDIM,1\r\n+++AT?T:4:1333\r\n" +
                            notification_frame(recvim_text("hi")) + "+++AT:10:FAILEDIM,3\r\n";
  for (const std::size_t chunk : {std::size_t{1}, std::size_t{5}, bytes.size()}) {
    const auto events = decode(bytes, {}, chunk);
    ASSERT_EQ(events.size(), 4u);
    EXPECT_EQ(events[0].ev.kind, EventKind::kDeliveredIm);
    EXPECT_EQ(events[0].ev.address, 1);
    EXPECT_EQ(events[1].ev.kind, EventKind::kPropagationTime);
    EXPECT_EQ(events[1].command, "AT?T");
    EXPECT_EQ(events[1].ev.propagation_time_raw, 1333);
    EXPECT_DOUBLE_EQ(events[1].ev.propagation_time_s, 1333e-6);
    EXPECT_EQ(events[2].data, "hi");
    EXPECT_EQ(events[3].ev.kind, EventKind::kFailedIm);
    EXPECT_EQ(events[3].ev.address, 3);
  }
}

TEST(EvologicsDecoder, oversize_length_is_counted_and_the_next_frame_still_decodes) {
  Decoder d;
  const auto events =
      decode(d, "+++AT:99999:" + std::string(50, 'x') + "\r\n+++AT:13:DELIVEREDIM,2\r\n", 7);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].ev.address, 2);
  EXPECT_EQ(d.counters().oversize_length, 1u);

  Decoder d2;
  EXPECT_TRUE(decode(d2, "+++AT:123456:x\r\n", 1).empty());  // six digits: not a length
  EXPECT_EQ(d2.counters().bad_header, 1u);
}

TEST(EvologicsDecoder, a_frame_with_a_wrong_length_is_dropped_and_decoding_resynchronises) {
  Decoder d;
  const auto events = decode(d, "+++AT:5:DELIVEREDIM,1\r\n+++AT:13:DELIVEREDIM,2\r\n", 3);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].ev.address, 2);
  EXPECT_EQ(d.counters().bad_terminator, 1u);
}

TEST(EvologicsDecoder, a_truncated_frame_cut_by_the_next_one_is_dropped) {
  Decoder d;
  // The first frame lost its tail; its <len> swallows the start of the next frame.
  const auto events = decode(d, "+++AT:20:DELIV+++AT:13:DELIVEREDIM,2\r\n", 1);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].ev.address, 2);
  EXPECT_EQ(d.counters().bad_terminator, 1u);
}

TEST(EvologicsDecoder, a_partial_frame_waits_for_more_bytes_without_counting_an_error) {
  Decoder d;
  EXPECT_TRUE(decode(d, "+++AT:13:DELIVERED", 1).empty());
  const DecoderCounters& c = d.counters();
  EXPECT_EQ(c.bad_header + c.bad_terminator + c.stray_bytes + c.discarded_bytes, 0u);
  const auto events = decode(d, "IM,4\r\n", 1);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].ev.address, 4);
}

TEST(EvologicsDecoder, stray_bytes_in_data_mode_are_counted_and_skipped) {
  Decoder d;
  const auto events = decode(d, std::string("noise\0+-+", 9) + "++++AT:13:DELIVEREDIM,2\r\n", 2);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].ev.address, 2);
  EXPECT_EQ(d.counters().stray_bytes, 10u);  // 9 bytes and the first '+' of "++++"
}

TEST(EvologicsDecoder, bad_headers_are_counted) {
  Decoder d;
  const auto events = decode(d,
                             "+++A T:3:abc\r\n"  // space in the command
                             "+++AT::abc\r\n"    // no length
                             "+++:3:abc\r\n"     // no command
                             "+++AT:3x:abc\r\n"  // not a number
                             "+++AT:13:DELIVEREDIM,7\r\n",
                             1);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].ev.address, 7);
  EXPECT_EQ(d.counters().bad_header, 4u);
}

TEST(EvologicsDecoder, unknown_notifications_are_counted_and_kept_raw) {
  Decoder d;
  const auto events =
      decode(d, std::string("+++AT:12:WHAT,EVER\0\r\r\n+++AT:12:SENDEND,2,im\r\n", 45), 4);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].ev.kind, EventKind::kUnknown);
  EXPECT_EQ(events[0].text, std::string("WHAT,EVER\0\r\r", 12));
  EXPECT_EQ(events[1].ev.kind, EventKind::kOtherNotification);
  EXPECT_EQ(events[1].name, "SENDEND");
  EXPECT_EQ(d.counters().unknown, 1u);
  EXPECT_EQ(d.counters().other_notifications, 1u);
}

TEST(EvologicsDecoder, known_notifications_with_bad_fields_make_no_event) {
  Decoder d;
  const auto events =
      decode(d,
             notification_frame("RECVIM,2,x,1,ack,1234,-47,113,0.0,hi") +
                 notification_frame("RECVIM,2,2,1,maybe,1234,-47,113,0.0,hi") +
                 notification_frame("RECVIM,2,2,1,ack,1234,-47,113,nan,hi") +
                 notification_frame("RECVIM,2,2,1,ack,1234") + notification_frame("DELIVEREDIM,") +
                 notification_frame("FAILEDIM,1,2") + notification_frame("USBLLONG,1,2,3"),
             3);
  EXPECT_TRUE(events.empty());
  EXPECT_EQ(d.counters().bad_fields, 7u);
}

TEST(EvologicsDecoder, recvim_whose_length_disagrees_with_its_frame_is_rejected) {
  Decoder d;
  EXPECT_TRUE(decode(d, notification_frame("RECVIM,5,2,1,ack,1,-1,1,0.0,abc"), 1).empty());
  EXPECT_EQ(d.counters().length_mismatch, 1u);
  DecoderConfig small;
  small.max_im_bytes = 2;
  Decoder d2(small);
  EXPECT_TRUE(decode(d2, notification_frame(recvim_text("abc")), 1).empty());
  EXPECT_EQ(d2.counters().oversize_length, 1u);
}

TEST(EvologicsDecoder, replies_ok_error_busy_name_their_command_in_data_mode) {
  const auto events = decode(
      "+++AT*SENDIM:2:OK\r\n+++AT*SENDIM:18:ERROR WRONG FORMAT\r\n+++AT?T:12:BUSY BACKOFF\r\n"
      "+++AT?MODE:2:AT\r\n");
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[0].ev.kind, EventKind::kOk);
  EXPECT_EQ(events[0].command, "AT*SENDIM");
  EXPECT_EQ(events[1].ev.kind, EventKind::kError);
  EXPECT_EQ(events[1].text, "ERROR WRONG FORMAT");
  EXPECT_EQ(events[2].ev.kind, EventKind::kBusy);
  EXPECT_EQ(events[2].command, "AT?T");
  EXPECT_EQ(events[3].ev.kind, EventKind::kReply);
  EXPECT_EQ(events[3].command, "AT?MODE");
  EXPECT_EQ(events[3].text, "AT");
}

TEST(EvologicsDecoder, propagation_time_unit_is_configurable_and_garbage_is_rejected) {
  DecoderConfig ms;
  ms.propagation_time_unit = TimeUnit::kMilliseconds;
  const auto events = decode("+++AT?T:3:667\r\n", ms);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_DOUBLE_EQ(events[0].ev.propagation_time_s, 0.667);

  Decoder d;
  EXPECT_TRUE(decode(d, "+++AT?T:3:1x4\r\n+++AT?T:2:-5\r\n+++AT?T:0:\r\n", 1).empty());
  EXPECT_EQ(d.counters().bad_fields, 3u);
}

TEST(EvologicsDecoder, multipath_capture_decodes_into_its_eight_rows) {
  const std::string bytes = read_file(kData + "at_p_multipath_response_datamode.bin");
  ASSERT_EQ(bytes.size(), 109u);
  for (const std::size_t chunk : {std::size_t{1}, std::size_t{13}, bytes.size()}) {
    Decoder d;
    const auto events = decode(d, bytes, chunk);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].ev.kind, EventKind::kMultipath);
    EXPECT_EQ(events[0].command, "AT?P");
    ASSERT_EQ(events[0].text.size(), 96u);
    MultipathRow rows[16];
    ASSERT_EQ(parse_multipath(events[0].text, rows, 16), 8);
    EXPECT_EQ(rows[0].time, 10);
    EXPECT_EQ(rows[0].level, 10);
    EXPECT_EQ(rows[3].time, 13);
    EXPECT_EQ(rows[3].level, 16);
    EXPECT_EQ(rows[7].time, 100);
    EXPECT_EQ(rows[7].level, 240);
    EXPECT_EQ(parse_multipath(events[0].text, rows, 7), -1);  // more rows than room
    EXPECT_EQ(d.counters().stray_bytes + d.counters().discarded_bytes, 0u);
  }
  MultipathRow row[1];
  EXPECT_EQ(parse_multipath("10 x\n", row, 1), -1);
}

TEST(EvologicsDecoder, settings_capture_in_command_mode_is_one_reply_of_eighteen_settings) {
  const std::string bytes = read_file(kData + "at_v_settings_dump.bin");
  for (const std::size_t chunk : {std::size_t{1}, std::size_t{7}, bytes.size()}) {
    Decoder d(command_mode());
    d.expect_reply("AT&V");
    const auto events = decode(d, bytes, chunk);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].ev.kind, EventKind::kReply);
    EXPECT_EQ(events[0].command, "AT&V");
    int count = 0;
    std::string sound_speed;
    std::string address;
    EXPECT_TRUE(for_each_setting(events[0].text, [&](std::string_view k, std::string_view v) {
      ++count;
      if (k == "Sound Speed") sound_speed = v;
      if (k == "Local Address") address = v;
    }));
    EXPECT_EQ(count, 18);
    EXPECT_EQ(sound_speed, "1500");
    EXPECT_EQ(address, "2");
  }
  // Without being told, the same lines are unexpected: counted, not misread.
  Decoder d(command_mode());
  const auto events = decode(d, bytes, 1);
  EXPECT_EQ(events.size(), 18u);
  EXPECT_EQ(d.counters().unknown, 18u);
}

TEST(EvologicsDecoder, usbllong_sample_parses_and_its_time_is_one_way_microseconds) {
  std::string text = read_file(kData + "usbllong_sample.txt");
  text = text.substr(text.find("USBLLONG"));
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  for (const bool data_mode : {false, true}) {
    DecoderConfig cfg;
    cfg.data_mode = data_mode;
    const auto events = decode(data_mode ? notification_frame(text) : text + "\r\n", cfg, 3);
    ASSERT_EQ(events.size(), 1u);
    const UsblLong& u = events[0].ev.usbl;
    EXPECT_EQ(events[0].ev.kind, EventKind::kUsblLong);
    EXPECT_DOUBLE_EQ(u.current_time_s, 1464207778.381274);
    EXPECT_DOUBLE_EQ(u.measurement_time_s, 1464207778.075953);
    EXPECT_EQ(u.remote_address, 2);
    EXPECT_DOUBLE_EQ(u.x_m, 13.6015);
    EXPECT_DOUBLE_EQ(u.y_m, 3.1369);
    EXPECT_DOUBLE_EQ(u.z_m, 1.7311);
    EXPECT_DOUBLE_EQ(u.n_m, 3.1369);
    EXPECT_EQ(u.propagation_time_raw, 9377);
    EXPECT_EQ(u.rssi_db, -54);
    EXPECT_EQ(u.integrity, 106);
    EXPECT_DOUBLE_EQ(u.accuracy_m, 0.1698);
    // One-way: c t matches the distance to the remote modem (14.06 m) to 1 cm.
    const double distance_m = std::sqrt(u.x_m * u.x_m + u.y_m * u.y_m + u.z_m * u.z_m);
    EXPECT_NEAR(1500.0 * u.propagation_time_s, distance_m, 0.02);
  }
}

TEST(EvologicsDecoder, command_mode_bare_reply_is_read_only_as_the_expected_command) {
  Decoder d(command_mode());
  auto events = decode(d, "1234\r\n", 1);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].ev.kind, EventKind::kUnknown);

  d.expect_reply("AT?T");
  events = decode(d, "DELIVEREDIM,1\r\n1234\r\n", 1);  // a notification may come first
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].ev.kind, EventKind::kDeliveredIm);
  EXPECT_EQ(events[1].ev.kind, EventKind::kPropagationTime);
  EXPECT_EQ(events[1].command, "AT?T");
  EXPECT_EQ(events[1].ev.propagation_time_raw, 1234);

  d.expect_reply("AT*SENDIM");
  events = decode(d, "ERROR BUFFER FULL\r\nOK\r\n", 1);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].ev.kind, EventKind::kError);
  EXPECT_EQ(events[0].command, "AT*SENDIM");
  EXPECT_EQ(events[1].ev.kind, EventKind::kOk);
  EXPECT_EQ(events[1].command, "");  // nothing was expected any more
}

TEST(EvologicsDecoder, command_mode_recvim_data_with_crlf_is_taken_by_length) {
  const std::string data("ab\r\ncd\n\0", 8);
  const std::string line = recvim_text(data) + "\r\nDELIVEREDIM,2\r\n";
  for (std::size_t chunk = 1; chunk <= line.size(); chunk += 5) {
    Decoder d(command_mode());
    const auto events = decode(d, line, chunk);
    ASSERT_EQ(events.size(), 2u) << chunk;
    EXPECT_EQ(events[0].ev.kind, EventKind::kRecvIm);
    EXPECT_EQ(events[0].data, data);
    EXPECT_FALSE(events[0].ev.framed);
    EXPECT_EQ(events[1].ev.address, 2);
  }
}

TEST(EvologicsDecoder, command_mode_rejects_nul_long_lines_and_wrong_recvim_lengths) {
  DecoderConfig cfg = command_mode();
  cfg.max_line_bytes = 100;
  Decoder d(cfg);
  const auto events = decode(d,
                             std::string("DELIVEREDIM,\0\r\n", 15) + std::string(300, 'A') +
                                 "\r\n"
                                 "RECVIM,3,2,1,ack,1,-1,1,0.0,abcdef\r\n"  // 6 bytes, says 3
                                 "RECVIM,99,2,1,ack,1,-1,1,0.0,abc\r\n"    // above 64
                                 "RECVIM,x,2,1,ack,1,-1,1,0.0,abc\r\n"
                                 "RECVIM,3,2,1\r\n"
                                 "DELIVEREDIM,3\r\n",
                             4);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].ev.address, 3);
  const DecoderCounters& c = d.counters();
  EXPECT_EQ(c.bad_characters, 1u);
  EXPECT_EQ(c.line_too_long, 1u);
  EXPECT_EQ(c.bad_terminator, 1u);
  EXPECT_EQ(c.oversize_length, 1u);
  EXPECT_EQ(c.bad_fields, 2u);
}

TEST(EvologicsDecoder, data_mode_frames_are_also_understood_in_command_mode) {
  Decoder d(command_mode());
  const auto events =
      decode(d, "+++AT:13:DELIVEREDIM,1\r\nOK\r\n+++AT:2x:junk\r\nFAILEDIM,2\r\n", 2);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_TRUE(events[0].ev.framed);
  EXPECT_EQ(events[1].ev.kind, EventKind::kOk);
  EXPECT_EQ(events[2].ev.kind, EventKind::kFailedIm);
  EXPECT_EQ(d.counters().bad_header, 1u);
}

TEST(EvologicsDecoder, random_bytes_never_crash_and_every_byte_is_accounted_for) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  std::string bytes;
  for (int i = 0; i < 200000; ++i) {
    // Bias towards the protocol's own characters so that the parser goes deep.
    const int r = byte(rng);
    bytes += r < 40 ? "+:,\r\n0123456789"[r % 16] : static_cast<char>(byte(rng));
  }
  for (const bool data_mode : {true, false}) {
    DecoderConfig cfg;
    cfg.data_mode = data_mode;
    Decoder d(cfg);
    std::size_t events = 0;
    for (std::size_t i = 0; i < bytes.size(); i += 97) {
      d.feed(std::string_view(bytes).substr(i, 97), [&](const Event&) { ++events; });
    }
    EXPECT_EQ(d.counters().bytes, bytes.size());
    EXPECT_EQ(d.counters().events, events);
  }
}

TEST(EvologicsDecoder, counters_are_listed_by_name_for_health) {
  Decoder d;
  decode(d, "xx+++AT:99999:", 1);
  std::vector<std::string> names;
  std::uint64_t stray = 0;
  d.counters().for_each([&](const char* name, std::uint64_t v) {
    names.emplace_back(name);
    if (std::string_view(name) == "stray_bytes") stray = v;
  });
  EXPECT_EQ(names.size(), 15u);
  EXPECT_EQ(stray, 2u + 9u);  // "xx", then "AT:99999:" after the bad frame's "+++"
  EXPECT_EQ(d.counters().discarded_bytes, 3u);
  EXPECT_EQ(d.counters().oversize_length, 1u);
}

// Regression (found by fuzz.evologics): a command-mode line waiting for its end was scanned
// again from its start on every push, so a long line fed a byte at a time cost its length
// squared. The remembered scan must give the same events and counters in every split.
TEST(EvologicsDecoder, command_mode_lines_resumed_after_a_partial_push_decode_as_in_one_push) {
  DecoderConfig cfg = command_mode();
  cfg.max_line_bytes = 40;
  const std::string bytes = "DELIVEREDIM,7\r\n" + std::string(30, 'A') + "\r\n" +    // unknown
                            "SENDEND,1,0,2,3\r\n" + std::string(60, 'B') + "\r\n" +  // too long
                            std::string(35, 'C') + "," + std::string(10, 'D') + "\r\n" +
                            "RECVIM,3,2,1,ack,1,-1,1,0.0,a\nb\r\n" + "FAILEDIM,9\r\n";
  Decoder whole(cfg);
  const auto expected = decode(whole, bytes, bytes.size());
  ASSERT_EQ(expected.size(), 5u);
  EXPECT_EQ(expected[0].ev.address, 7);
  EXPECT_EQ(expected[1].text, std::string(30, 'A'));
  EXPECT_EQ(expected[3].data, "a\nb");
  EXPECT_EQ(expected[4].ev.address, 9);
  EXPECT_EQ(whole.counters().line_too_long, 2u);
  for (std::size_t chunk = 1; chunk <= 17; ++chunk) {
    Decoder d(cfg);
    const auto got = decode(d, bytes, chunk);
    ASSERT_EQ(got.size(), expected.size()) << chunk;
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].ev.kind, expected[i].ev.kind) << chunk << " " << i;
      EXPECT_EQ(got[i].text, expected[i].text) << chunk << " " << i;
      EXPECT_EQ(got[i].data, expected[i].data) << chunk << " " << i;
    }
    std::vector<std::uint64_t> a, b;
    d.counters().for_each([&](const char*, std::uint64_t v) { a.push_back(v); });
    whole.counters().for_each([&](const char*, std::uint64_t v) { b.push_back(v); });
    EXPECT_EQ(a, b) << chunk;
  }
}

TEST(EvologicsDecoder, a_long_command_mode_line_fed_one_byte_at_a_time_decodes_once) {
  // 250 lines of 8000 bytes without a comma, one byte per push: 2e6 pushes. Scanned again
  // from the line start on every push (the bug) this was 8e9 byte comparisons, 4 s in a
  // Release build; now it is 20 ms. Its cost is measured in BENCHMARKS.md (Fuzzing), not asserted here: no timed
  // assertions in tests.
  DecoderConfig cfg = command_mode();
  cfg.max_line_bytes = 8000;
  const std::string line = std::string(7998, 'A') + "\r\n";
  Decoder d(cfg);
  std::size_t events = 0;
  for (int i = 0; i < 250; ++i) {
    for (const char c : line) {
      d.feed(std::string_view(&c, 1), [&](const Event&) { ++events; });
    }
  }
  EXPECT_EQ(events, 250u);
  EXPECT_EQ(d.counters().line_too_long, 0u);
}

}  // namespace
}  // namespace sbnav::drivers::evologics
