// NMEA 0183 generator (exact sentences) and splitter (checksums of real receiver logs from the
// gpsd regression suite in ../shared/data/nmea, skipped when that folder is absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "sbnav/drivers/common/text.hpp"
#include "sbnav/sim/emulators/nmea/generator/nmea.hpp"

namespace sbnav::sim::emulators::nmea::generator {
namespace {

const std::string kLogs = SBNAV_SHARED_DATA "/nmea/";
constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kT = 1715949319 * kS;  // 2024-05-17 12:35:19 UTC

Fix munich() {
  Fix f;
  f.time_ns = kT;
  f.quality = 1;
  f.lat_deg = 48.1173;
  f.lon_deg = 11.0 + 31.0 / 60.0;
  f.alt_m = 545.4;
  f.geoid_separation_m = 46.9;
  f.satellites = 8;
  f.hdop = 0.9;
  return f;
}

struct Result {
  SplitterCounters counters;
  std::vector<std::string> bodies;
};

Result split(std::string_view bytes, std::size_t chunk = 1 << 20) {
  Splitter sp;
  Result r;
  const auto on = [&](const Sentence& s) { r.bodies.emplace_back(s.body); };
  for (std::size_t i = 0; i < bytes.size(); i += chunk) sp.feed(bytes.substr(i, chunk), on);
  sp.flush(on);
  r.counters = sp.counters();
  return r;
}

std::string read_log(const std::string& name) {
  std::ifstream in(kLogs + name, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

#define SKIP_WITHOUT_LOGS()                                                    \
  if (!std::filesystem::exists(kLogs)) {                                       \
    GTEST_SKIP() << "no " << kLogs << " (the shared gpsd NMEA logs): skipped"; \
  }

TEST(Nmea, checksum_is_the_xor_of_the_body) {
  EXPECT_EQ(checksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"), 0x47);
  EXPECT_EQ(sentence("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n");
}

TEST(Nmea, gga_and_rmc_are_written_exactly) {
  EXPECT_EQ(gga(munich()),
            "$GPGGA,123519.00,4807.03800,N,01131.00000,E,1,08,0.90,545.400,M,46.900,M,,*59\r\n");
  EXPECT_EQ(rmc(munich()),
            "$GPRMC,123519.00,A,4807.03800,N,01131.00000,E,0.000,,170524,,,A*7A\r\n");
}

TEST(Nmea, hemispheres_speed_course_and_talker) {
  Fix f = munich();
  f.lat_deg = -33.5;
  f.lon_deg = -70.25;
  f.speed_mps = 5.0;
  f.course_rad = -3.14159265358979323846 / 2;  // west
  f.quality = 2;
  GeneratorConfig cfg;
  cfg.talker = "GN";
  cfg.minute_decimals = 4;
  const std::string s = rmc(f, cfg);
  EXPECT_EQ(s.substr(0, s.find('*')),
            "$GNRMC,123519.00,A,3330.0000,S,07015.0000,W,9.719,270.00,170524,,,D");
}

TEST(Nmea, minutes_round_into_degrees_and_time_never_rounds_into_tomorrow) {
  Fix f = munich();
  f.lat_deg = 10.9999999999;
  f.lon_deg = 179.99999999;
  f.time_ns = kT - (kT % (86400 * kS)) + 86400 * kS - 1;  // 23:59:59.999999999
  const std::string s = rmc(f);
  EXPECT_EQ(s.substr(0, s.find('*')),
            "$GPRMC,235959.99,A,1100.00000,N,18000.00000,E,0.000,,170524,,,A");
  GeneratorConfig whole;
  whole.time_decimals = 0;
  EXPECT_EQ(gga(f, whole).substr(7, 7), "235959,");
}

TEST(Nmea, no_fix_leaves_the_position_empty) {
  Fix f;
  f.time_ns = kT;
  f.quality = 0;
  EXPECT_EQ(gga(f), sentence("GPGGA,123519.00,,,,,0,00,,,M,,M,,"));
  EXPECT_EQ(rmc(f), sentence("GPRMC,123519.00,V,,,,,0.000,,170524,,,N"));
  EXPECT_EQ(gsa(f), sentence("GPGSA,A,1,,,,,,,,,,,,,,,"));
}

TEST(Nmea, gst_and_gsa_carry_accuracy_and_satellites) {
  Fix f = munich();
  f.sigma_lat_m = 0.8;
  f.sigma_lon_m = 1.2;
  f.sigma_alt_m = 2.5;
  f.range_rms_m = 1.1;
  f.pdop = 1.8;
  f.vdop = 1.5;
  f.prns[0] = 3;
  f.prns[1] = 17;
  f.prns[2] = 22;
  EXPECT_EQ(gst(f), sentence("GPGST,123519.00,1.100,1.200,0.800,90.0,0.800,1.200,2.500"));
  EXPECT_EQ(gsa(f), sentence("GPGSA,A,3,03,17,22,,,,,,,,,,1.80,0.90,1.50"));
}

TEST(Nmea, the_generator_refuses_what_it_cannot_write) {
  Fix f = munich();
  f.lat_deg = std::nan("");
  EXPECT_THROW(gga(f), std::invalid_argument);
  f = munich();
  f.lat_deg = 90.01;
  EXPECT_THROW(rmc(f), std::invalid_argument);
  f = munich();
  f.hdop = 150.0;
  EXPECT_THROW(gga(f), std::invalid_argument);
  f = munich();
  f.speed_mps = -1.0;
  EXPECT_THROW(rmc(f), std::invalid_argument);
  f = munich();
  f.quality = 9;
  EXPECT_THROW(gga(f), std::invalid_argument);
  GeneratorConfig cfg;
  cfg.talker = "G";
  EXPECT_THROW(gga(munich(), cfg), std::invalid_argument);
}

TEST(Nmea, generated_sentences_pass_the_splitter_and_fit_82_characters) {
  Fix f = munich();
  f.sigma_lat_m = 0.012;
  f.sigma_lon_m = 0.015;
  f.sigma_alt_m = 0.03;
  f.range_rms_m = 0.5;
  f.speed_mps = 1.234;
  f.course_rad = 2.0;
  for (int i = 0; i < 12; ++i) f.prns[i] = 100 + i;
  f.pdop = 1.2;
  f.vdop = 0.8;
  const std::string all = gga(f) + rmc(f) + gst(f) + gsa(f);
  const Result r = split(all, 3);
  EXPECT_EQ(r.counters.good, 4u);
  EXPECT_EQ(r.counters.bad(), 0u);
  for (const std::string& s : {gga(f), rmc(f), gst(f), gsa(f)}) EXPECT_LE(s.size(), 82u) << s;
}

TEST(Nmea, splitter_separates_run_together_sentences_and_counts_each_fault) {
  const std::string in =
      "$GPGSA,A,1,,,,,,,,,,,,,,,*1E$GPRMC,235949.00,V,0000.0000,N,00000.0000,E,,,161206,,,N*44\r\n"
      "$GPGGA,1*00\r\n"  // checksum mismatch
      "$GPGGA,1\r\n"     // no checksum
      "$GPGGA,1*4\r\n"   // one digit
      "$GPGGA,1*4G\r\n"  // not hex
      + std::string("$GPRMC,000346.03,A,4808\0\0   \r\n", 30) +
      ",,,*1E\r\n"  // garbage
      "# a gpsd log header $GPGGA,1*00\r\n"
      "$,*2C\r\n";  // empty address, good checksum
  const Result r = split(in, 1);
  ASSERT_EQ(r.bodies.size(), 2u);
  EXPECT_EQ(r.bodies[0], "GPGSA,A,1,,,,,,,,,,,,,,,");
  const SplitterCounters& c = r.counters;
  EXPECT_EQ(c.good, 2u);
  EXPECT_EQ(c.checksum_mismatch, 1u);
  EXPECT_EQ(c.no_checksum, 1u);
  EXPECT_EQ(c.bad_checksum_field, 2u);
  EXPECT_EQ(c.bad_bytes, 1u);
  EXPECT_EQ(c.garbage, 1u);
  EXPECT_EQ(c.bad_address, 1u);
  EXPECT_EQ(c.comment_lines, 1u);
  EXPECT_EQ(c.bad(), 7u);
}

TEST(Nmea, sentence_fields_split_into_talker_type_and_fields) {
  Splitter sp;
  std::vector<std::string> got;
  sp.feed("$GNGGA,1,2*" + std::string("XX") + "\r\n", [](const Sentence&) {});
  sp.feed(sentence("GNGGA,123519.00,4807.03800,N") + sentence("PSTI,030,1"),
          [&](const Sentence& s) {
            got.emplace_back(s.talker);
            got.emplace_back(s.type);
            std::string_view f[8];
            got.push_back(std::to_string(drivers::common::split(s.fields, ',', f, 8)));
            got.emplace_back(f[0]);
          });
  EXPECT_EQ(got, (std::vector<std::string>{"GN", "GGA", "3", "123519.00", "P", "STI", "2", "030"}));
}

struct LogCounts {
  const char* file;
  std::uint64_t good, bad;
};

TEST(Nmea, real_receiver_logs_have_the_expected_good_and_bad_sentences) {
  SKIP_WITHOUT_LOGS();
  for (const LogCounts& want :
       {LogCounts{"skytraq-fixB.log", 64, 0}, LogCounts{"ublox-zed-f9p-nmea.log", 1015, 0},
        LogCounts{"gp-320fw-2019-04-07-coldboot.log", 93, 46}, LogCounts{"triton400.log", 28, 1}}) {
    const std::string bytes = read_log(want.file);
    ASSERT_FALSE(bytes.empty()) << want.file;
    for (const std::size_t chunk : {std::size_t{1}, std::size_t{17}, bytes.size()}) {
      const Result r = split(bytes, chunk);
      EXPECT_EQ(r.counters.good, want.good) << want.file << " chunk " << chunk;
      EXPECT_EQ(r.counters.bad(), want.bad) << want.file << " chunk " << chunk;
    }
  }
}

TEST(Nmea, coldboot_log_faults_are_counted_by_reason) {
  SKIP_WITHOUT_LOGS();
  const Result r = split(read_log("gp-320fw-2019-04-07-coldboot.log"));
  const SplitterCounters& c = r.counters;
  EXPECT_EQ(c.checksum_mismatch, 32u);
  EXPECT_EQ(c.no_checksum, 7u);         // truncated, run into the next, $PLCS without one
  EXPECT_EQ(c.bad_checksum_field, 4u);  // '*' followed by more than two characters
  EXPECT_EQ(c.bad_bytes, 1u);           // the RMC full of NUL bytes
  EXPECT_EQ(c.garbage, 2u);             // line remains without a '$'
  EXPECT_EQ(c.too_long, 0u);
  EXPECT_EQ(c.comment_lines, 15u);
  // The RMC with status V after the reboot is a good sentence: the splitter judges framing only.
  EXPECT_NE(std::find(r.bodies.begin(), r.bodies.end(),
                      "GPRMC,235948.00,V,0000.0000,N,00000.0000,E,,,161206,,,N"),
            r.bodies.end());
}

}  // namespace
}  // namespace sbnav::sim::emulators::nmea::generator
