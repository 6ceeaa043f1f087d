// The modem driver over loopback TCP against the modem emulator: a vehicle and a beacon driver,
// a synthetic truth publisher, and the faults a real link has (forged packets, lost messages,
// silent modems, a restarted device, garbage).
#include <sbnav/msg/AcousticRangePubSubTypes.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "io_test_util.hpp"
#include "evologics_component.hpp"
#include "modem_emulator_component.hpp"
#include "sbnav/drivers/beacon_packet/packet.hpp"
#include "sbnav/sim/emulators/modem/modem_emulator.hpp"
#include "sbnav/drivers/evologics/decoder.hpp"
#include "sbnav/drivers/evologics/encoder.hpp"

namespace {
using namespace sbnav;
using namespace sbnav::iotest;

constexpr double kSoundSpeedMps = 1500.0;
const std::string kKey = "00112233445566778899aabbccddeeff";
const std::string kOtherKey = "ffeeddccbbaa99887766554433221100";

// AUV still at (0, 0, 50 m); ASV drifting north at 0.5 m/s from (300, 400): about 502 m.
TrueState auv(std::int64_t) { return {0.0, 0.0, 50.0, 0.0, 0.0}; }
std::int64_t g_t0_ns = utc_now_ns();
TrueState asv(std::int64_t t_ns) {
  return {300.0 + 0.5 * static_cast<double>(t_ns - g_t0_ns) * 1e-9, 400.0, 0.0, 0.0, 0.5};
}
double true_range_m(std::int64_t t_ns) {
  const TrueState a = auv(t_ns), b = asv(t_ns);
  return std::sqrt(std::pow(a.x_m - b.x_m, 2) + std::pow(a.y_m - b.y_m, 2) +
                   std::pow(a.depth_m - b.depth_m, 2));
}

class ModemIo : public ::testing::Test {
 protected:
  void SetUp() override {
    ns_ = private_namespace();
    p_ = std::make_unique<runtime::dds::Participant>("modem_io_test");
    health_ = std::make_unique<HealthWatch>(*p_);
    ranges_reader_ = std::make_unique<runtime::dds::Reader<msg::AcousticRange, msg::AcousticRangePubSubType>>(
        *p_, runtime::dds::topic_name(ns_, "auv1", "range"),
        [this](const msg::AcousticRange& r) { ranges_.push(r); });
  }

  std::string vehicle_yaml(int port, const std::string& key = kKey,
                           const std::string& extra = "") const {
    return "role: vehicle\nvehicle: auv1\nns: " + ns_ +
           "\nhost: 127.0.0.1\nport: " + std::to_string(port) +
           "\nown_address: 1\npeer_address: 2\nbeacon_id: 7\nperiod_s: 0.5\nreply_timeout_s: 0.45\n"
           "query_timeout_s: 0.2\nsound_speed_mps: 1500\npsk_hex: \"" +
           key +
           "\"\n"
           "datum_lat_deg: 43.1\ndatum_lon_deg: 131.9\nhealth_period_s: 0.1\n"
           "backoff_initial_s: 0.1\nbackoff_max_s: 0.4\n" +
           extra;
  }
  std::string beacon_yaml(int port, const std::string& key = kKey) const {
    return "role: beacon\nvehicle: asv1\nbeacon_vehicle: asv1\nns: " + ns_ +
           "\nhost: 127.0.0.1\nport: " + std::to_string(port) +
           "\nown_address: 2\npeer_address: 1\npsk_hex: \"" + key +
           "\"\n"
           "datum_lat_deg: 43.1\ndatum_lon_deg: 131.9\nhealth_period_s: 0.1\n"
           "backoff_initial_s: 0.1\nbackoff_max_s: 0.4\n";
  }
  std::string vehicle_health() const { return "modem/" + ns_ + "/auv1"; }
  std::string beacon_health() const { return "modem/" + ns_ + "/asv1"; }

  std::vector<msg::AcousticRange> wait_ranges(int status, std::size_t n,
                                              std::chrono::milliseconds timeout) {
    return iotest::wait_ranges(ranges_, status, n, timeout);
  }
  std::uint64_t vcount(const std::string& name) {
    return health_->counter(vehicle_health(), name).value_or(0);
  }

  /// The library emulator, fed with the test's truth directly.
  std::unique_ptr<sim::emulators::modem::ModemEmulator> library_emulator(sim::emulators::modem::ChannelConfig c = {}) {
    c.seed = 3;
    c.time_scale = 2.0;
    c.time_noise_s = 1e-5;
    c.ack_timeout_s = 0.2;
    auto e = std::make_unique<sim::emulators::modem::ModemEmulator>(
        std::vector<sim::emulators::modem::ModemSpec>{{1, "auv1", 0}, {2, "asv1", 0}}, c);
    e->start();
    const std::int64_t t = utc_now_ns();
    e->set_position("auv1", auv(t).x_m, auv(t).y_m, auv(t).depth_m);
    e->set_position("asv1", asv(t).x_m, asv(t).y_m, asv(t).depth_m);
    return e;
  }

  std::string ns_;
  std::unique_ptr<runtime::dds::Participant> p_;
  std::unique_ptr<HealthWatch> health_;
  Inbox<msg::AcousticRange> ranges_;
  std::unique_ptr<runtime::dds::Reader<msg::AcousticRange, msg::AcousticRangePubSubType>> ranges_reader_;
};

std::map<int, int> read_ports(const std::string& path) {
  std::map<int, int> ports;
  for (int i = 0; i < 200 && ports.empty(); ++i) {
    std::ifstream f(path);
    int address = 0, port = 0;
    std::string vehicle;
    while (f >> address >> port >> vehicle) ports[address] = port;
    if (ports.empty()) std::this_thread::sleep_for(10ms);
  }
  return ports;
}

// Emulator component (truth from GroundTruth topics) + beacon driver (GnssFix) + vehicle
// driver: every published range is the true AUV-ASV distance within the noise, the beacon's
// position is the ASV's at the ping's arrival, and next_ping_ns keeps its promise.
TEST_F(ModemIo, evologics_ranges_equal_the_true_distance_through_emulator_and_both_drivers) {
  TruthPublisher truth(*p_, ns_, {{"auv1", auv}, {"asv1", asv}}, "asv1");
  const std::string ports_file = ::testing::TempDir() + "/modem_ports_" + ns_;
  struct Remove {
    std::string path;
    ~Remove() { std::remove(path.c_str()); }
  } remove_ports_file{ports_file};
  Running emulator(
      sim::emulators::modem::make_modem_emulator_component(),
      "ns: " + ns_ + "\naddresses: \"1, 2\"\nvehicles: \"auv1, asv1\"\nports_file: " + ports_file +
          "\ntime_scale: 2\ntime_noise_s: 0.00005\nseed: 5\nhealth_period_s: 0.1\n");
  const auto ports = read_ports(ports_file);
  ASSERT_EQ(ports.size(), 2u);
  std::this_thread::sleep_for(300ms);  // truth and fixes reach the emulator and the beacon
  Running beacon(drivers::evologics::make_component(), beacon_yaml(ports.at(2)));
  Running vehicle(drivers::evologics::make_component(), vehicle_yaml(ports.at(1)));

  const auto measured = wait_ranges(0, 5, 15s);
  ASSERT_GE(measured.size(), 5u) << "cycles: " << vcount("cycle.cycles") << " no_reply "
                                 << vcount("cycle.no_reply");
  for (const auto& r : measured) {
    EXPECT_EQ(r.beacon_id(), 7);
    EXPECT_FALSE(r.two_way());
    EXPECT_DOUBLE_EQ(r.sound_speed_mps(), kSoundSpeedMps);
    EXPECT_NEAR(r.range_m(), true_range_m(r.stamp_ns()), 0.5);  // 0.08 m noise, 0.5 m/s drift
    EXPECT_NEAR(r.range_m(), kSoundSpeedMps * r.travel_time_s(), 1e-9);
    EXPECT_GT(r.stamp_ns(), r.transmit_ns());
    EXPECT_NEAR(static_cast<double>(r.stamp_ns() - r.transmit_ns()) * 1e-9, r.travel_time_s(),
                1e-6);
    const TrueState b = asv(r.stamp_ns());
    EXPECT_NEAR(r.beacon_x_m(), b.x_m, 0.15);  // fixes at 10 Hz, interpolated, 1e-7 deg steps
    EXPECT_NEAR(r.beacon_y_m(), b.y_m, 0.02);
    EXPECT_NEAR(r.beacon_z_m(), 0.0, 1e-3);
    EXPECT_GT(r.next_ping_ns(), r.stamp_ns());
  }
  const auto all = ranges_.all();
  for (std::size_t k = 1; k < all.size(); ++k) {
    EXPECT_GE(all[k].transmit_ns(), all[k - 1].next_ping_ns()) << k;  // the estimator's promise
    EXPECT_GE(all[k].stamp_ns(), all[k - 1].next_ping_ns()) << k;
  }
  ASSERT_TRUE(health_->wait_counter(vehicle_health(), "cycle.measured", 5, 3s));
  EXPECT_GE(vcount("pkt.accepted"), 5u);
  EXPECT_EQ(vcount("pkt.bad_mac"), 0u);
  ASSERT_TRUE(health_->wait_counter(beacon_health(), "pings_answered", 5, 3s));
  EXPECT_EQ(health_->counter(beacon_health(), "replies_no_position").value_or(99), 0u);
}

// A reply under another key (the test plays the beacon's host) is refused as a bad MAC and
// counted; no range is published, the cycles end as failed.
TEST_F(ModemIo, evologics_forged_reply_is_rejected_and_counted_and_no_range_is_published) {
  auto e = library_emulator();
  Running vehicle(drivers::evologics::make_component(), vehicle_yaml(e->port(0)));
  namespace asio = boost::asio;
  asio::io_context io;
  asio::ip::tcp::socket s(io);
  s.connect(asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"),
                                    static_cast<unsigned short>(e->port(1))));
  const drivers::beacon_packet::Key good = drivers::beacon_packet::Key::from_hex(kKey);
  drivers::beacon_packet::Sender forger(drivers::beacon_packet::Key::from_hex(kOtherKey), 2, 1000);
  drivers::evologics::Decoder dec;
  int forged = 0;
  const auto until = std::chrono::steady_clock::now() + 6s;
  std::array<char, 512> buf{};
  while (forged < 3 && std::chrono::steady_clock::now() < until) {
    const std::size_t n = s.read_some(asio::buffer(buf));
    dec.feed(std::string_view(buf.data(), n), [&](const drivers::evologics::Event& ev) {
      if (ev.kind != drivers::evologics::EventKind::kRecvIm) return;
      drivers::beacon_packet::Packet ping;
      ASSERT_EQ(drivers::beacon_packet::decode(ev.im.data, good, ping), drivers::beacon_packet::Verdict::kAccepted);
      drivers::beacon_packet::Packet reply;
      reply.type = drivers::beacon_packet::MessageType::kReply;
      reply.flags = drivers::beacon_packet::flags::kPositionValid;
      reply.time_ns = utc_now_ns();
      reply.ping_sequence = ping.sequence;
      reply.lat_deg = 43.1;
      reply.lon_deg = 131.9;
      reply.depth_m = 0.0;
      const auto enc = forger.send(reply);
      asio::write(s, asio::buffer(drivers::evologics::encode_send_im(1, enc.view(), false, {})));
      ++forged;
    });
  }
  ASSERT_EQ(forged, 3);
  ASSERT_TRUE(health_->wait_counter(vehicle_health(), "pkt.bad_mac", 3, 5s))
      << vcount("pkt.bad_mac");
  EXPECT_GE(vcount("cycle.replies_rejected"), 3u);
  EXPECT_TRUE(wait_ranges(1, 3, 5s).size() >= 3u);
  EXPECT_TRUE(wait_ranges(0, 1, 10ms).empty());
  EXPECT_EQ(vcount("pkt.accepted"), 0u);
  EXPECT_EQ(health_->state(vehicle_health()).value_or(0),
            static_cast<int>(runtime::dds::HealthState::kDegraded));
}

// A reply under the right key but stamped 1 s ago, two of the vehicle's 0.5 s periods (the
// default of max_packet_age_s is one period), is refused as stale and counted; no range is
// published from it, the cycles end as failed and Health turns degraded.
TEST_F(ModemIo, evologics_vehicle_refuses_a_reply_older_than_one_ranging_period_and_counts_it) {
  auto e = library_emulator();
  Running vehicle(drivers::evologics::make_component(), vehicle_yaml(e->port(0)));
  namespace asio = boost::asio;
  asio::io_context io;
  asio::ip::tcp::socket s(io);
  s.connect(asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"),
                                    static_cast<unsigned short>(e->port(1))));
  const drivers::beacon_packet::Key good = drivers::beacon_packet::Key::from_hex(kKey);
  drivers::beacon_packet::Sender beacon(good, 2, 1000);
  drivers::evologics::Decoder dec;
  int sent = 0;
  const auto until = std::chrono::steady_clock::now() + 6s;
  std::array<char, 512> buf{};
  while (sent < 3 && std::chrono::steady_clock::now() < until) {
    const std::size_t n = s.read_some(asio::buffer(buf));
    dec.feed(std::string_view(buf.data(), n), [&](const drivers::evologics::Event& ev) {
      if (ev.kind != drivers::evologics::EventKind::kRecvIm) return;
      drivers::beacon_packet::Packet ping;
      ASSERT_EQ(drivers::beacon_packet::decode(ev.im.data, good, ping), drivers::beacon_packet::Verdict::kAccepted);
      drivers::beacon_packet::Packet reply;
      reply.type = drivers::beacon_packet::MessageType::kReply;
      reply.flags = drivers::beacon_packet::flags::kPositionValid;
      reply.time_ns = utc_now_ns() - 1'000'000'000;
      reply.ping_sequence = ping.sequence;
      reply.lat_deg = 43.1;
      reply.lon_deg = 131.9;
      reply.depth_m = 0.0;
      const auto enc = beacon.send(reply);
      asio::write(s, asio::buffer(drivers::evologics::encode_send_im(1, enc.view(), false, {})));
      ++sent;
    });
  }
  ASSERT_EQ(sent, 3);
  ASSERT_TRUE(health_->wait_counter(vehicle_health(), "pkt.stale", 3, 5s)) << vcount("pkt.stale");
  EXPECT_GE(vcount("cycle.replies_rejected"), 3u);
  EXPECT_EQ(vcount("pkt.accepted"), 0u);
  EXPECT_EQ(vcount("pkt.bad_mac"), 0u);
  EXPECT_TRUE(wait_ranges(0, 1, 10ms).empty());
  EXPECT_EQ(health_->state(vehicle_health()).value_or(0),
            static_cast<int>(runtime::dds::HealthState::kDegraded));
}

// A beacon with the wrong key refuses every ping (counted on its side); the vehicle's cycles
// end without reply.
TEST_F(ModemIo, evologics_beacon_with_wrong_key_refuses_pings_and_vehicle_cycles_fail) {
  TruthPublisher truth(*p_, ns_, {{"asv1", asv}}, "asv1");
  auto e = library_emulator();
  Running beacon(drivers::evologics::make_component(), beacon_yaml(e->port(1), kOtherKey));
  Running vehicle(drivers::evologics::make_component(), vehicle_yaml(e->port(0)));
  ASSERT_GE(wait_ranges(1, 3, 6s).size(), 3u);
  ASSERT_TRUE(health_->wait_counter(beacon_health(), "pkt.bad_mac", 3, 3s));
  EXPECT_EQ(health_->counter(beacon_health(), "pings_answered").value_or(99), 0u);
  EXPECT_TRUE(wait_ranges(0, 1, 10ms).empty());
  ASSERT_TRUE(health_->wait_counter(vehicle_health(), "cycle.no_reply", 3, 3s));
}

// Every message lost: FAILEDIM ends each cycle as failed (status 1, counted).
TEST_F(ModemIo, evologics_failedim_gives_failed_cycles_with_status_1) {
  sim::emulators::modem::ChannelConfig c;
  c.loss_probability = 1.0;
  auto e = library_emulator(c);
  Running vehicle(drivers::evologics::make_component(), vehicle_yaml(e->port(0)));
  const auto failed = wait_ranges(1, 3, 6s);
  ASSERT_GE(failed.size(), 3u);
  for (const auto& r : failed) {
    EXPECT_TRUE(std::isnan(r.range_m()));
    EXPECT_GT(r.next_ping_ns(), r.transmit_ns());
  }
  ASSERT_TRUE(health_->wait_counter(vehicle_health(), "cycle.failed_im", 3, 3s));
  EXPECT_EQ(vcount("cycle.measured"), 0u);
  EXPECT_GE(e->counters().lost, 3u);
}

// A modem that never answers: the cycle deadline ends each cycle (delivery timeout).
TEST_F(ModemIo, evologics_silent_modem_gives_timeouts_with_status_1) {
  auto e = library_emulator();
  e->set_mute(true);
  Running vehicle(drivers::evologics::make_component(), vehicle_yaml(e->port(0)));
  ASSERT_GE(wait_ranges(1, 3, 6s).size(), 3u);
  ASSERT_TRUE(health_->wait_counter(vehicle_health(), "cycle.delivery_timeouts", 3, 3s));
  EXPECT_EQ(vcount("cycle.measured"), 0u);
}

// The emulator goes away and comes back on the same port: the driver reports the outage
// (Health error, connect failures, back-off), reconnects and measures again.
TEST_F(ModemIo, evologics_driver_reconnects_with_backoff_after_emulator_restart) {
  TruthPublisher truth(*p_, ns_, {{"asv1", asv}}, "asv1");
  auto e = library_emulator();
  std::this_thread::sleep_for(300ms);
  Running beacon(drivers::evologics::make_component(), beacon_yaml(e->port(1)));
  Running vehicle(drivers::evologics::make_component(), vehicle_yaml(e->port(0)));
  ASSERT_GE(wait_ranges(0, 2, 10s).size(), 2u);
  e->stop();
  ASSERT_TRUE(health_->wait_counter(vehicle_health(), "link.connect_failures", 2, 5s));
  EXPECT_EQ(health_->state(vehicle_health()).value_or(0),
            static_cast<int>(runtime::dds::HealthState::kError));
  EXPECT_EQ(vcount("link.connected"), 0u);
  EXPECT_GE(vcount("link.disconnects"), 1u);
  EXPECT_GE(vcount("link.backoff_ms"), 200u);  // doubled from 100 ms
  EXPECT_NE(health_->last_error(vehicle_health()).find("not connected"), std::string::npos);
  ASSERT_TRUE(wait_ranges(1, 1, 3s).size() >= 1u);  // cycles due while away: status 1
  const std::size_t before = wait_ranges(0, 0, 1ms).size();
  e->start();
  e->set_position("auv1", 0.0, 0.0, 50.0);
  const std::int64_t t = utc_now_ns();
  e->set_position("asv1", asv(t).x_m, asv(t).y_m, 0.0);
  ASSERT_GE(wait_ranges(0, before + 2, 10s).size(), before + 2);
  ASSERT_TRUE(health_->wait_counter(vehicle_health(), "link.connects", 2, 3s));
  EXPECT_GE(vcount("cycles_disconnected"), 1u);
}

// Garbage from the device is counted by reason; ranging goes on.
TEST_F(ModemIo, evologics_garbage_from_the_modem_is_counted_and_ranging_goes_on) {
  TruthPublisher truth(*p_, ns_, {{"asv1", asv}}, "asv1");
  auto e = library_emulator();
  std::this_thread::sleep_for(300ms);
  Running beacon(drivers::evologics::make_component(), beacon_yaml(e->port(1)));
  Running vehicle(drivers::evologics::make_component(), vehicle_yaml(e->port(0)));
  ASSERT_GE(wait_ranges(0, 1, 10s).size(), 1u);
  std::string garbage = "\x01\x02 noise +++AT:99999:x\r\n+++AT?T:3:12\r\nRECVIM,garbage\r\n";
  garbage += std::string("\0\xff\xfe", 3) + "+++AT:5:FOO\r\n\r\n+++AT:12:DELIVEREDIM,9\r\n";
  for (int i = 0; i < 3; ++i) e->inject(0, garbage);
  const std::size_t before = wait_ranges(0, 0, 1ms).size();
  ASSERT_GE(wait_ranges(0, before + 3, 10s).size(), before + 3);
  ASSERT_TRUE(health_->wait(
      vehicle_health(),
      [](const msg::Health& h) {
        std::uint64_t stray = 0, bad = 0;
        for (const auto& c : h.counters()) {
          if (c.name().to_string() == "dec.stray_bytes") stray = c.value();
          if (c.name().to_string() == "dec.oversize_length" ||
              c.name().to_string() == "dec.bad_header")
            bad += c.value();
        }
        return stray > 0 && bad > 0;
      },
      3s));
  EXPECT_GE(e->counters().injected_bytes, 3 * garbage.size());
}

TEST(ModemParams, evologics_bad_parameters_are_refused_with_the_key) {
  private_namespace();
  auto bad = [](const std::string& yaml) { return configure_error(drivers::evologics::make_component(), yaml); };
  EXPECT_NE(bad("role: vehicle\nvehicle: a\n").find("psk_hex"), std::string::npos);
  EXPECT_NE(bad("role: boat\nvehicle: a\npsk_hex: \"" + kKey + "\"\n").find("role"),
            std::string::npos);
  EXPECT_NE(bad("vehicle: a\npsk_hex: \"00ff\"\n").find("psk_hex"), std::string::npos);
  EXPECT_NE(bad("role: beacon\nvehicle: a\npsk_hex: \"" + kKey + "\"\n").find("beacon_vehicle"),
            std::string::npos);
  EXPECT_NE(bad("vehicle: a\npsk_hex: \"" + kKey + "\"\nperiod_s: 1\nreply_timeout_s: 2\n")
                .find("reply_timeout_s"),
            std::string::npos);
  EXPECT_NE(bad("vehicle: a\npsk_hex: \"" + kKey + "\"\ntime_unit: s\n").find("time_unit"),
            std::string::npos);
}

}  // namespace
