// Relay of the AUV's estimate to the surface: the vehicle-role driver puts the latest NavEstimate
// of the named estimator into each ping, the beacon-role driver publishes it on nav_relay.
// Both drivers and the modem emulator over loopback TCP; stale, missing and forged estimates.
#include <sbnav/msg/NavEstimatePubSubTypes.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io_test_util.hpp"
#include "evologics_component.hpp"
#include "sbnav/drivers/beacon_packet/packet.hpp"
#include "sbnav/sim/emulators/modem/modem_emulator.hpp"
#include "sbnav/drivers/evologics/encoder.hpp"
#include "sbnav/common/local_frame.hpp"

namespace {
using namespace sbnav;
using namespace sbnav::iotest;

const std::string kKey = "00112233445566778899aabbccddeeff";
const std::string kOtherKey = "ffeeddccbbaa99887766554433221100";
constexpr double kDatumLatDeg = 43.1;
constexpr double kDatumLonDeg = 131.9;

// AUV still at (0, 0, 50 m); ASV still at (300, 400): 502 m, a 0.33 s hop.
TrueState auv(std::int64_t) { return {0.0, 0.0, 50.0, 0.0, 0.0}; }
TrueState asv(std::int64_t) { return {300.0, 400.0, 0.0, 0.0, 0.0}; }

// The EKF's estimate, moving, with an elongated covariance: eigenvalues 2.5 +- sqrt(2.25 + 1),
// so the worst-direction 1-sigma is sqrt(4.3028) = 2.0743 m.
constexpr double kCovXx = 4.0, kCovXy = 1.0, kCovYy = 1.0;
const double kWorstSigmaM = std::sqrt(2.5 + std::sqrt(3.25));

using NavWriter = runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType>;

/// Publishes NavEstimate of some estimators on the AUV's nav topic at 20 Hz, stamped with the
/// UTC clock plus `stamp_offset_ns`, and remembers every sample it wrote.
class NavPublisher {
 public:
  NavPublisher(runtime::dds::Participant& p, const std::string& ns, std::vector<std::string> estimators,
               std::int64_t stamp_offset_ns = 0)
      : estimators_(std::move(estimators)),
        offset_ns_(stamp_offset_ns),
        writer_(p, runtime::dds::topic_name(ns, "auv1", "nav")),
        t0_ns_(utc_now_ns()) {
    thread_ = std::thread([this] {
      while (!stop_) {
        const std::int64_t stamp_ns = utc_now_ns() + offset_ns_;
        for (const auto& name : estimators_) {
          const msg::NavEstimate m = sample(name, stamp_ns);
          {
            std::lock_guard<std::mutex> lock(m_);
            written_[name][stamp_ns] = m;
          }
          writer_.write(m, &stop_);
        }
        std::this_thread::sleep_for(50ms);
      }
    });
  }
  ~NavPublisher() {
    stop_ = true;
    thread_.join();
  }

  /// The sample of `estimator` written with `stamp_ns`, if any.
  std::optional<msg::NavEstimate> written(const std::string& estimator, std::int64_t stamp_ns) {
    std::lock_guard<std::mutex> lock(m_);
    auto it = written_[estimator].find(stamp_ns);
    if (it == written_[estimator].end()) return std::nullopt;
    return it->second;
  }

 private:
  msg::NavEstimate sample(const std::string& name, std::int64_t stamp_ns) const {
    const double t_s = static_cast<double>(stamp_ns - offset_ns_ - t0_ns_) * 1e-9;
    // Estimators far apart: relaying the wrong one is a kilometre off.
    const double shift_m = name == "ekf" ? 0.0 : (name == "pf" ? 1000.0 : -1000.0);
    msg::NavEstimate m;
    m.stamp_ns(stamp_ns);
    m.estimator(name);
    m.x_m(120.3 + 0.5 * t_s + shift_m);
    m.y_m(-45.7 - 0.2 * t_s + shift_m);
    m.lat_deg(std::nan(""));
    m.lon_deg(std::nan(""));
    m.depth_m(50.03);
    m.cov_xx_m2(kCovXx);
    m.cov_xy_m2(kCovXy);
    m.cov_yy_m2(kCovYy);
    m.n_eff(0.0);
    m.initialised(true);
    m.ranges_accepted(3);
    m.ranges_rejected(1);
    return m;
  }

  std::vector<std::string> estimators_;
  std::int64_t offset_ns_;
  NavWriter writer_;
  std::int64_t t0_ns_;
  std::mutex m_;
  std::map<std::string, std::map<std::int64_t, msg::NavEstimate>> written_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

struct Relayed {
  msg::NavEstimate nav;
  std::int64_t received_ns = 0;
};

class ModemRelay : public ::testing::Test {
 protected:
  void SetUp() override {
    ns_ = private_namespace();
    p_ = std::make_unique<runtime::dds::Participant>("modem_relay_test");
    health_ = std::make_unique<HealthWatch>(*p_);
    relay_reader_ = std::make_unique<runtime::dds::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>>(
        *p_, runtime::dds::topic_name(ns_, "auv1", "nav_relay"), [this](const msg::NavEstimate& n) {
          relayed_.push({n, utc_now_ns()});
        });
  }

  std::string vehicle_yaml(int port, const std::string& extra) const {
    return "role: vehicle\nvehicle: auv1\nns: " + ns_ +
           "\nhost: 127.0.0.1\nport: " + std::to_string(port) +
           "\nown_address: 1\npeer_address: 2\nperiod_s: 0.5\nreply_timeout_s: 0.45\n"
           "query_timeout_s: 0.2\npsk_hex: \"" +
           kKey + "\"\ndatum_lat_deg: 43.1\ndatum_lon_deg: 131.9\nhealth_period_s: 0.1\n" + extra;
  }
  std::string beacon_yaml(int port, const std::string& extra = "relay_vehicle: auv1\n") const {
    return "role: beacon\nvehicle: asv1\nbeacon_vehicle: asv1\nns: " + ns_ +
           "\nhost: 127.0.0.1\nport: " + std::to_string(port) +
           "\nown_address: 2\npeer_address: 1\npsk_hex: \"" + kKey +
           "\"\ndatum_lat_deg: 43.1\ndatum_lon_deg: 131.9\nhealth_period_s: 0.1\n" + extra;
  }
  std::string vehicle_health() const { return "modem/" + ns_ + "/auv1"; }
  std::string beacon_health() const { return "modem/" + ns_ + "/asv1"; }
  std::uint64_t vcount(const std::string& name) {
    return health_->counter(vehicle_health(), name).value_or(999);
  }
  std::uint64_t bcount(const std::string& name) {
    return health_->counter(beacon_health(), name).value_or(999);
  }

  /// Whether, in one Health of the vehicle, the named counters add up to the pings sent.
  bool pings_accounted_for(const std::vector<std::string>& names) {
    return health_->wait(
        vehicle_health(),
        [&](const msg::Health& h) {
          std::uint64_t cycles = 0, sum = 0;
          for (const auto& c : h.counters()) {
            const std::string n = c.name().to_string();
            if (n == "cycle.cycles") cycles = c.value();
            for (const auto& want : names) sum += n == want ? c.value() : 0;
          }
          return cycles > 0 && sum == cycles;
        },
        2s);
  }

  std::unique_ptr<sim::emulators::modem::ModemEmulator> emulator() {
    sim::emulators::modem::ChannelConfig c;
    c.seed = 3;
    c.time_scale = 2.0;
    c.time_noise_s = 1e-5;
    c.ack_timeout_s = 0.2;
    auto e = std::make_unique<sim::emulators::modem::ModemEmulator>(
        std::vector<sim::emulators::modem::ModemSpec>{{1, "auv1", 0}, {2, "asv1", 0}}, c);
    e->start();
    e->set_position("auv1", auv(0).x_m, auv(0).y_m, auv(0).depth_m);
    e->set_position("asv1", asv(0).x_m, asv(0).y_m, asv(0).depth_m);
    return e;
  }

  std::string ns_;
  std::unique_ptr<runtime::dds::Participant> p_;
  std::unique_ptr<HealthWatch> health_;
  Inbox<Relayed> relayed_;
  std::unique_ptr<runtime::dds::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>> relay_reader_;
};

// The EKF's estimate (the DR and PF ones on the same topic, a kilometre away, are not relayed)
// reaches nav_relay with its stamp exact, its position within the packet's 1e-7 deg, its depth
// and its worst-direction sigma within the block's 5 cm.
TEST_F(ModemRelay, evologics_relay_ekf_estimate_reaches_nav_relay_within_packet_precision) {
  TruthPublisher truth(*p_, ns_, {{"asv1", asv}}, "asv1");
  NavPublisher nav(*p_, ns_, {"dr", "ekf", "pf"});
  auto e = emulator();
  std::this_thread::sleep_for(300ms);  // fixes reach the beacon, estimates the vehicle
  Running beacon(drivers::evologics::make_component(), beacon_yaml(e->port(1)));
  Running vehicle(drivers::evologics::make_component(),
                  vehicle_yaml(e->port(0), "relay_estimator: ekf\nrelay_max_age_s: 5\n"));

  ASSERT_TRUE(relayed_.wait([](const std::vector<Relayed>& v) { return v.size() >= 4; }, 15s))
      << "pings answered " << bcount("pings_answered") << ", estimates sent "
      << vcount("estimates_sent");
  const LocalFrame frame(Geodetic{kDatumLatDeg, kDatumLonDeg, 0.0});
  std::int64_t last_stamp_ns = 0;
  for (const Relayed& r : relayed_.all()) {
    const msg::NavEstimate& m = r.nav;
    const auto sent = nav.written("ekf", m.stamp_ns());
    ASSERT_TRUE(sent) << "no ekf sample stamped " << m.stamp_ns();  // the stamp is exact
    EXPECT_GT(m.stamp_ns(), last_stamp_ns);                         // one per ping, newer
    last_stamp_ns = m.stamp_ns();
    EXPECT_LT(r.received_ns - m.stamp_ns(), 1'000'000'000);  // the latest, not an old one
    EXPECT_EQ(m.estimator().to_string(), "relay");
    EXPECT_NEAR(m.x_m(), sent->x_m(), 0.012);  // 1e-7 deg: 5.6 mm north, 4.1 mm east at 43 deg
    EXPECT_NEAR(m.y_m(), sent->y_m(), 0.012);
    const Geodetic g = frame.to_geodetic_2d({sent->x_m(), sent->y_m()});
    const double lat_deg = g.lat_deg, lon_deg = g.lon_deg;
    EXPECT_NEAR(m.lat_deg(), lat_deg, 0.6e-7);
    EXPECT_NEAR(m.lon_deg(), lon_deg, 0.6e-7);
    EXPECT_NEAR(m.depth_m(), 50.03, 0.05);
    EXPECT_NEAR(std::sqrt(m.cov_xx_m2()), kWorstSigmaM, 0.05);
    EXPECT_DOUBLE_EQ(m.cov_yy_m2(), m.cov_xx_m2());
    EXPECT_DOUBLE_EQ(m.cov_xy_m2(), 0.0);
    EXPECT_TRUE(m.initialised());
    EXPECT_EQ(m.ranges_accepted(), 0u);  // the packet does not carry the filter's counters
  }
  ASSERT_TRUE(health_->wait_counter(beacon_health(), "estimates_published", 4, 3s));
  EXPECT_GE(bcount("estimates_received"), bcount("estimates_published"));
  ASSERT_TRUE(health_->wait_counter(vehicle_health(), "estimates_sent", 4, 3s));
  EXPECT_EQ(vcount("relay_stale"), 0u);
  EXPECT_EQ(vcount("relay_invalid"), 0u);
  EXPECT_EQ(vcount("relay_nav_older"), 0u);
  EXPECT_GE(vcount("relay_nav_received"), 10u);
  EXPECT_GE(vcount("cycle.measured"), 3u);  // the longer ping still ranges
  EXPECT_TRUE(pings_accounted_for({"estimates_sent", "relay_no_estimate"}));
  EXPECT_EQ(bcount("pkt.bad_length"), 0u);
}

// Without an estimate of the named estimator (only DR and PF publish), pings carry no block
// and the beacon publishes nothing.
TEST_F(ModemRelay,
       evologics_relay_without_estimate_sends_pings_without_block_and_publishes_nothing) {
  TruthPublisher truth(*p_, ns_, {{"asv1", asv}}, "asv1");
  NavPublisher nav(*p_, ns_, {"dr", "pf"});
  auto e = emulator();
  std::this_thread::sleep_for(300ms);
  Running beacon(drivers::evologics::make_component(), beacon_yaml(e->port(1)));
  Running vehicle(drivers::evologics::make_component(),
                  vehicle_yaml(e->port(0), "relay_estimator: ekf\n"));
  ASSERT_TRUE(health_->wait_counter(beacon_health(), "pings_answered", 4, 15s));
  ASSERT_TRUE(health_->wait_counter(vehicle_health(), "relay_no_estimate", 4, 3s));
  EXPECT_GE(bcount("pkt.accepted"), 4u);
  EXPECT_EQ(bcount("estimates_received"), 0u);
  EXPECT_EQ(bcount("estimates_published"), 0u);
  EXPECT_EQ(vcount("estimates_sent"), 0u);
  EXPECT_EQ(vcount("relay_nav_received"), 0u);  // DR and PF are not the one named
  EXPECT_TRUE(pings_accounted_for({"relay_no_estimate"}));
  EXPECT_TRUE(relayed_.all().empty());
}

// An estimate stamped 120 s ago (default relay_max_age_s 60) is not sent; counted per ping.
TEST_F(ModemRelay, evologics_relay_stale_estimate_is_not_sent_and_counted) {
  TruthPublisher truth(*p_, ns_, {{"asv1", asv}}, "asv1");
  NavPublisher nav(*p_, ns_, {"ekf"}, -120'000'000'000);
  auto e = emulator();
  std::this_thread::sleep_for(300ms);
  Running beacon(drivers::evologics::make_component(), beacon_yaml(e->port(1)));
  Running vehicle(drivers::evologics::make_component(),
                  vehicle_yaml(e->port(0), "relay_estimator: ekf\n"));
  ASSERT_TRUE(health_->wait_counter(beacon_health(), "pings_answered", 4, 15s));
  ASSERT_TRUE(health_->wait_counter(vehicle_health(), "relay_stale", 4, 3s));
  EXPECT_GE(vcount("relay_nav_received"), 1u);
  EXPECT_EQ(vcount("estimates_sent"), 0u);
  // Every ping accounted for once: stale, or (the first, before the reader matched) none yet.
  EXPECT_TRUE(pings_accounted_for({"relay_stale", "relay_no_estimate"}));
  EXPECT_EQ(bcount("estimates_received"), 0u);
  EXPECT_TRUE(relayed_.all().empty());
  EXPECT_EQ(health_->state(vehicle_health()).value_or(0),
            static_cast<int>(runtime::dds::HealthState::kDegraded));
}

// The test plays the AUV's host: pings with an estimate block under another key are refused
// (bad MAC) and nothing is published; the same ping under the right key is published once,
// and its replay is refused.
TEST_F(ModemRelay, evologics_relay_forged_ping_with_estimate_is_rejected_and_nothing_published) {
  TruthPublisher truth(*p_, ns_, {{"asv1", asv}}, "asv1");
  auto e = emulator();
  std::this_thread::sleep_for(300ms);
  Running beacon(drivers::evologics::make_component(), beacon_yaml(e->port(1)));
  namespace asio = boost::asio;
  asio::io_context io;
  asio::ip::tcp::socket s(io);
  s.connect(asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"),
                                    static_cast<unsigned short>(e->port(0))));
  const LocalFrame frame(Geodetic{kDatumLatDeg, kDatumLonDeg, 0.0});
  drivers::beacon_packet::Packet ping;
  ping.type = drivers::beacon_packet::MessageType::kPing;
  drivers::beacon_packet::Estimate est;
  est.stamp_ns = utc_now_ns() - 1'000'000'000;
  const Geodetic g = frame.to_geodetic_2d({-250.0, 80.0});
  est.lat_deg = g.lat_deg;
  est.lon_deg = g.lon_deg;
  est.depth_m = 12.3;
  est.sigma_h_m = 0.8;
  ping.estimate = est;
  const auto send_ping = [&](const drivers::beacon_packet::Encoded& enc) {
    asio::write(s, asio::buffer(drivers::evologics::encode_send_im(2, enc.view(), false, {})));
  };

  drivers::beacon_packet::Sender forger(drivers::beacon_packet::Key::from_hex(kOtherKey), 1, 5000);
  for (int i = 0; i < 3; ++i) {
    ping.time_ns = utc_now_ns();
    send_ping(forger.send(ping));
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(health_->wait_counter(beacon_health(), "pkt.bad_mac", 3, 5s))
      << bcount("pkt.bad_mac");
  std::this_thread::sleep_for(200ms);  // anything published would have arrived
  EXPECT_TRUE(relayed_.all().empty());
  EXPECT_EQ(bcount("estimates_received"), 0u);
  EXPECT_EQ(bcount("estimates_published"), 0u);
  EXPECT_EQ(bcount("pings_answered"), 0u);

  drivers::beacon_packet::Sender auv_sender(drivers::beacon_packet::Key::from_hex(kKey), 1, 7000);
  ping.time_ns = utc_now_ns();
  const drivers::beacon_packet::Encoded good = auv_sender.send(ping);
  send_ping(good);
  ASSERT_TRUE(relayed_.wait([](const std::vector<Relayed>& v) { return !v.empty(); }, 5s));
  send_ping(good);  // replayed
  ASSERT_TRUE(health_->wait_counter(beacon_health(), "pkt.replayed", 1, 5s));
  std::this_thread::sleep_for(200ms);
  const auto all = relayed_.all();
  ASSERT_EQ(all.size(), 1u);
  const msg::NavEstimate& m = all[0].nav;
  EXPECT_EQ(m.stamp_ns(), est.stamp_ns);
  EXPECT_NEAR(m.x_m(), -250.0, 0.012);
  EXPECT_NEAR(m.y_m(), 80.0, 0.012);
  EXPECT_NEAR(m.depth_m(), 12.3, 0.05);
  EXPECT_NEAR(std::sqrt(m.cov_xx_m2()), 0.8, 0.05);
  EXPECT_EQ(bcount("estimates_received"), 1u);
  EXPECT_EQ(bcount("estimates_published"), 1u);
}

// The test plays the AUV's host. A ping older than one ranging period (the beacon's period_s,
// 2 s here: the default of max_packet_age_s) belongs to a cycle that is over: it is refused as
// stale, counted in Health and the stats file, and not answered; a younger one is accepted.
TEST_F(ModemRelay, evologics_beacon_refuses_a_ping_older_than_one_ranging_period_and_counts_it) {
  TruthPublisher truth(*p_, ns_, {{"asv1", asv}}, "asv1");
  auto e = emulator();
  std::this_thread::sleep_for(300ms);
  const std::string stats = ::testing::TempDir() + "/modem_stale_" + ns_ + ".json";
  struct Remove {
    std::string path;
    ~Remove() { std::remove(path.c_str()); }
  } remove_stats{stats};
  auto beacon = std::make_unique<Running>(drivers::evologics::make_component(),
                                          beacon_yaml(e->port(1), "period_s: 2\nstats_file: " + stats + "\n"));
  namespace asio = boost::asio;
  asio::io_context io;
  asio::ip::tcp::socket s(io);
  s.connect(asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"),
                                    static_cast<unsigned short>(e->port(0))));
  drivers::beacon_packet::Sender auv_sender(drivers::beacon_packet::Key::from_hex(kKey), 1, 9000);
  const auto send_ping_aged = [&](double age_s) {
    drivers::beacon_packet::Packet ping;
    ping.type = drivers::beacon_packet::MessageType::kPing;
    ping.time_ns = utc_now_ns() - static_cast<std::int64_t>(age_s * 1e9);
    const auto enc = auv_sender.send(ping);
    asio::write(s, asio::buffer(drivers::evologics::encode_send_im(2, enc.view(), false, {})));
  };
  send_ping_aged(3.0);
  ASSERT_TRUE(health_->wait_counter(beacon_health(), "pkt.stale", 1, 5s)) << bcount("pkt.stale");
  EXPECT_EQ(bcount("pkt.accepted"), 0u);
  EXPECT_EQ(bcount("pings_answered"), 0u);
  EXPECT_EQ(health_->state(beacon_health()).value_or(0),
            static_cast<int>(runtime::dds::HealthState::kDegraded));
  send_ping_aged(1.0);
  ASSERT_TRUE(health_->wait_counter(beacon_health(), "pkt.accepted", 1, 5s));
  EXPECT_EQ(bcount("pkt.stale"), 1u);
  beacon.reset();  // deactivation writes the stats file
  std::ifstream f(stats);
  ASSERT_TRUE(f.good()) << stats;
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["counters"]["pkt.stale"].get<std::uint64_t>(), 1u) << j.dump();
  EXPECT_EQ(j["counters"]["pkt.accepted"].get<std::uint64_t>(), 1u) << j.dump();
}

// The key still overrides the derived default: with max_packet_age_s 60 the same 3 s old ping
// is accepted.
TEST_F(ModemRelay, evologics_beacon_max_packet_age_s_overrides_the_one_period_default) {
  TruthPublisher truth(*p_, ns_, {{"asv1", asv}}, "asv1");
  auto e = emulator();
  std::this_thread::sleep_for(300ms);
  Running beacon(drivers::evologics::make_component(),
                 beacon_yaml(e->port(1), "period_s: 2\nmax_packet_age_s: 60\n"));
  namespace asio = boost::asio;
  asio::io_context io;
  asio::ip::tcp::socket s(io);
  s.connect(asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"),
                                    static_cast<unsigned short>(e->port(0))));
  drivers::beacon_packet::Sender auv_sender(drivers::beacon_packet::Key::from_hex(kKey), 1, 9100);
  drivers::beacon_packet::Packet ping;
  ping.type = drivers::beacon_packet::MessageType::kPing;
  ping.time_ns = utc_now_ns() - 3'000'000'000;
  const auto enc = auv_sender.send(ping);
  asio::write(s, asio::buffer(drivers::evologics::encode_send_im(2, enc.view(), false, {})));
  ASSERT_TRUE(health_->wait_counter(beacon_health(), "pkt.accepted", 1, 5s));
  EXPECT_EQ(bcount("pkt.stale"), 0u);
}

// A beacon without relay_vehicle counts the estimates it receives and publishes none.
TEST_F(ModemRelay, evologics_relay_beacon_without_relay_vehicle_counts_and_publishes_nothing) {
  TruthPublisher truth(*p_, ns_, {{"asv1", asv}}, "asv1");
  NavPublisher nav(*p_, ns_, {"ekf"});
  auto e = emulator();
  std::this_thread::sleep_for(300ms);
  Running beacon(drivers::evologics::make_component(), beacon_yaml(e->port(1), ""));
  Running vehicle(drivers::evologics::make_component(),
                  vehicle_yaml(e->port(0), "relay_estimator: ekf\n"));
  ASSERT_TRUE(health_->wait_counter(beacon_health(), "estimates_received", 3, 15s));
  EXPECT_EQ(bcount("estimates_published"), 0u);
  EXPECT_TRUE(relayed_.all().empty());
}

TEST(ModemRelayParams, evologics_relay_bad_parameters_are_refused_with_the_key) {
  private_namespace();
  auto bad = [](const std::string& yaml) { return configure_error(drivers::evologics::make_component(), yaml); };
  const std::string key = "psk_hex: \"" + kKey + "\"\n";
  EXPECT_NE(
      bad("role: vehicle\nvehicle: a\n" + key + "relay_max_age_s: -1\n").find("relay_max_age_s"),
      std::string::npos);
  EXPECT_NE(
      bad("role: vehicle\nvehicle: a\n" + key + "relay_vehicle: auv1\n").find("relay_vehicle"),
      std::string::npos);
  EXPECT_NE(bad("role: beacon\nvehicle: a\nbeacon_vehicle: a\n" + key + "relay_estimator: ekf\n")
                .find("relay_estimator"),
            std::string::npos);
  EXPECT_NE(
      bad("role: vehicle\nvehicle: a\n" + key + "relay_estimator: " + std::string(33, 'e') + "\n")
          .find("relay_estimator"),
      std::string::npos);
  EXPECT_EQ(bad("role: vehicle\nvehicle: a\n" + key + "relay_estimator: ekf\n"), "");
  EXPECT_EQ(bad("role: beacon\nvehicle: a\nbeacon_vehicle: a\n" + key + "relay_vehicle: auv1\n"),
            "");
}

}  // namespace
