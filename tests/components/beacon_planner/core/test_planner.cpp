#include <gtest/gtest.h>

#include <cmath>

#include "sbnav/beacon_planner/planner.hpp"
#include "sbnav/common/units.hpp"

namespace {
using namespace sbnav::beacon_planner;

TEST(BeaconPlanner, circle_orbits_the_estimate_at_the_radius_stepping_the_bearing) {
  PlannerConfig cfg;
  cfg.radius_m = 400.0;
  cfg.step_rad = sbnav::deg_to_rad(30.0);
  BeaconPlanner p(cfg);
  const Eigen::Vector2d auv(1000.0, 0.0), vel(1.0, 0.0);
  Eigen::Vector2d beacon(1000.0, 400.0);  // due east: bearing 90 deg
  double prev = std::atan2(beacon.y() - auv.y(), beacon.x() - auv.x());
  for (int k = 0; k < 12; ++k) {
    const Eigen::Vector2d t = p.next_target(beacon, auv, vel, 50.0);
    const Eigen::Vector2d rel = t - (auv + 50.0 * vel);
    EXPECT_NEAR(rel.norm(), 400.0, 1e-9);
    const double bearing = std::atan2(rel.y(), rel.x());
    EXPECT_NEAR(std::remainder(bearing - prev, 2 * sbnav::kPi), cfg.step_rad, 1e-9);
    prev = bearing;
    beacon = t;
  }
}

TEST(BeaconPlanner, zigzag_alternates_sides_of_the_course) {
  PlannerConfig cfg;
  cfg.pattern = Pattern::kZigzag;
  cfg.radius_m = 100.0;
  cfg.lead_m = 20.0;
  BeaconPlanner p(cfg);
  const Eigen::Vector2d auv(0.0, 0.0), vel(1.0, 0.0);
  const Eigen::Vector2d a = p.next_target({0.0, 50.0}, auv, vel, 10.0);
  const Eigen::Vector2d b = p.next_target(a, auv, vel, 10.0);
  EXPECT_NEAR(a.y(), -100.0, 1e-9);  // starts on the far side from the beacon
  EXPECT_NEAR(b.y(), 100.0, 1e-9);
  EXPECT_NEAR(a.x(), 30.0, 1e-9);  // one cycle of motion plus the lead
}

}  // namespace
