#include <gtest/gtest.h>

#include "sbnav/common/units.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/report.hpp"
#include "sbnav/sim/simulator.hpp"

namespace {
using namespace sbnav::sim;

// A 20-minute version of the paper's mission: fast enough for unit tests.
Mission short_mission(const std::string& extra_top = "", const std::string& beacon_mode =
                                                             "adaptive: {radius_m: 300, step_deg: 25}") {
  return parse_mission(R"(mission: short
duration_s: 1200
)" + extra_top + R"(
acoustic:
  cycle_s: 20
  range_sigma_fraction: 0.001
auvs:
  - name: auv1
    depth_m: 200
    speed_mps: 1.0
    path: {straight: {heading_deg: 30}}
    sensors: {speed_bias_mps: 0.02, speed_sigma_mps: 0.05, heading_bias_deg: 0.5, heading_sigma_deg: 0.5}
    prior: {sigma_m: 2}
beacons:
  - name: asv1
    start: {x_m: 0, y_m: 300}
    )" + beacon_mode + R"(
estimators:
  pf: {particles: 300, disc_radius_m: 4}
  dr_model: {speed_bias_sigma_mps: 0.05, heading_bias_sigma_deg: 1.25}
)",
                       "short.yaml");
}

const Series& series(const MissionResult& r, const std::string& est) {
  for (const auto& s : r.series)
    if (s.estimator == est) return s;
  throw std::runtime_error("no series " + est);
}

TEST(Simulator, same_seed_gives_identical_numbers_and_another_seed_does_not) {
  const Mission m = short_mission();
  const auto a = summary_json(m, run_mission(m, 5), false);
  const auto b = summary_json(m, run_mission(m, 5), false);
  const auto c = summary_json(m, run_mission(m, 6), false);
  EXPECT_EQ(a.dump(), b.dump());
  EXPECT_NE(a.dump(), c.dump());
}

TEST(Simulator, evaluates_every_cycle_and_every_full_hour) {
  Mission m = short_mission();
  const auto times = evaluation_times(m);
  EXPECT_EQ(times.size(), 60u);
  EXPECT_EQ(times.front(), 20 * sbnav::kNsPerS);
  const auto r = run_mission(m, 1);
  ASSERT_EQ(r.series.size(), 3u);  // dr, ekf, pf
  for (const auto& s : r.series) EXPECT_EQ(s.samples.size(), 60u) << s.estimator;
}

TEST(Simulator, filters_beat_dead_reckoning_on_a_short_mission) {
  const Mission m = short_mission();
  const auto r = run_mission(m, 3);
  const double dr = error_stats(series(r, "dr"), m.acoustic.cycle_ns).final_m;
  const double ekf = error_stats(series(r, "ekf"), m.acoustic.cycle_ns).final_m;
  const double pf = error_stats(series(r, "pf"), m.acoustic.cycle_ns).final_m;
  EXPECT_GT(dr, 15.0);  // 0.02 m/s and 0.5 deg over 1200 s
  EXPECT_LT(ekf, 3.0);
  EXPECT_LT(pf, 3.0);
}

TEST(Simulator, dead_reckoning_without_sensor_errors_follows_the_truth) {
  Mission m = short_mission();
  m.auvs[0].sensors = {};
  m.auvs[0].waypoints = {{{300.0, 0.0}, 200.0, 1.0}, {{300.0, 300.0}, 200.0, 1.0}};
  const auto r = run_mission(m, 1);
  for (const auto& s : series(r, "dr").samples) ASSERT_LT((s.est_m - s.truth_m).norm(), 0.05);
}

TEST(Simulator, per_estimator_worlds_share_the_auv_and_differ_only_by_the_beacon) {
  // With a rigid beacon the worlds are identical, so the paper's way and a shared world agree.
  const std::string rigid = "rigid: {orbit: {x_m: 0, y_m: 0, radius_m: 300, period_s: 600}}";
  Mission per = short_mission("world: per_estimator", rigid);
  Mission shared = short_mission("world: shared\nguide: ekf", rigid);
  const auto a = run_mission(per, 2), b = run_mission(shared, 2);
  for (const std::string est : {"dr", "ekf", "pf"}) {
    const auto& sa = series(a, est).samples;
    const auto& sb = series(b, est).samples;
    ASSERT_EQ(sa.size(), sb.size());
    for (std::size_t i = 0; i < sa.size(); ++i) ASSERT_EQ(sa[i].est_m, sb[i].est_m) << est << i;
  }
  // Adaptive: each filter steers its own beacon, so the EKF world differs from the PF world,
  // and the EKF in a shared world guided by the PF differs from the paper's way.
  Mission per_a = short_mission("world: per_estimator");
  Mission shared_pf = short_mission("world: shared\nguide: pf");
  const auto c = run_mission(per_a, 2), d = run_mission(shared_pf, 2);
  EXPECT_NE(series(c, "ekf").samples.back().est_m, series(d, "ekf").samples.back().est_m);
  EXPECT_EQ(series(c, "dr").samples.back().est_m, series(d, "dr").samples.back().est_m);
}

TEST(Simulator, three_auvs_share_one_beacon_in_time_slots) {
  Mission m = short_mission("world: shared");
  m.auvs.push_back(m.auvs[0]);
  m.auvs.back().name = "auv2";
  m.auvs.back().start_m = {0.0, 100.0};
  m.auvs.push_back(m.auvs[0]);
  m.auvs.back().name = "auv3";
  m.auvs.back().start_m = {0.0, -100.0};
  const auto r = run_mission(m, 4);
  ASSERT_EQ(r.reports.size(), 3u);
  for (const auto& rep : r.reports) {
    EXPECT_GE(rep.acoustic.pings, 59u) << rep.vehicle;
    EXPECT_LE(rep.acoustic.pings, 60u) << rep.vehicle;
  }
  EXPECT_EQ(r.series.size(), 9u);
}

}  // namespace
