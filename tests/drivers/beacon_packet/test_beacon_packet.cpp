// Beacon packets: wire format, precision, and refusal of forged, corrupted, truncated,
// replayed and stale packets.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sbnav/drivers/beacon_packet/packet.hpp"

namespace sbnav::drivers::beacon_packet {
namespace {

constexpr std::int64_t kT0 = 1'700'000'000'000'000'000;
constexpr std::int64_t kS = 1'000'000'000;

const Key& key() {
  static const Key k = Key::from_hex("603deb1015ca71be2b73aef0857d77811f352c073b6108d72d9810a3");
  return k;
}

Packet reply(bool with_estimate) {
  Packet p;
  p.type = MessageType::kReply;
  p.sender_id = 1;
  p.flags = flags::kPositionValid | flags::kDifferential;
  p.sequence = 0x01020304;
  p.time_ns = kT0 + 123456789;
  p.ping_sequence = 77;
  p.lat_deg = 43.123456789;
  p.lon_deg = -5.987654321;
  p.depth_m = 0.4567;
  p.accuracy_m = 0.034;
  if (with_estimate) {
    Estimate e;
    e.stamp_ns = kT0 - 2 * kS;
    e.lat_deg = 43.1201234;
    e.lon_deg = -5.9801234;
    e.depth_m = 512.34;
    e.sigma_h_m = 3.26;
    p.estimate = e;
  }
  return p;
}

std::string bytes_of(const Packet& p, const Key& k = key()) {
  return std::string(encode(p, k).view());
}

// `body` with a correct MAC appended: authentic, whatever its fields say.
std::string sign(std::string body) {
  const auto m = mac(key(), body);
  body.append(reinterpret_cast<const char*>(m.data()), m.size());
  return body;
}

TEST(BeaconPacket, mac_is_hmac_sha256_truncated_to_8_bytes) {
  // RFC 4231 test case 1: key 20 x 0x0b, "Hi There" -> b0344c61d8db3853...
  const Key k(std::vector<std::uint8_t>(20, 0x0b));
  const auto m = mac(k, "Hi There");
  const std::array<std::uint8_t, 8> expect = {0xb0, 0x34, 0x4c, 0x61, 0xd8, 0xdb, 0x38, 0x53};
  EXPECT_EQ(m, expect);
}

TEST(BeaconPacket, sizes_fit_one_instant_message) {
  EXPECT_EQ(bytes_of(reply(false)).size(), 42u);
  EXPECT_EQ(bytes_of(reply(true)).size(), 62u);
  Packet ping;
  ping.type = MessageType::kPing;
  EXPECT_EQ(bytes_of(ping).size(), 24u);
  ping.estimate = reply(true).estimate;
  EXPECT_EQ(bytes_of(ping).size(), 44u);
  EXPECT_LE(62u, kMaxPacketBytes);
}

TEST(BeaconPacket, wire_bytes_are_big_endian_in_the_documented_order) {
  const std::string b = bytes_of(reply(true));
  const auto u = [&](std::size_t i) {
    return static_cast<unsigned>(static_cast<unsigned char>(b[i]));
  };
  EXPECT_EQ(u(0), 1u);     // version
  EXPECT_EQ(u(1), 2u);     // reply
  EXPECT_EQ(u(2), 1u);     // sender
  EXPECT_EQ(u(3), 0x0Bu);  // estimate | position valid | differential
  EXPECT_EQ(u(4), 1u);
  EXPECT_EQ(u(5), 2u);
  EXPECT_EQ(u(6), 3u);
  EXPECT_EQ(u(7), 4u);
  EXPECT_EQ(u(19), 77u);  // ping sequence, low byte
  // latitude 431234568 = 0x19B41E08
  EXPECT_EQ(u(20), 0x19u);
  EXPECT_EQ(u(21), 0xB4u);
  EXPECT_EQ(u(22), 0x1Eu);
  EXPECT_EQ(u(23), 0x08u);
  // depth 457 mm, accuracy 3 cm
  EXPECT_EQ(u(30) * 256 + u(31), 457u);
  EXPECT_EQ(u(32) * 256 + u(33), 3u);
  const auto m = mac(key(), std::string_view(b).substr(0, 54));
  EXPECT_EQ(b.substr(54), std::string(reinterpret_cast<const char*>(m.data()), 8));
}

TEST(BeaconPacket, round_trip_keeps_every_field_to_the_documented_precision) {
  Packet got;
  ASSERT_EQ(decode(bytes_of(reply(true)), key(), got), Verdict::kAccepted);
  const Packet want = reply(true);
  EXPECT_EQ(got.type, MessageType::kReply);
  EXPECT_EQ(got.sender_id, 1);
  EXPECT_EQ(got.flags, flags::kPositionValid | flags::kDifferential);
  EXPECT_EQ(got.sequence, want.sequence);
  EXPECT_EQ(got.time_ns, want.time_ns);
  EXPECT_EQ(got.ping_sequence, 77u);
  EXPECT_NEAR(got.lat_deg, want.lat_deg, 0.5e-7);
  EXPECT_NEAR(got.lon_deg, want.lon_deg, 0.5e-7);
  EXPECT_NEAR(got.depth_m, want.depth_m, 0.0005);
  EXPECT_NEAR(got.accuracy_m, want.accuracy_m, 0.005);
  ASSERT_TRUE(got.estimate.has_value());
  EXPECT_EQ(got.estimate->stamp_ns, want.estimate->stamp_ns);
  EXPECT_NEAR(got.estimate->lat_deg, 43.1201234, 0.5e-7);
  EXPECT_NEAR(got.estimate->depth_m, 512.3, 1e-9);
  EXPECT_NEAR(got.estimate->sigma_h_m, 3.3, 1e-9);
}

TEST(BeaconPacket, unknown_values_travel_as_unknown) {
  Packet p = reply(false);
  p.flags = 0;  // no valid position: latitude and longitude may be unknown
  p.lat_deg = p.lon_deg = p.depth_m = std::nan("");
  p.accuracy_m = 700.0;  // above what 16 bits of cm hold: unknown, never a smaller sigma
  Packet got;
  ASSERT_EQ(decode(bytes_of(p), key(), got), Verdict::kAccepted);
  EXPECT_TRUE(std::isnan(got.lat_deg));
  EXPECT_TRUE(std::isnan(got.lon_deg));
  EXPECT_TRUE(std::isnan(got.depth_m));
  EXPECT_TRUE(std::isnan(got.accuracy_m));
}

TEST(BeaconPacket, values_that_do_not_fit_are_refused_at_the_sender) {
  Packet p = reply(false);
  p.lat_deg = std::nan("");  // with kPositionValid
  EXPECT_THROW(encode(p, key()), std::invalid_argument);
  p = reply(false);
  p.lat_deg = 90.5;
  EXPECT_THROW(encode(p, key()), std::invalid_argument);
  p = reply(false);
  p.lon_deg = -181.0;
  EXPECT_THROW(encode(p, key()), std::invalid_argument);
  p = reply(false);
  p.flags = 0x40;
  EXPECT_THROW(encode(p, key()), std::invalid_argument);
  p = reply(false);
  p.accuracy_m = -1.0;
  EXPECT_THROW(encode(p, key()), std::invalid_argument);
  Packet ping;
  ping.type = MessageType::kPing;
  ping.flags = flags::kPositionValid;
  EXPECT_THROW(encode(ping, key()), std::invalid_argument);
  EXPECT_THROW(Key(std::vector<std::uint8_t>(15, 1)), std::invalid_argument);
  EXPECT_THROW(Key::from_hex("00112233445566778899aabbccddeeXX"), std::invalid_argument);
  EXPECT_THROW(Key::from_hex("001"), std::invalid_argument);
}

TEST(BeaconPacket, every_single_bit_flip_is_rejected) {
  for (const bool est : {false, true}) {
    const std::string good = bytes_of(reply(est));
    for (std::size_t bit = 0; bit < good.size() * 8; ++bit) {
      std::string bad = good;
      bad[bit / 8] = static_cast<char>(bad[bit / 8] ^ (1 << (bit % 8)));
      Packet out;
      const Verdict v = decode(bad, key(), out);
      EXPECT_EQ(v, bit < 8 ? Verdict::kBadVersion : Verdict::kBadMac) << "bit " << bit;
    }
  }
}

TEST(BeaconPacket, truncated_and_extended_packets_are_rejected) {
  const std::string good = bytes_of(reply(true));
  Receiver rx(key());
  Packet out;
  for (std::size_t n = 0; n < good.size(); ++n) {
    const Verdict v = rx.accept(good.substr(0, n), kT0, out);
    EXPECT_EQ(v, n < kPingBytes ? Verdict::kBadLength : Verdict::kBadMac) << n;
  }
  EXPECT_EQ(rx.accept(good + "x", kT0, out), Verdict::kBadMac);
  EXPECT_EQ(rx.accept(good + std::string(10, 'x'), kT0, out), Verdict::kBadLength);
  EXPECT_EQ(rx.counters().bad_length, kPingBytes + 1);
  EXPECT_EQ(rx.counters().accepted, 0u);
  // A correct MAC over a size the type does not have is still refused.
  EXPECT_EQ(decode(sign(good.substr(0, 40)), key(), out), Verdict::kBadLength);
}

TEST(BeaconPacket, forged_and_wrongly_keyed_packets_are_rejected) {
  std::string forged = bytes_of(reply(false));
  for (std::size_t i = forged.size() - kMacBytes; i < forged.size(); ++i) forged[i] = 'F';
  Packet out;
  EXPECT_EQ(decode(forged, key(), out), Verdict::kBadMac);
  const Key other = Key::from_hex("603deb1015ca71be2b73aef0857d77811f352c073b6108d72d9810a4");
  EXPECT_EQ(decode(bytes_of(reply(false), other), key(), out), Verdict::kBadMac);
  // The attacker changes the position and keeps the old MAC.
  Packet moved = reply(false);
  moved.lat_deg += 0.001;
  std::string spliced = bytes_of(moved);
  const std::string orig = bytes_of(reply(false));
  spliced.replace(spliced.size() - kMacBytes, kMacBytes, orig.substr(orig.size() - kMacBytes));
  EXPECT_EQ(decode(spliced, key(), out), Verdict::kBadMac);
}

TEST(BeaconPacket, authentic_but_malformed_packets_are_told_apart) {
  std::string body = bytes_of(reply(false)).substr(0, kReplyBytes - kMacBytes);
  Packet out;
  std::string b = body;
  b[0] = 2;
  EXPECT_EQ(decode(sign(b), key(), out), Verdict::kBadVersion);
  b = body;
  b[1] = 9;
  EXPECT_EQ(decode(sign(b), key(), out), Verdict::kBadType);
  b = body;
  b[3] = static_cast<char>(0x80 | flags::kPositionValid);
  EXPECT_EQ(decode(sign(b), key(), out), Verdict::kBadField);
  b = body;
  b[20] = 0x7F;  // latitude far above 90 deg
  EXPECT_EQ(decode(sign(b), key(), out), Verdict::kBadField);
  b = body;
  b[20] = static_cast<char>(0x80);  // INT32_MIN (unknown) while flagged valid
  b[21] = b[22] = b[23] = 0;
  EXPECT_EQ(decode(sign(b), key(), out), Verdict::kBadField);
  b = body;
  b[3] = flags::kEstimate | flags::kPositionValid;  // says estimate, has none
  EXPECT_EQ(decode(sign(b), key(), out), Verdict::kBadLength);
}

TEST(BeaconPacket, replays_are_refused_per_sender) {
  Receiver rx(key());
  Packet out;
  Packet p = reply(false);
  const std::string first = bytes_of(p);
  EXPECT_EQ(rx.accept(first, kT0, out), Verdict::kAccepted);
  EXPECT_EQ(rx.accept(first, kT0, out), Verdict::kReplayed);  // e.g. an IM retry
  p.sequence -= 1;
  EXPECT_EQ(rx.accept(bytes_of(p), kT0, out), Verdict::kReplayed);
  p.sequence += 2;
  EXPECT_EQ(rx.accept(bytes_of(p), kT0, out), Verdict::kAccepted);
  EXPECT_EQ(rx.last_sequence(1), p.sequence);
  p.sender_id = 2;
  p.sequence = 5;  // another sender's own numbering
  EXPECT_EQ(rx.accept(bytes_of(p), kT0, out), Verdict::kAccepted);
  EXPECT_FALSE(rx.last_sequence(3).has_value());
  EXPECT_EQ(rx.counters().accepted, 3u);
  EXPECT_EQ(rx.counters().replayed, 2u);
}

TEST(BeaconPacket, stale_and_future_packets_are_refused_when_clocks_are_checked) {
  Receiver rx(key(), ReceiverConfig{10 * kS, 2 * kS});
  Packet p = reply(false);
  Packet out;
  p.time_ns = kT0 - 11 * kS;
  EXPECT_EQ(rx.accept(bytes_of(p), kT0, out), Verdict::kStale);
  p.sequence += 1;
  p.time_ns = kT0 + 3 * kS;
  EXPECT_EQ(rx.accept(bytes_of(p), kT0, out), Verdict::kFuture);
  p.sequence += 1;
  p.time_ns = kT0 - 9 * kS;
  EXPECT_EQ(rx.accept(bytes_of(p), kT0, out), Verdict::kAccepted);
  p.sequence += 1;
  p.time_ns = std::numeric_limits<std::int64_t>::min();  // no overflow in the age
  EXPECT_EQ(rx.accept(bytes_of(p), kT0, out), Verdict::kStale);
  EXPECT_EQ(rx.counters().stale, 2u);
  EXPECT_EQ(rx.counters().future, 1u);
  // A refused packet does not advance the replay window.
  EXPECT_EQ(rx.last_sequence(1), reply(false).sequence + 2);
}

TEST(BeaconPacket, sender_numbers_its_packets) {
  Sender s(key(), 4, 1000);
  Receiver rx(key());
  Packet out;
  for (std::uint32_t i = 0; i < 3; ++i) {
    const Encoded e = s.send(reply(false));
    ASSERT_EQ(rx.accept(e.view(), kT0, out), Verdict::kAccepted);
    EXPECT_EQ(out.sender_id, 4);
    EXPECT_EQ(out.sequence, 1000 + i);
  }
  EXPECT_EQ(s.next_sequence(), 1003u);
  Sender last(key(), 4, std::numeric_limits<std::uint32_t>::max());
  EXPECT_THROW(last.send(reply(false)), std::overflow_error);
}

TEST(BeaconPacket, counters_are_listed_by_name_for_health) {
  Receiver rx(key());
  Packet out;
  rx.accept("short", kT0, out);
  std::vector<std::string> names;
  rx.counters().for_each([&](const char* n, std::uint64_t v) {
    names.emplace_back(n);
    if (std::string_view(n) == "bad_length") {
      EXPECT_EQ(v, 1u);
    }
  });
  EXPECT_EQ(names.size(), 9u);
}

}  // namespace
}  // namespace sbnav::drivers::beacon_packet
