#include <gtest/gtest.h>

#include <cmath>

#include "sbnav/common/units.hpp"
#include "sbnav/sim/models.hpp"

namespace {
using namespace sbnav::sim;
using sbnav::deg_to_rad;

TEST(DrSensorModel, speed_and_heading_errors_have_the_configured_bias_and_sigma) {
  AuvSensors s;
  s.speed_bias_mps = 0.01;
  s.speed_sigma_mps = 0.05;
  s.heading_bias_rad = deg_to_rad(0.1);
  s.heading_sigma_rad = deg_to_rad(0.5);
  s.depth_sigma_m = 0.2;
  DrSensorModel m(s, 1, "auv1");
  AuvState truth;
  truth.speed_mps = 1.0;
  truth.heading_rad = 0.3;
  truth.depth_m = 100.0;
  const int n = 200000;
  double sv = 0, sv2 = 0, sh = 0, sh2 = 0, sd = 0, sd2 = 0;
  for (int i = 0; i < n; ++i) {
    const auto d = m.sample(i, truth);
    const double ev = d.speed_mps - 1.0, eh = d.heading_rad - 0.3, ed = d.depth_m - 100.0;
    sv += ev, sv2 += ev * ev, sh += eh, sh2 += eh * eh, sd += ed, sd2 += ed * ed;
  }
  EXPECT_NEAR(sv / n, 0.01, 4 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sv2 / n - std::pow(sv / n, 2)), 0.05, 0.0005);
  EXPECT_NEAR(sh / n, deg_to_rad(0.1), 4 * deg_to_rad(0.5) / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sh2 / n - std::pow(sh / n, 2)), deg_to_rad(0.5), deg_to_rad(0.005));
  EXPECT_NEAR(sd / n, 0.0, 4 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sd2 / n), 0.2, 0.002);
}

AuvState auv_at(double x, double y, double depth, double speed = 0.0) {
  AuvState a;
  a.xy_m = {x, y};
  a.depth_m = depth;
  a.speed_mps = speed;
  return a;
}

TEST(AcousticChannel, range_noise_is_a_fraction_of_the_distance_and_travel_time_is_physical) {
  AcousticSpec spec;
  spec.noise.abs_sigma_m = 0.0;
  spec.noise.fraction = 0.001;
  AcousticChannel ch(spec, 1, "b/a");
  const Eigen::Vector3d beacon(0.0, 0.0, 1.0);
  const AuvState auv = auv_at(400.0, 0.0, 301.0);  // 500 m slant
  const int n = 100000;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const auto out = ch.ping(0, beacon, beacon, auv, 0);
    ASSERT_EQ(out.kind, PingOutcome::Kind::kDelivered);
    ASSERT_NEAR(out.travel_time_s, 500.0 / 1500.0, 1e-12);
    ASSERT_EQ(out.obs->stamp_ns, 333'333'333);
    const double e = out.obs->range_m - 500.0;
    s += e, s2 += e * e;
  }
  EXPECT_NEAR(s / n, 0.0, 4 * 0.5 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(s2 / n), 0.5, 0.005);
}

TEST(AcousticChannel, a_moving_auv_is_ranged_where_it_receives) {
  AcousticSpec spec;
  spec.noise.fraction = 0.0;
  AcousticChannel ch(spec, 1, "b/a");
  const Eigen::Vector3d beacon(0.0, 0.0, 0.0);
  const AuvState auv = auv_at(1500.0, 0.0, 0.0, 2.0);  // heading 0: moving away at 2 m/s
  const auto out = ch.ping(0, beacon, beacon, auv, 0);
  // tau = (1500 + 2 tau) / 1500 -> tau = 1500 / 1498
  EXPECT_NEAR(out.travel_time_s, 1500.0 / 1498.0, 1e-9);
  EXPECT_NEAR(out.obs->range_m, 1500.0 * 1500.0 / 1498.0, 1e-6);
}

TEST(AcousticChannel, wrong_assumed_sound_speed_scales_the_range) {
  AcousticSpec spec;
  spec.noise.fraction = 0.0;
  spec.sound_speed_true_mps = 1480.0;
  spec.sound_speed_assumed_mps = 1500.0;
  AcousticChannel ch(spec, 1, "b/a");
  const Eigen::Vector3d beacon(0.0, 0.0, 0.0);
  const auto out = ch.ping(0, beacon, beacon, auv_at(740.0, 0.0, 0.0), 0);
  EXPECT_NEAR(out.obs->range_m, 750.0, 1e-9);
}

TEST(AcousticChannel, faults_happen_at_their_configured_rates) {
  AcousticSpec spec;
  spec.lost_fraction = 0.10;
  spec.false_fraction = 0.03;
  spec.multipath_fraction = 0.05;
  spec.multipath_min_m = 5.0;
  spec.multipath_max_m = 100.0;
  AcousticChannel ch(spec, 2, "b/a");
  const Eigen::Vector3d beacon(0.0, 0.0, 0.0);
  int lost = 0, fals = 0, multi = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const auto out = ch.ping(0, beacon, beacon, auv_at(300.0, 0.0, 0.0), 0);
    switch (out.kind) {
      case PingOutcome::Kind::kLost: ++lost; EXPECT_FALSE(out.obs); break;
      case PingOutcome::Kind::kFalse: ++fals; break;
      case PingOutcome::Kind::kMultipath:
        ++multi;
        EXPECT_GE(out.obs->range_m - 300.0, 5.0 - 2.0);
        EXPECT_LE(out.obs->range_m - 300.0, 100.0 + 2.0);
        break;
      default: break;
    }
  }
  EXPECT_NEAR(lost / double(n), 0.10, 0.004);
  EXPECT_NEAR(fals / double(n), 0.03, 0.002);
  EXPECT_NEAR(multi / double(n), 0.05, 0.003);
}

TEST(AcousticChannel, blackouts_and_range_limit_lose_pings) {
  AcousticSpec spec;
  spec.blackouts_ns = {{100, 200}};
  spec.max_range_m = 1000.0;
  AcousticChannel ch(spec, 2, "b/a");
  const Eigen::Vector3d beacon(0.0, 0.0, 0.0);
  EXPECT_EQ(ch.ping(150, beacon, beacon, auv_at(10, 0, 0), 0).kind, PingOutcome::Kind::kBlackout);
  EXPECT_EQ(ch.ping(200, beacon, beacon, auv_at(10, 0, 0), 0).kind, PingOutcome::Kind::kDelivered);
  EXPECT_EQ(ch.ping(0, beacon, beacon, auv_at(1200, 0, 0), 0).kind,
            PingOutcome::Kind::kOutOfRange);
}

TEST(AuvMotion, follows_waypoints_with_limited_turn_rate) {
  AuvSpec a;
  a.start_speed_mps = 1.0;
  a.turn_rate_rad_s = deg_to_rad(5.0);
  a.waypoints = {{{100.0, 0.0}, 10.0, 1.0}, {{100.0, 100.0}, 10.0, 2.0}, {{0.0, 100.0}, 10.0, 1.0}};
  AuvMotion m(a);
  double max_turn = 0.0, prev = m.state().heading_rad;
  for (int k = 0; k < 4000 && m.state().waypoint < 3; ++k) {
    m.step(0.1);
    max_turn = std::max(max_turn, std::fabs(std::remainder(m.state().heading_rad - prev, 2 * sbnav::kPi)));
    prev = m.state().heading_rad;
  }
  EXPECT_EQ(m.state().waypoint, 3u);
  EXPECT_LE(max_turn, deg_to_rad(5.0) * 0.1 + 1e-12);
  EXPECT_LT((m.state().xy_m - Eigen::Vector2d(0.0, 100.0)).norm(), 25.0);
  EXPECT_NEAR(m.state().depth_m, 10.0, 1e-9);  // dived from 0 at 0.5 m/s
}

TEST(BeaconMotion, adaptive_beacon_never_exceeds_its_max_speed) {
  BeaconSpec b;
  b.max_speed_mps = 4.0;
  b.start_m = {0.0, 0.0};
  BeaconMotion m(b);
  m.set_target({1000.0, 0.0}, 50'000'000'000);
  Eigen::Vector2d prev = m.xy_m();
  for (int k = 1; k <= 500; ++k) {
    m.step(k * 100'000'000LL, 0.1);
    EXPECT_LE((m.xy_m() - prev).norm(), 0.4 + 1e-12);
    prev = m.xy_m();
  }
  EXPECT_NEAR(m.xy_m().x(), 200.0, 1e-9);
}

TEST(BeaconMotion, rigid_beacon_interpolates_its_time_table) {
  BeaconSpec b;
  b.adaptive = false;
  b.rigid = {{0.0, {0.0, 0.0}}, {10.0, {10.0, 20.0}}};
  BeaconMotion m(b);
  m.step(5'000'000'000, 0.1);
  EXPECT_EQ(m.xy_m(), Eigen::Vector2d(5.0, 10.0));
  m.step(50'000'000'000, 0.1);
  EXPECT_EQ(m.xy_m(), Eigen::Vector2d(10.0, 20.0));
}

}  // namespace
