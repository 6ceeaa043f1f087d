// The estimator component over DDS: configured from YAML like `sbnav component estimator`,
// driven by this test's own participant on a private domain and topic namespace.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/AttitudePubSubTypes.h>
#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <sbnav/msg/HealthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "estimator_component.hpp"
#include "sbnav/runtime/dds/component.hpp"
#include "sbnav/runtime/dds/dds.hpp"

#include "support/inbox.hpp"

namespace {
using namespace sbnav;
using namespace std::chrono_literals;

constexpr std::int64_t kMsNs = 1'000'000;
constexpr std::int64_t kSNs = 1'000'000'000;
constexpr std::int64_t kDrPeriodNs = 100 * kMsNs;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDepthM = 3.0;
constexpr double kSoundSpeedMps = 1490.0;

using test::Inbox;

std::optional<std::uint64_t> counter(const msg::Health& h, const std::string& name) {
  for (const auto& c : h.counters())
    if (c.name().to_string() == name) return c.value();
  return std::nullopt;
}

/// The vehicle's side: DR sensors and the modem publish, nav and health are read back.
struct Driver {
  Driver(const std::string& ns, const std::string& component)
      : p("estimator_test_driver_" + ns),
        nav(p, runtime::dds::topic_name(ns, "auv1", "nav"),
            [this](const msg::NavEstimate& m) { navs.push(m); }),
        health(p, "rt/sbnav/health",
               [this, component](const msg::Health& h) {
                 // Only this test's estimator: the health topic is not namespaced.
                 if (h.component_name().to_string() == component) healths.push(h);
               }),
        dvl(p, runtime::dds::topic_name(ns, "auv1", "dvl")),
        attitude(p, runtime::dds::topic_name(ns, "auv1", "attitude")),
        depth(p, runtime::dds::topic_name(ns, "auv1", "depth")),
        range(p, runtime::dds::topic_name(ns, "auv1", "range")) {}

  /// Waits until the component's readers and writers are matched.
  bool connect() {
    return dvl.wait_for_readers(1, 10s) && attitude.wait_for_readers(1, 10s) &&
           depth.wait_for_readers(1, 10s) && range.wait_for_readers(1, 10s) &&
           nav.wait_for_writers(1, 10s) && health.wait_for_writers(1, 10s);
  }

  void velocity(std::int64_t t, double speed_mps) {
    msg::DvlVelocity v;
    v.stamp_ns(t);
    v.vx_mps(speed_mps);
    v.valid(true);
    v.bottom_range_m(10.0);
    dvl.write(v);
  }
  void heading(std::int64_t t, double heading_rad) {
    msg::Attitude a;
    a.stamp_ns(t);
    a.heading_rad(heading_rad);
    attitude.write(a);
  }
  void depth_of(std::int64_t t, double depth_m) {
    msg::Depth d;
    d.stamp_ns(t);
    d.depth_m(depth_m);
    depth.write(d);
  }
  /// A valid DR sample: 1 m/s due north at 3 m, so the vehicle is at (t, 0) m.
  void dr(std::int64_t t) {
    velocity(t, 1.0);
    heading(t, 0.0);
    depth_of(t, kDepthM);
  }
  void ranging(std::uint8_t status, std::int64_t stamp, std::int64_t transmit,
               std::int64_t next_ping, double bx, double by, double bz, double range_m) {
    msg::AcousticRange r;
    r.stamp_ns(stamp);
    r.transmit_ns(transmit);
    r.next_ping_ns(next_ping);
    r.beacon_id(0);
    r.status(status);
    r.beacon_x_m(bx);
    r.beacon_y_m(by);
    r.beacon_z_m(bz);
    r.beacon_sigma_m(0.02);
    r.travel_time_s(std::isfinite(range_m) ? range_m / kSoundSpeedMps : kNan);
    r.two_way(false);
    r.sound_speed_mps(kSoundSpeedMps);
    r.range_m(range_m);
    range.write(r);
  }

  // Declared before the entities: constructed before and destroyed after them.
  Inbox<msg::NavEstimate> navs;
  Inbox<msg::Health> healths;
  runtime::dds::Participant p;
  runtime::dds::Reader<msg::NavEstimate, msg::NavEstimatePubSubType> nav;
  runtime::dds::Reader<msg::Health, msg::HealthPubSubType> health;
  runtime::dds::Writer<msg::DvlVelocity, msg::DvlVelocityPubSubType> dvl;
  runtime::dds::Writer<msg::Attitude, msg::AttitudePubSubType> attitude;
  runtime::dds::Writer<msg::Depth, msg::DepthPubSubType> depth;
  runtime::dds::Writer<msg::AcousticRange, msg::AcousticRangePubSubType> range;
};

/// Releases the component however the test ends (its threads must not outlive the test).
struct ReleaseGuard {
  runtime::dds::Component* c;
  ~ReleaseGuard() {
    if (c) c->release();
  }
};

bool has_estimates(const std::vector<msg::NavEstimate>& v, const std::set<std::string>& names,
                   const std::vector<std::int64_t>& stamps) {
  for (const auto& n : names)
    for (const auto t : stamps) {
      bool found = false;
      for (const auto& m : v) found = found || (m.estimator().to_string() == n && m.stamp_ns() == t);
      if (!found) return false;
    }
  return true;
}

std::optional<msg::NavEstimate> find_estimate(const std::vector<msg::NavEstimate>& v,
                                              const std::string& name, std::int64_t t) {
  for (const auto& m : v)
    if (m.estimator().to_string() == name && m.stamp_ns() == t) return m;
  return std::nullopt;
}

// The estimators file of auv1 in the EKF world of novik_bay_2014 (DR and EKF), as
// `sbnav estimators missions/novik_bay_2014.yaml --vehicle auv1 --world ekf` writes it.
const std::string kEstimators = SBNAV_SOURCE_DIR "/tests/data/estimators/novik_bay_2014_auv1_ekf.yaml";

class EstimatorComponent : public ::testing::Test {
 protected:
  void SetUp() override {
    // A private domain and namespace: parallel ctest processes cannot see each other.
    const int pid = static_cast<int>(::getpid());
    ASSERT_EQ(setenv("SBNAV_DOMAIN", std::to_string(pid % 200 + 10).c_str(), 1), 0);
    // One namespace per test too: the health topic is shared, the component names differ.
    static int test_index = 0;
    ns_ = "t" + std::to_string(pid) + "n" + std::to_string(test_index++);
    component_name_ = "estimator/" + ns_ + "/auv1";
  }

  runtime::dds::Params params() const {
    return runtime::dds::Params::from_text(std::string("estimators: \"") + kEstimators + "\"\n"
                                     "vehicle: auv1\n"
                                     "ns: " + ns_ + "\n"
                                     "health_period_s: 0.05\n",
                                 "test_estimator_component");
  }

  std::string ns_;
  std::string component_name_;
};

// DR garbage and range garbage are dropped at the input and counted in Health, while the
// valid stream goes on producing estimates.
TEST_F(EstimatorComponent, garbage_inputs_are_rejected_and_counted_and_estimates_continue) {
  Driver d(ns_, component_name_);
  auto comp = estimator::make_estimator_component();
  ReleaseGuard guard{comp.get()};
  runtime::dds::Params p = params();
  comp->configure(p);
  ASSERT_EQ(comp->state(), runtime::dds::State::kInactive);
  comp->activate();
  ASSERT_EQ(comp->state(), runtime::dds::State::kActive);
  ASSERT_TRUE(d.connect());

  const int samples = 200;  // 0 .. 20 s: estimates at 0, 5, 10, 15 and 20 s
  const std::int64_t far_ns = 3600 * kSNs;
  std::uint64_t rejected = 0;  // garbage that FusionEstimator counts in inputs_rejected
  for (int k = 0; k <= samples; ++k) {
    const std::int64_t t = k * kDrPeriodNs;
    // Garbage goes before the valid sample of the same stamp on the same stream.
    if (k == 10) {
      d.velocity(t, kNan);
      ++rejected;
    }
    if (k == 20) {
      d.heading(t, kInf);
      ++rejected;
    }
    if (k == 30) {
      d.depth_of(t, -1e6);
      ++rejected;
    }
    d.dr(t);
    if (k == 40) {
      const std::int64_t tx = t - 40 * kMsNs;
      d.ranging(0, t, tx, 0, 0.0, 60.0, 1.5, kNan);                // NaN range
      d.ranging(0, t, tx, 0, 0.0, 60.0, 1.5, -12.0);               // negative range
      d.ranging(0, t, tx, 0, kNan, 60.0, 1.5, 60.4);               // NaN beacon position
      d.ranging(0, t, t + 500 * kMsNs, 0, 0.0, 60.0, 1.5, 60.4);  // received before it was sent
      rejected += 4;
      d.ranging(1, t, tx, 0, 0.0, 60.0, 1.5, kNan);  // a failed cycle: counted, but not garbage
    }
    // The schedule, after all the garbage on the range stream: estimates after 0 s can only be
    // released once every range message before it has been processed.
    if (k == 50) d.ranging(2, t, t, far_ns, 0.0, 0.0, 0.0, 0.0);
  }
  ASSERT_EQ(rejected, 7u);

  const std::vector<std::int64_t> stamps = {0, 5 * kSNs, 10 * kSNs, 15 * kSNs, 20 * kSNs};
  ASSERT_TRUE(d.navs.wait([&](const auto& v) { return has_estimates(v, {"dr", "ekf"}, stamps); },
                          10s))
      << d.navs.all().size() << " estimates received";
  EXPECT_EQ(comp->failure(), "");

  // Health reaches the final counts; wait for it, then check it never overshot.
  const auto counted = [&](const std::vector<msg::Health>& v) {
    if (v.empty()) return false;
    const auto n = counter(v.back(), "inputs_rejected");
    return n && *n == rejected && v.back().state() == 2;
  };
  EXPECT_TRUE(d.healths.wait(counted, 10s));

  comp->deactivate();  // publishes a last Health with the final counters
  EXPECT_EQ(comp->state(), runtime::dds::State::kInactive);
  EXPECT_EQ(comp->failure(), "");
  const auto final_ok = [&](const std::vector<msg::Health>& v) {
    if (v.empty()) return false;
    const auto& h = v.back();
    return counter(h, "inputs_rejected") == std::optional<std::uint64_t>(rejected) &&
           counter(h, "ranges_failed") == std::optional<std::uint64_t>(1);
  };
  EXPECT_TRUE(d.healths.wait(final_ok, 10s));
  comp->release();
  EXPECT_EQ(comp->state(), runtime::dds::State::kReleased);

  const auto healths = d.healths.all();
  ASSERT_FALSE(healths.empty());
  for (const auto& h : healths) {
    const auto n = counter(h, "inputs_rejected");
    ASSERT_TRUE(n) << "no inputs_rejected counter";
    EXPECT_LE(*n, rejected);
  }
  const msg::Health& last = healths.back();
  EXPECT_EQ(static_cast<int>(last.state()), 2);  // degraded
  EXPECT_EQ(last.last_error().to_string().empty(), false);
  EXPECT_EQ(counter(last, "inputs_rejected"), std::optional<std::uint64_t>(rejected));
  EXPECT_EQ(counter(last, "ranges_failed"), std::optional<std::uint64_t>(1));
  EXPECT_EQ(counter(last, "dr_incomplete"), std::optional<std::uint64_t>(0));
  EXPECT_EQ(counter(last, "dr_rejected"), std::optional<std::uint64_t>(0));
  EXPECT_EQ(counter(last, "ranges_in"), std::optional<std::uint64_t>(0));  // none reached the bank
  EXPECT_EQ(counter(last, "ranges_invalid"), std::optional<std::uint64_t>(0));

  // One estimate per estimator and instant, all finite, on the garbage-free track.
  const auto navs = d.navs.all();
  EXPECT_EQ(navs.size(), 2 * stamps.size());
  for (const auto& m : navs) {
    const std::string e = m.estimator().to_string();
    EXPECT_TRUE(e == "dr" || e == "ekf") << e;
    EXPECT_TRUE(std::isfinite(m.x_m()) && std::isfinite(m.y_m())) << e << " at " << m.stamp_ns();
    EXPECT_TRUE(std::isfinite(m.cov_xx_m2()) && std::isfinite(m.cov_yy_m2()));
    EXPECT_EQ(m.ranges_accepted(), 0u);
    const double truth_x = 1e-9 * static_cast<double>(m.stamp_ns());
    EXPECT_NEAR(m.x_m(), truth_x, 1.0) << e << " at " << m.stamp_ns();
    EXPECT_NEAR(m.y_m(), 0.0, 1.0) << e << " at " << m.stamp_ns();
  }
}

// One range consistent with the truth is accepted by the EKF.
TEST_F(EstimatorComponent, a_valid_range_is_applied_by_the_ekf) {
  Driver d(ns_, component_name_);
  auto comp = estimator::make_estimator_component();
  ReleaseGuard guard{comp.get()};
  runtime::dds::Params p = params();
  comp->configure(p);
  comp->activate();
  ASSERT_TRUE(d.connect());

  const std::int64_t range_stamp = 7 * kSNs;
  const double bx = 0.0, by = 60.0, bz = 1.5;
  for (int k = 0; k <= 100; ++k) {  // 0 .. 10 s
    const std::int64_t t = k * kDrPeriodNs;
    d.dr(t);
    if (t == range_stamp) {
      const double ax = 1e-9 * static_cast<double>(t), ay = 0.0;  // the truth at the AUV
      const double r = std::sqrt((ax - bx) * (ax - bx) + (ay - by) * (ay - by) +
                                 (kDepthM - bz) * (kDepthM - bz));
      const auto travel = static_cast<std::int64_t>(1e9 * r / kSoundSpeedMps);
      d.ranging(0, t, t - travel, 3600 * kSNs, bx, by, bz, r);
    }
  }

  ASSERT_TRUE(d.navs.wait(
      [&](const auto& v) { return has_estimates(v, {"dr", "ekf"}, {10 * kSNs}); }, 10s))
      << d.navs.all().size() << " estimates received";
  const auto navs = d.navs.all();
  const auto ekf = find_estimate(navs, "ekf", 10 * kSNs);
  const auto dr = find_estimate(navs, "dr", 10 * kSNs);
  ASSERT_TRUE(ekf && dr);
  EXPECT_EQ(ekf->ranges_accepted(), 1u);
  EXPECT_EQ(ekf->ranges_rejected(), 0u);
  EXPECT_EQ(dr->ranges_accepted(), 0u);
  // The fate of the last range, as of the estimate's instant.
  EXPECT_EQ(ekf->last_range_stamp_ns(), range_stamp);
  EXPECT_TRUE(ekf->last_range_accepted());
  EXPECT_EQ(ekf->last_range_reason().to_string(), "");
  EXPECT_LT(std::fabs(ekf->last_range_innovation_m()), 5.0);
  EXPECT_GE(ekf->last_range_nis(), 0.0);
  EXPECT_EQ(dr->last_range_stamp_ns(), 0);
  EXPECT_FALSE(dr->last_range_accepted());
  EXPECT_TRUE(std::isnan(dr->last_range_innovation_m()));
  EXPECT_TRUE(std::isnan(dr->last_range_nis()));
  // The range is across track (the beacon is east): it shrinks the EKF's east variance.
  EXPECT_LT(ekf->cov_yy_m2(), dr->cov_yy_m2());
  EXPECT_NEAR(ekf->x_m(), 10.0, 1.0);
  EXPECT_NEAR(ekf->y_m(), 0.0, 0.5);

  const auto accepted = [&](const std::vector<msg::Health>& v) {
    return !v.empty() && counter(v.back(), "ekf.accepted") == std::optional<std::uint64_t>(1) &&
           counter(v.back(), "ranges_in") == std::optional<std::uint64_t>(1);
  };
  EXPECT_TRUE(d.healths.wait(accepted, 10s));
  EXPECT_EQ(static_cast<int>(d.healths.all().back().state()), 1);  // normal: nothing rejected
  EXPECT_EQ(comp->failure(), "");
  comp->deactivate();
  EXPECT_EQ(comp->failure(), "");
  comp->release();
  EXPECT_EQ(comp->state(), runtime::dds::State::kReleased);
}

// Configuration errors are ParamErrors naming what is wrong, before any DDS entity exists.
TEST_F(EstimatorComponent, another_vehicles_file_or_a_bad_one_fails_configure) {
  auto expect_error = [](const std::string& params, const std::string& what) {
    auto comp = estimator::make_estimator_component();
    runtime::dds::Params p = runtime::dds::Params::from_text(params, "bad");
    try {
      comp->configure(p);
      ADD_FAILURE() << "configure accepted " << params;
    } catch (const runtime::dds::ParamError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
    EXPECT_EQ(comp->state(), runtime::dds::State::kUnconfigured);
    comp->release();
  };
  expect_error(std::string("estimators: \"") + kEstimators + "\"\nvehicle: auv9\n", "not of 'auv9'");
  const std::string bad = ::testing::TempDir() + "/estimators_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(bad) << "output_period_s: 5\nprior: {x_m: 0, y_m: 0}\nestimators:\n  - {name: k, type: kalman}\n";
  expect_error("estimators: \"" + bad + "\"\nvehicle: auv1\n", ":4:");
  expect_error("estimators: \"" + bad + "\"\nvehicle: auv1\n", "unknown estimator type 'kalman'");
  std::remove(bad.c_str());
  expect_error("vehicle: auv1\n", "'estimators'");
}

}  // namespace
