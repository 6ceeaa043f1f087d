// The estimator component's SoundSpeedProfile topic over DDS: `sbnav soundspeed publish` (the
// CTD stand-in) brings a profile, an estimator configured with `sound_speed_profile: ctd`
// corrects its ranges with it and one without does not; a bad profile is counted in Health.
#include <gtest/gtest.h>

#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/AttitudePubSubTypes.h>
#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <sbnav/msg/HealthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>
#include <sbnav/msg/SoundSpeedProfilePubSubTypes.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "support/inbox.hpp"
#include "support/process.hpp"
#include "estimator_component.hpp"
#include "sbnav/runtime/dds/component.hpp"
#include "sbnav/runtime/dds/dds.hpp"

namespace {
using namespace sbnav;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr std::int64_t kSNs = 1'000'000'000;
constexpr double kDepthM = 100.0, kTrueC = 1490.0, kModemC = 1500.0;

std::optional<std::uint64_t> counter(const msg::Health& h, const std::string& name) {
  for (const auto& c : h.counters())
    if (c.name().to_string() == name) return c.value();
  return std::nullopt;
}

struct ReleaseGuard {
  runtime::dds::Component* c;
  ~ReleaseGuard() {
    if (c) c->release();
  }
};

TEST(EstimatorSoundSpeed, a_published_cast_corrects_the_ranges_of_the_estimators_that_ask_for_it) {
  const int pid = static_cast<int>(::getpid());
  ASSERT_EQ(setenv("SBNAV_DOMAIN", std::to_string(pid % 200 + 10).c_str(), 1), 0);
  const std::string ns = "ssp" + std::to_string(pid);
  const fs::path dir = test::fresh_temp_dir("sbnav_ssp", "component");
  std::ofstream(dir / "est.yaml")
      << "vehicle: auv1\noutput_period_s: 5\nprior: {x_m: 0, y_m: 0, sigma_m: 2}\n"
         "estimators:\n"
         "  - {name: ekf, type: ekf, range_model: {fraction: 0.001}}\n"
         "  - name: ekf_ctd\n    type: ekf\n"
         "    range_model: {fraction: 0.001, sound_speed_assumed_mps: 1500, sound_speed_profile: ctd}\n";
  std::ofstream(dir / "cast.csv") << "depth_m,c_mps\n0,1490\n1000,1490\n";

  test::Inbox<msg::NavEstimate> navs;
  test::Inbox<msg::Health> healths;
  const std::string component = "estimator/" + ns + "/auv1";
  runtime::dds::Participant p("sound_speed_test_" + ns);
  runtime::dds::Reader<msg::NavEstimate, msg::NavEstimatePubSubType> nav(
      p, runtime::dds::topic_name(ns, "auv1", "nav"), [&](const msg::NavEstimate& m) { navs.push(m); });
  runtime::dds::Reader<msg::Health, msg::HealthPubSubType> health(p, "rt/sbnav/health", [&](const msg::Health& h) {
    if (h.component_name().to_string() == component) healths.push(h);
  });
  runtime::dds::Writer<msg::DvlVelocity, msg::DvlVelocityPubSubType> dvl(p, runtime::dds::topic_name(ns, "auv1", "dvl"));
  runtime::dds::Writer<msg::Attitude, msg::AttitudePubSubType> attitude(p, runtime::dds::topic_name(ns, "auv1", "attitude"));
  runtime::dds::Writer<msg::Depth, msg::DepthPubSubType> depth(p, runtime::dds::topic_name(ns, "auv1", "depth"));
  runtime::dds::Writer<msg::AcousticRange, msg::AcousticRangePubSubType> range(p, runtime::dds::topic_name(ns, "auv1", "range"));
  // The topic is latched: the estimator's reader asks for the history, so a writer must offer it.
  runtime::dds::Writer<msg::SoundSpeedProfile, msg::SoundSpeedProfilePubSubType> bad_ctd(
      p, runtime::dds::topic_name(ns, "auv1", "sound_speed"), runtime::dds::kLatchedWriterProfile);

  auto comp = estimator::make_estimator_component();
  ReleaseGuard guard{comp.get()};
  runtime::dds::Params params = runtime::dds::Params::from_text("estimators: \"" + (dir / "est.yaml").string() +
                                                "\"\nvehicle: auv1\nns: " + ns + "\nhealth_period_s: 0.05\n",
                                            "test");
  comp->configure(params);
  comp->activate();
  ASSERT_TRUE(dvl.wait_for_readers(1, 10s) && range.wait_for_readers(1, 10s) &&
              bad_ctd.wait_for_readers(1, 10s) && nav.wait_for_writers(1, 10s));

  // The CTD stand-in: an invalid file is refused before anything is sent, a good one is
  // acknowledged by the estimator.
  std::ofstream(dir / "bad.csv") << "depth_m,c_mps\n10,1490\n5,1490\n";
  const std::string cli = std::string(SBNAV_BINARY) + " soundspeed publish ";
  const auto refused = test::run_command(cli + (dir / "bad.csv").string() + " --auv auv1 --ns " + ns);
  EXPECT_EQ(refused.status, 2) << refused.output;
  EXPECT_NE(refused.output.find("bad.csv:3"), std::string::npos) << refused.output;
  const auto sent = test::run_command(cli + (dir / "cast.csv").string() + " --auv auv1 --ns " + ns +
                                      " --stamp-ns 0 --source test_ctd");
  ASSERT_EQ(sent.status, 0) << sent.output;
  // And a bad message on the topic itself: rejected and counted.
  msg::SoundSpeedProfile bad;
  bad.stamp_ns(0);
  bad.source("broken");
  bad.depth_m({0.0, 10.0});
  bad.c_mps({1490.0, 2500.0});
  bad_ctd.write(bad);
  ASSERT_TRUE(bad_ctd.wait_for_acknowledgments(10s));

  // 0 .. 10 s north at 1 m/s; one range at 7 s from a beacon 60 m east, converted with the
  // modem's 1500 m/s through water of 1490 m/s.
  const double bx = 0.0, by = 60.0, bz = 1.0;
  for (int k = 0; k <= 100; ++k) {
    const std::int64_t t = k * kSNs / 10;
    msg::DvlVelocity v;
    v.stamp_ns(t);
    v.vx_mps(1.0);
    v.valid(true);
    dvl.write(v);
    msg::Attitude a;
    a.stamp_ns(t);
    attitude.write(a);
    msg::Depth d;
    d.stamp_ns(t);
    d.depth_m(kDepthM);
    depth.write(d);
    if (t == 7 * kSNs) {
      const double x = 7.0;
      const double slant = std::sqrt((x - bx) * (x - bx) + by * by + (kDepthM - bz) * (kDepthM - bz));
      msg::AcousticRange r;
      r.stamp_ns(t);
      r.transmit_ns(t - static_cast<std::int64_t>(1e9 * slant / kTrueC));
      r.next_ping_ns(3600 * kSNs);
      r.beacon_x_m(bx);
      r.beacon_y_m(by);
      r.beacon_z_m(bz);
      r.sound_speed_mps(kModemC);
      r.range_m(slant * kModemC / kTrueC);
      range.write(r);
    }
  }
  auto find = [&](const std::vector<msg::NavEstimate>& v, const std::string& name) -> std::optional<msg::NavEstimate> {
    for (const auto& m : v)
      if (m.estimator().to_string() == name && m.stamp_ns() == 10 * kSNs) return m;
    return std::nullopt;
  };
  ASSERT_TRUE(navs.wait([&](const auto& v) { return find(v, "ekf") && find(v, "ekf_ctd"); }, 10s));
  const auto plain = find(navs.all(), "ekf"), corrected = find(navs.all(), "ekf_ctd");
  // The plain EKF sees the range 0.67 % long (0.8 m); the other the true slant range.
  EXPECT_GT(plain->last_range_innovation_m(), 0.5);
  EXPECT_LT(std::fabs(corrected->last_range_innovation_m()), 0.05);
  EXPECT_TRUE(healths.wait(
      [](const auto& v) {
        return !v.empty() && counter(v.back(), "sound_speed_profiles") == std::optional<std::uint64_t>(1) &&
               counter(v.back(), "sound_speed_rejected") == std::optional<std::uint64_t>(1);
      },
      10s));
  EXPECT_EQ(static_cast<int>(healths.all().back().state()), 2) << "degraded: a profile was rejected";
  comp->deactivate();
  EXPECT_EQ(comp->failure(), "");
  comp->release();
  fs::remove_all(dir);
}

// The topic is latched: a cast published before the estimator started (the CTD went down
// the water column before the vehicle's processes came up, or the estimator was restarted)
// still reaches it, from `sbnav soundspeed publish --hold`, which has no reader at its write.
TEST(EstimatorSoundSpeed, a_cast_published_before_the_estimator_started_still_reaches_it) {
  const int pid = static_cast<int>(::getpid());
  ASSERT_EQ(setenv("SBNAV_DOMAIN", std::to_string(pid % 200 + 10).c_str(), 1), 0);
  const std::string ns = "ssl" + std::to_string(pid);
  const fs::path dir = test::fresh_temp_dir("sbnav_ssp", "latched");
  std::ofstream(dir / "est.yaml")
      << "vehicle: auv1\noutput_period_s: 5\nprior: {x_m: 0, y_m: 0, sigma_m: 2}\n"
         "estimators:\n"
         "  - name: ekf_ctd\n    type: ekf\n"
         "    range_model: {fraction: 0.001, sound_speed_assumed_mps: 1500, sound_speed_profile: ctd}\n";
  std::ofstream(dir / "cast.csv") << "depth_m,c_mps\n0,1490\n1000,1490\n";
  // In the background: published with no reader, then held for up to 60 s (stopped below).
  const std::string pidfile = (dir / "ctd.pid").string();
  const auto started = test::run_command("( " + std::string(SBNAV_BINARY) + " soundspeed publish " +
                                         (dir / "cast.csv").string() + " --auv auv1 --ns " + ns +
                                         " --readers 0 --hold 60 --stamp-ns 0 > " + (dir / "ctd.log").string() +
                                         " 2>&1 & echo $! > " + pidfile + " )");
  ASSERT_EQ(started.status, 0) << started.output;
  // It has written once its log says so.
  for (int i = 0; i < 200 && test::slurp(dir / "ctd.log").find("published") == std::string::npos; ++i)
    std::this_thread::sleep_for(50ms);
  ASSERT_NE(test::slurp(dir / "ctd.log").find("published 2 points"), std::string::npos) << test::slurp(dir / "ctd.log");

  test::Inbox<msg::Health> healths;
  const std::string component = "estimator/" + ns + "/auv1";
  runtime::dds::Participant p("sound_speed_latched_" + ns);
  runtime::dds::Reader<msg::Health, msg::HealthPubSubType> health(p, "rt/sbnav/health", [&](const msg::Health& h) {
    if (h.component_name().to_string() == component) healths.push(h);
  });
  auto comp = estimator::make_estimator_component();
  ReleaseGuard guard{comp.get()};
  runtime::dds::Params params = runtime::dds::Params::from_text("estimators: \"" + (dir / "est.yaml").string() +
                                                                    "\"\nvehicle: auv1\nns: " + ns + "\nhealth_period_s: 0.05\n",
                                                                "test");
  comp->configure(params);
  comp->activate();
  EXPECT_TRUE(healths.wait(
      [](const auto& v) { return !v.empty() && counter(v.back(), "sound_speed_profiles") == std::optional<std::uint64_t>(1); },
      15s));
  comp->deactivate();
  comp->release();
  guard.c = nullptr;
  const auto stopped = test::run_command("kill -INT $(cat " + pidfile + ") && tail --pid=$(cat " + pidfile +
                                         ") -f /dev/null");
  EXPECT_EQ(stopped.status, 0) << stopped.output;
  fs::remove_all(dir);
}

}  // namespace
