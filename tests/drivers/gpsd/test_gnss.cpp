// The gnss driver's conversion, the NMEA emulator on TCP and the driver without gpsd.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <thread>

#include "gpsd_component.hpp"
#include "gpsd_harness.hpp"
#include "sbnav/drivers/common/text.hpp"
#include "sbnav/drivers/gpsd/fix_conversion.hpp"
#include "sbnav/sim/emulators/nmea/emulator.hpp"
#include "sbnav/sim/emulators/nmea/epoch.hpp"

namespace {

using namespace sbnav;
using namespace std::chrono_literals;

drivers::gpsd::ConverterConfig datum(double lat, double lon) {
  drivers::gpsd::ConverterConfig c;
  c.datum_lat_deg = lat;
  c.datum_lon_deg = lon;
  c.datum_alt_m = 0.0;
  return c;
}

drivers::gpsd::TpvInput tpv(double lat, double lon) {
  drivers::gpsd::TpvInput in;
  in.mode = 3;
  in.status = 1;
  in.time_ns = 1'700'000'000'000'000'000;
  in.lat_deg = lat;
  in.lon_deg = lon;
  in.alt_hae_m = 0.0;
  return in;
}

TEST(GnssConversion, local_position_is_north_and_east_of_the_datum) {
  drivers::gpsd::FixConverter conv(datum(45.0, 10.0));
  drivers::gpsd::FixOutput out;
  ASSERT_EQ(conv.convert(tpv(45.001, 10.0), out), drivers::gpsd::FixConverter::Verdict::kFix);
  // WGS84 meridian radius at 45 deg: 6367381.8 m -> 0.001 deg = 111.132 m
  EXPECT_NEAR(out.x_m, 111.132, 0.01);
  EXPECT_NEAR(out.y_m, 0.0, 1e-6);
  ASSERT_EQ(conv.convert(tpv(45.0, 10.001), out), drivers::gpsd::FixConverter::Verdict::kFix);
  // prime vertical 6388838.3 m * cos 45 deg -> 78.847 m
  EXPECT_NEAR(out.x_m, 0.0, 1e-3);
  EXPECT_NEAR(out.y_m, 78.847, 0.01);
  EXPECT_EQ(out.stamp_ns, 1'700'000'000'000'000'000);
  EXPECT_EQ(out.fix_type, 3);
  EXPECT_EQ(conv.counters().fixes, 2u);
}

TEST(GnssConversion, bad_tpv_reports_are_counted_by_reason_and_never_published) {
  drivers::gpsd::FixConverter conv(datum(45.0, 10.0));
  drivers::gpsd::FixOutput out;
  std::string why;
  auto in = tpv(45.0, 10.0);
  in.mode = 1;
  EXPECT_EQ(conv.convert(in, out, &why), drivers::gpsd::FixConverter::Verdict::kNoFix);
  in = tpv(drivers::gpsd::kNaN, 10.0);
  EXPECT_EQ(conv.convert(in, out, &why), drivers::gpsd::FixConverter::Verdict::kRejected);
  in = tpv(45.0, INFINITY);
  EXPECT_EQ(conv.convert(in, out, &why), drivers::gpsd::FixConverter::Verdict::kRejected);
  in = tpv(90.5, 10.0);
  EXPECT_EQ(conv.convert(in, out, &why), drivers::gpsd::FixConverter::Verdict::kRejected);
  EXPECT_EQ(why, "latitude/longitude out of range");
  in = tpv(45.0, 10.0);
  in.time_ns = 0;
  EXPECT_EQ(conv.convert(in, out, &why), drivers::gpsd::FixConverter::Verdict::kRejected);
  const auto& c = conv.counters();
  EXPECT_EQ(c.no_fix, 1u);
  EXPECT_EQ(c.rejected_non_finite, 2u);
  EXPECT_EQ(c.rejected_range, 1u);
  EXPECT_EQ(c.rejected_no_time, 1u);
  EXPECT_EQ(c.fixes, 0u);
}

TEST(GnssConversion, fix_type_follows_gpsd_mode_and_status) {
  drivers::gpsd::FixConverter conv(datum(45.0, 10.0));
  drivers::gpsd::FixOutput out;
  auto in = tpv(45.0, 10.0);
  const std::pair<int, int> cases[] = {{2, 1}, {3, 1}, {3, 2}, {3, 4}, {3, 3}};
  const int expected[] = {2, 3, 4, 5, 6};
  for (int i = 0; i < 5; ++i) {
    in.mode = cases[i].first;
    in.status = cases[i].second;
    ASSERT_EQ(conv.convert(in, out), drivers::gpsd::FixConverter::Verdict::kFix);
    EXPECT_EQ(out.fix_type, expected[i]) << i;
  }
  EXPECT_TRUE(std::isnan(out.alt_m) == false);
  in.mode = 2;
  ASSERT_EQ(conv.convert(in, out), drivers::gpsd::FixConverter::Verdict::kFix);
  EXPECT_TRUE(std::isnan(out.alt_m)) << "a 2-D fix has no altitude";
}

TEST(GnssConversion, sigma_prefers_gst_then_epx_epy_then_eph_then_hdop_times_uere) {
  auto cfg = datum(45.0, 10.0);
  cfg.uere_m = 2.0;
  drivers::gpsd::FixConverter conv(cfg);
  drivers::gpsd::FixOutput out;
  auto in = tpv(45.0, 10.0);
  in.hdop = 1.5;
  ASSERT_EQ(conv.convert(in, out), drivers::gpsd::FixConverter::Verdict::kFix);
  EXPECT_DOUBLE_EQ(out.sigma_h_m, 3.0);
  in.eph_m = 2.447747 * 4.0;
  conv.convert(in, out);
  EXPECT_NEAR(out.sigma_h_m, 4.0, 1e-6);
  in.epx_m = 1.959964 * 3.0;
  in.epy_m = 1.959964 * 4.0;
  conv.convert(in, out);
  EXPECT_NEAR(out.sigma_h_m, std::sqrt(12.5), 1e-6);
  in.gst_lat_m = 0.3;
  in.gst_lon_m = 0.4;
  in.gst_time_ns = in.time_ns - 500'000'000;
  conv.convert(in, out);
  EXPECT_NEAR(out.sigma_h_m, std::sqrt(0.125), 1e-12);
  EXPECT_EQ(out.sigma_source, drivers::gpsd::FixOutput::SigmaSource::kGst);
  in.gst_time_ns = in.time_ns - 5'000'000'000;  // stale GST: not this fix's
  conv.convert(in, out);
  EXPECT_EQ(out.sigma_source, drivers::gpsd::FixOutput::SigmaSource::kEpxEpy);
  EXPECT_DOUBLE_EQ(out.hdop, 1.5);
}

TEST(GnssConversion, datum_is_required_unless_taken_from_the_first_fix) {
  EXPECT_THROW(drivers::gpsd::FixConverter(drivers::gpsd::ConverterConfig{}), std::invalid_argument);
  auto bad = datum(95.0, 0.0);
  EXPECT_THROW(drivers::gpsd::FixConverter{bad}, std::invalid_argument);
  drivers::gpsd::ConverterConfig first;
  first.datum_from_first_fix = true;
  drivers::gpsd::FixConverter conv(first);
  EXPECT_FALSE(conv.has_datum());
  drivers::gpsd::FixOutput out;
  ASSERT_EQ(conv.convert(tpv(-33.0, 151.0), out), drivers::gpsd::FixConverter::Verdict::kFix);
  EXPECT_TRUE(conv.has_datum());
  EXPECT_DOUBLE_EQ(out.x_m, 0.0);
  EXPECT_DOUBLE_EQ(out.y_m, 0.0);
  ASSERT_EQ(conv.convert(tpv(-33.001, 151.0), out), drivers::gpsd::FixConverter::Verdict::kFix);
  EXPECT_LT(out.x_m, -110.0);  // south is negative x
}

TEST(GnssEmulator, epoch_utc_parses_iso_times_and_refuses_anything_else) {
  EXPECT_EQ(sim::emulators::nmea::parse_utc("1970-01-01T00:00:00Z"), 0);
  EXPECT_EQ(sim::emulators::nmea::parse_utc("2024-06-01T12:00:00Z"), 1'717'243'200'000'000'000);
  EXPECT_EQ(sim::emulators::nmea::parse_utc("2024-06-01T12:00:00.25Z"), 1'717'243'200'250'000'000);
  for (const char* bad : {"2024-06-01 12:00:00Z", "2024-02-30T00:00:00Z", "2024-06-01T24:00:00Z",
                          "2024-06-01T12:00:00", "2024-06-01T12:00:00.Z", "x"})
    EXPECT_THROW(sim::emulators::nmea::parse_utc(bad), std::invalid_argument) << bad;
}

TEST(GnssEmulator, tcp_clients_receive_checked_gga_gsa_rmc_gst_of_the_position) {
  sim::emulators::nmea::EmulatorConfig cfg;
  cfg.period_s = 0.05;
  sim::emulators::nmea::NmeaEmulator emu(cfg);
  EXPECT_THROW(emu.set_position(drivers::gpsd::kNaN, 0.0, 0.0, 0), std::invalid_argument);
  emu.start();
  ASSERT_GT(emu.port(), 0);
  emu.set_position(-43.5, 172.25, 10.0, 1'717'243'200'000'000'000);
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(emu.port());
  ASSERT_EQ(::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  std::string got;
  char buf[4096];
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (got.size() < 2000 && std::chrono::steady_clock::now() < until) {
    const ssize_t n = ::recv(s, buf, sizeof buf, 0);
    if (n <= 0) break;
    got.append(buf, static_cast<std::size_t>(n));
  }
  ::close(s);
  sim::emulators::nmea::generator::Splitter sp;
  int gga = 0, rmc = 0, gst = 0, gsa = 0;
  std::string first_gga;
  sp.feed(got, [&](const sim::emulators::nmea::generator::Sentence& x) {
    gga += x.type == "GGA";
    rmc += x.type == "RMC";
    gst += x.type == "GST";
    gsa += x.type == "GSA";
    if (x.type == "GGA" && first_gga.empty()) first_gga = std::string(x.fields);
  });
  EXPECT_GE(gga, 3);
  EXPECT_GE(rmc, 3);
  EXPECT_GE(gst, 3);
  EXPECT_GE(gsa, 3);
  EXPECT_LE(sp.counters().bad(), 1u) << "only the cut-off last sentence";
  EXPECT_EQ(first_gga.substr(0, 42), "120000.00,4330.00000,S,17215.00000,E,1,10,");
  emu.stop();
  emu.stop();  // idempotent
  EXPECT_GE(emu.counters().clients_accepted, 1u);
  EXPECT_GE(emu.counters().epochs, 3u);
}

TEST(GnssEmulator, a_port_in_use_or_a_bad_address_is_a_clear_error) {
  sim::emulators::nmea::NmeaEmulator first({});
  first.start();
  sim::emulators::nmea::EmulatorConfig cfg;
  cfg.port = first.port();
  sim::emulators::nmea::NmeaEmulator second(cfg);
  EXPECT_THROW(second.start(), std::runtime_error);
  cfg.port = 0;
  cfg.bind_address = "not-an-address";
  sim::emulators::nmea::NmeaEmulator third(cfg);
  EXPECT_THROW(third.start(), std::runtime_error);
  cfg.period_s = 0.0;
  EXPECT_THROW(sim::emulators::nmea::NmeaEmulator{cfg}, std::invalid_argument);
}

TEST(GnssDriver, parameters_are_checked) {
  auto configure = [](const std::string& yaml) {
    auto c = drivers::gpsd::make_component();
    auto p = runtime::dds::Params::from_text(yaml, "test");
    c->configure(p);
  };
  EXPECT_THROW(configure("datum_from_first_fix: true\n"), runtime::dds::ParamError);  // no vehicle
  EXPECT_THROW(configure("vehicle: a\n"), runtime::dds::ParamError);                  // no datum
  EXPECT_THROW(configure("vehicle: a\ndatum_from_first_fix: true\nmin_mode: 1\n"), runtime::dds::ParamError);
  EXPECT_THROW(configure("vehicle: a\ndatum_from_first_fix: true\nprot: 1\n"), runtime::dds::ParamError);
}

// Nothing listens on the port: no crash, no busy loop, Health degraded with the reason.
TEST(GnssDriver, without_gpsd_it_retries_with_back_off_and_reports_degraded) {
  gnsstest::use_private_domain();
  const std::string vehicle = "gnss_nogpsd_" + std::to_string(::getpid());
  const std::uint16_t port = gnsstest::free_port();
  gnsstest::Collector col(runtime::dds::topic_name("", vehicle, "gnss"), "gnss/" + vehicle);
  auto c = drivers::gpsd::make_component();
  auto p = runtime::dds::Params::from_text("vehicle: " + vehicle + "\nport: " + std::to_string(port) +
                                     "\ndatum_from_first_fix: true\nreconnect_min_s: 0.05\n"
                                     "reconnect_max_s: 0.4\nhealth_period_s: 0.1\n",
                                 "test");
  c->configure(p);
  c->activate();
  std::this_thread::sleep_for(2s);
  c->deactivate();
  c->release();
  ASSERT_TRUE(col.wait_for([&] { return col.last_state() >= 0; }, 5s));
  EXPECT_EQ(col.last_state(), 2);
  const auto failures = col.last_counter("connect_failures");
  EXPECT_GE(failures, 3u);
  EXPECT_LE(failures, 12u) << "0.05, 0.1, 0.2, 0.4, 0.4 ... s apart";
  EXPECT_EQ(col.fix_count(), 0u);
  EXPECT_NE(std::string(col.health().back().last_error().c_str()).find("cannot connect"),
            std::string::npos);
}

}  // namespace
