// The gnss driver against real gpsd: gpsfake replaying real receiver logs, a gpsd restart, and
// the NMEA emulator read by a private gpsd. Skipped when gpsd or gpsfake is not installed.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <thread>

#include "gpsd_component.hpp"
#include "gpsd_harness.hpp"
#include "sbnav/sim/emulators/nmea/emulator.hpp"
#include "sbnav/runtime/dds/component.hpp"

namespace {

using namespace sbnav;
using namespace sbnav::gnsstest;
using namespace std::chrono_literals;

const std::string kLogs = std::string(SBNAV_SHARED_DATA) + "/nmea/";

std::string vehicle() { return "gnss_test_" + std::to_string(::getpid()); }

class Driver {
 public:
  explicit Driver(const std::string& yaml) : c_(drivers::gpsd::make_component()) {
    auto p = runtime::dds::Params::from_text(yaml, "test params");
    c_->configure(p);
    c_->activate();
  }
  ~Driver() { stop(); }
  void stop() {
    if (c_->state() == runtime::dds::State::kActive) c_->deactivate();
    c_->release();
  }
  runtime::dds::Component& component() { return *c_; }

 private:
  std::unique_ptr<runtime::dds::Component> c_;
};

std::string driver_yaml(std::uint16_t port, const std::string& extra) {
  return "host: 127.0.0.1\nport: " + std::to_string(port) + "\nvehicle: " + vehicle() +
         "\nreconnect_min_s: 0.1\nreconnect_max_s: 0.4\nhealth_period_s: 0.2\nfix_readers: 1\n" +
         extra;
}

class GpsdTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_program("gpsd") || !have_program("gpsfake"))
      GTEST_SKIP() << "gpsd/gpsfake not installed (Debian: gpsd gpsd-clients)";
    if (!std::filesystem::exists(kLogs)) GTEST_SKIP() << "no " << kLogs;
    use_private_domain();
    shm_before_ = shm_segments();
  }

  void TearDown() override {
    procs_.clear();  // stops every gpsd/gpsfake we started (process groups)
    // gpsd ran in private IPC namespaces: no shared memory of ours may be left. Without
    // unshare, remove exactly the detached segments that appeared during the test.
    for (const auto& [id, seg] : shm_segments()) {
      if (shm_before_.count(id) || seg.nattch != 0) continue;
      const bool gpsd_key = (seg.key >= 0x4e545030 && seg.key <= 0x4e545037) ||
                            (seg.key >> 16) == 0x4770 || seg.key == 0x47505344;
      if (!gpsd_key) continue;
      if (Process::private_ipc_available())
        ADD_FAILURE() << "shared memory left behind: key " << std::hex << seg.key;
      std::system(("ipcrm -m " + std::to_string(id)).c_str());
    }
  }

  Process& start_gpsfake(std::uint16_t port, const std::string& log, const std::string& cycle,
                         bool once) {
    std::vector<std::string> argv = {"gpsfake"};
    if (once) argv.push_back("-1");
    for (const char* a : {"-t", "-q", "-c"}) argv.push_back(a);
    argv.push_back(cycle);
    argv.push_back("-P");
    argv.push_back(std::to_string(port));
    argv.push_back(kLogs + log);
    // TMPDIR: gpsfake's control socket goes into our temporary folder, even after a kill -9.
    procs_.push_back(std::make_unique<Process>(
        argv, dir_.path() + "/gpsfake" + std::to_string(procs_.size()) + ".log",
        std::map<std::string, std::string>{{"TMPDIR", dir_.path()}}));
    return *procs_.back();
  }

  // Every fix is a position of the log's good GGA sentences (to 1e-8 deg: gpsd prints 9
  // decimals), in the log's order; returns the GGA indices matched.
  static std::set<std::size_t> check_fixes_follow_log(const std::vector<msg::GnssFix>& fixes,
                                                      const LogScan& scan) {
    std::size_t at = 0;
    std::set<std::size_t> matched;
    for (std::size_t i = 0; i < fixes.size(); ++i) {
      const auto& f = fixes[i];
      EXPECT_GE(f.fix_type(), 2) << i;
      EXPECT_TRUE(std::isfinite(f.lat_deg()) && std::isfinite(f.lon_deg())) << i;
      EXPECT_TRUE(std::isfinite(f.x_m()) && std::isfinite(f.y_m())) << i;
      EXPECT_GT(f.stamp_ns(), 0) << i;
      std::size_t j = at;
      while (j < scan.gga.size() && !(std::fabs(scan.gga[j].lat_deg - f.lat_deg()) <= 1e-8 &&
                                      std::fabs(scan.gga[j].lon_deg - f.lon_deg()) <= 1e-8))
        ++j;
      if (j == scan.gga.size()) {
        ADD_FAILURE() << "fix " << i << " (" << f.lat_deg() << ", " << f.lon_deg()
                      << ") is no GGA position of the log at or after GGA " << at;
        continue;
      }
      at = j;
      matched.insert(j);
    }
    return matched;
  }

  // gpsd spends the first sentences learning the receiver's cycle and date (no TPV for them);
  // from the first reported GGA on, every GGA of the log reaches the topic.
  // A TPV that gpsd sends without a time (before it has the date) is counted as rejected by
  // the driver, never published with a made-up stamp.
  static void check_every_gga_after_the_first_fix(const std::set<std::size_t>& matched,
                                                  const LogScan& scan, std::size_t max_skipped,
                                                  std::uint64_t rejected_no_time) {
    ASSERT_FALSE(matched.empty());
    const std::size_t first = *matched.begin();
    EXPECT_LE(first, max_skipped) << "GGA sentences before gpsd's first TPV";
    // gpsd reports an epoch when the next one begins: the log's last may never be reported.
    std::uint64_t missing = 0;
    for (std::size_t j = first; j + 1 < scan.gga.size(); ++j) missing += matched.count(j) == 0;
    EXPECT_LE(missing, rejected_no_time)
        << "GGA sentences after the first fix neither published nor counted";
  }

  struct Replay {
    std::vector<msg::GnssFix> fixes;
    std::map<std::string, std::uint64_t> counters;
    LogScan scan;
  };

  Replay replay(const std::string& log, const std::string& cycle) {
    Replay r;
    r.scan = scan_log(kLogs + log);
    const std::uint16_t port = free_port();
    Collector col(runtime::dds::topic_name("", vehicle(), "gnss"), "gnss/" + vehicle());
    Process& fake = start_gpsfake(port, log, cycle, true);
    {
      Driver d(driver_yaml(port, "datum_from_first_fix: true\n"));
      // gpsfake -1 lingers for its 60 s timeout while a client is connected: the replay is
      // over when gpsd's reports stop.
      EXPECT_TRUE(col.wait_for([&] { return col.last_counter("tpv_reports") > 0; }, 60s));
      std::uint64_t last = 0;
      auto quiet_since = std::chrono::steady_clock::now();
      while (fake.running() && std::chrono::steady_clock::now() - quiet_since < 2500ms) {
        std::this_thread::sleep_for(100ms);
        const std::uint64_t now = col.last_counter("tpv_reports") + col.last_counter("sky_reports");
        if (now != last) quiet_since = std::chrono::steady_clock::now();
        last = now;
      }
      d.stop();
    }
    fake.stop();
    r.fixes = col.fixes();
    for (const char* k : {"fixes", "no_fix", "rejected", "rejected_no_time", "rejected_non_finite",
                          "rejected_range", "tpv_reports", "gpsd_errors", "connects"})
      r.counters[k] = col.last_counter(k);
    EXPECT_EQ(r.counters["fixes"], r.fixes.size()) << "Health counts every fix the reader got";
    std::cout << log << ": " << r.fixes.size() << " fixes, " << r.scan.gga.size()
              << " GGA with a fix in the log; driver: " << r.counters["tpv_reports"] << " TPV, "
              << r.counters["no_fix"] << " without fix, " << r.counters["rejected"]
              << " rejected (no time " << r.counters["rejected_no_time"] << ", non-finite "
              << r.counters["rejected_non_finite"] << ", range " << r.counters["rejected_range"]
              << "); splitter: " << r.scan.counters.good << " good, " << r.scan.counters.bad()
              << " bad sentences\n";
    return r;
  }

  TempDir dir_;
  std::vector<std::unique_ptr<Process>> procs_;
  std::map<std::int64_t, ShmSegment> shm_before_;
};

TEST_F(GpsdTest, skytraq_log_fixes_match_its_gga_positions) {
  const Replay r = replay("skytraq-fixB.log", "0.05");
  ASSERT_GT(r.fixes.size(), 0u);
  check_every_gga_after_the_first_fix(check_fixes_follow_log(r.fixes, r.scan), r.scan, 2,
                                      r.counters.at("rejected_no_time"));
  EXPECT_DOUBLE_EQ(r.fixes.front().x_m(), 0.0);  // datum_from_first_fix
  EXPECT_DOUBLE_EQ(r.fixes.front().y_m(), 0.0);
}

TEST_F(GpsdTest, ublox_f9p_log_fixes_match_its_gga_positions) {
  const Replay r = replay("ublox-zed-f9p-nmea.log", "0.03");
  ASSERT_GT(r.fixes.size(), 0u);
  check_every_gga_after_the_first_fix(check_fixes_follow_log(r.fixes, r.scan), r.scan, 2,
                                      r.counters.at("rejected_no_time"));
}

TEST_F(GpsdTest, triton_log_fixes_match_its_gga_positions) {
  const Replay r = replay("triton400.log", "0.05");
  ASSERT_GT(r.fixes.size(), 0u);
  check_every_gga_after_the_first_fix(check_fixes_follow_log(r.fixes, r.scan), r.scan, 2,
                                      r.counters.at("rejected_no_time"));
}

TEST_F(GpsdTest, coldboot_log_gives_only_valid_fixes_and_counts_rejected_sentences) {
  const Replay r = replay("gp-320fw-2019-04-07-coldboot.log", "0.05");
  // What gpsd drops (bad checksums, truncated, NUL bytes) never reaches libgps: the splitter's
  // count over the same bytes is the number of sentences rejected on the way.
  EXPECT_EQ(r.scan.counters.bad(), 46u);
  ::testing::Test::RecordProperty("rejected_sentences", static_cast<int>(r.scan.counters.bad()));
  ::testing::Test::RecordProperty("driver_rejected", static_cast<int>(r.counters.at("rejected")));
  ::testing::Test::RecordProperty("driver_no_fix", static_cast<int>(r.counters.at("no_fix")));
  check_fixes_follow_log(r.fixes, r.scan);  // every fix valid and from a good GGA
  EXPECT_GT(r.counters.at("no_fix"), 0u) << "a cold boot reports mode 1 before its first fix";
}

TEST_F(GpsdTest, driver_reconnects_after_gpsd_restart_and_publishes_again) {
  const std::uint16_t port = free_port();
  Collector col(runtime::dds::topic_name("", vehicle(), "gnss"), "gnss/" + vehicle());
  auto* fake = &start_gpsfake(port, "skytraq-fixB.log", "0.05", false);
  Driver d(
      driver_yaml(port, "datum_lat_deg: 44.0686\ndatum_lon_deg: -121.3145\ndatum_alt_m: 1190\n"));
  ASSERT_TRUE(col.wait_for([&] { return col.fix_count() >= 5; }, 30s)) << col.fix_count();
  fake->signal_group(SIGKILL);  // gpsd and gpsfake gone at once
  ASSERT_GE(fake->wait(5s), 0);
  ASSERT_TRUE(col.wait_for(
      [&] { return col.last_state() == 2 && col.last_counter("disconnects") >= 1; }, 10s))
      << "Health degraded while gpsd is away";
  std::this_thread::sleep_for(1s);  // a few refused connections, with back-off
  const std::size_t before = col.fix_count();
  const std::uint64_t failures = col.last_counter("connect_failures");
  EXPECT_GE(failures, 1u);
  EXPECT_LE(failures, 20u) << "back-off, not a busy loop";
  fake = &start_gpsfake(port, "skytraq-fixB.log", "0.05", false);
  ASSERT_TRUE(col.wait_for([&] { return col.fix_count() >= before + 5; }, 30s)) << col.fix_count();
  ASSERT_TRUE(col.wait_for(
      [&] { return col.last_counter("reconnects") >= 1 && col.last_state() == 1; }, 5s));
  d.stop();
  EXPECT_EQ(d.component().failure(), "");
}

TEST_F(GpsdTest, emulator_through_real_gpsd_gives_the_emulated_position) {
  sim::emulators::nmea::EmulatorConfig ec;
  ec.period_s = 0.2;
  ec.generator.minute_decimals = 8;
  ec.sigma_h_m = 0.7;
  sim::emulators::nmea::NmeaEmulator emu(ec);
  emu.start();
  const double lat0 = 43.0956, lon0 = 131.8735;  // the datum; the emulator 0.001 deg NE of it
  const double lat = lat0 + 0.001, lon = lon0 + 0.001, alt = 12.5;
  const std::int64_t t0_ns = 1'717'243'200'000'000'000;  // 2024-06-01T12:00:00Z
  emu.set_position(lat, lon, alt, t0_ns);

  const std::uint16_t port = free_port();
  Collector col(runtime::dds::topic_name("", vehicle(), "gnss"), "gnss/" + vehicle());
  procs_.push_back(std::make_unique<Process>(
      std::vector<std::string>{"gpsd", "-N", "-n", "-b", "-S", std::to_string(port), "-F",
                               dir_.path() + "/gpsd.sock",
                               "tcp://127.0.0.1:" + std::to_string(emu.port())},
      dir_.path() + "/gpsd.log",
      std::map<std::string, std::string>{
          {"GPSD_SHM_KEY", "0x4770" + std::to_string(port % 10000)}}));
  Driver d(driver_yaml(port, "datum_lat_deg: " + std::to_string(lat0) + "\ndatum_lon_deg: " +
                                 std::to_string(lon0) + "\ndatum_alt_m: 0\n"));
  ASSERT_TRUE(col.wait_for([&] { return col.fix_count() >= 3; }, 30s))
      << "no fix through gpsd; its log: " << dir_.path() << "/gpsd.log";
  const msg::GnssFix f = col.fixes().back();
  EXPECT_NEAR(f.lat_deg(), lat, 1e-8);
  EXPECT_NEAR(f.lon_deg(), lon, 1e-8);
  EXPECT_NEAR(f.alt_m(), alt, 0.01);
  EXPECT_EQ(f.stamp_ns(), t0_ns);
  EXPECT_EQ(f.fix_type(), 3);
  EXPECT_NEAR(f.sigma_h_m(), 0.7, 1e-9) << "the GST sigma";
  // gpsd reports DOPs only in SKY, which it sends only with GSV (satellites in view); the
  // emulator sends none, so the driver has no HDOP and says so.
  EXPECT_TRUE(std::isnan(f.hdop())) << f.hdop();
  // Independent of GeographicLib: meridian and prime-vertical radii of WGS84 at the datum.
  const double a = 6378137.0, e2 = 6.69437999014e-3, phi = lat0 * M_PI / 180.0;
  const double w = 1.0 - e2 * std::sin(phi) * std::sin(phi);
  const double north = a * (1.0 - e2) / std::pow(w, 1.5) * 0.001 * M_PI / 180.0;
  const double east = a / std::sqrt(w) * std::cos(phi) * 0.001 * M_PI / 180.0;
  EXPECT_NEAR(f.x_m(), north, 0.05);
  EXPECT_NEAR(f.y_m(), east, 0.05);

  // The path is live: a new position comes through.
  emu.set_position(lat0, lon0, 0.0, t0_ns + 1'000'000'000);
  ASSERT_TRUE(col.wait_for(
      [&] {
        const auto v = col.fixes();
        return std::fabs(v.back().lat_deg() - lat0) < 1e-8 &&
               std::fabs(v.back().lon_deg() - lon0) < 1e-8;
      },
      10s));
  EXPECT_NEAR(col.fixes().back().x_m(), 0.0, 1e-3);
  EXPECT_NEAR(col.fixes().back().y_m(), 0.0, 1e-3);
  d.stop();
  procs_.back()->stop();
  emu.stop();
  EXPECT_GE(emu.counters().clients_accepted, 1u);
}

}  // namespace
