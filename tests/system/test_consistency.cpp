#include <gtest/gtest.h>

#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/report.hpp"
#include "sbnav/sim/sweep.hpp"

namespace {
using namespace sbnav::sim;

// When the filters' error models match the simulated errors (white noise only, known prior),
// about 95 % of the errors must fall inside each filter's own 95 % ellipse, over a Monte Carlo
// of seeds and all ranging cycles. Over-confidence (too few inside) is what makes a navigation
// filter reject good ranges and diverge; gross under-confidence wastes information.
Mission matched_mission() {
  return parse_mission(R"(mission: consistency
duration_s: 1500
acoustic:
  cycle_s: 15
  range_sigma_m: 0.2
  range_sigma_fraction: 0.001
auvs:
  - name: auv1
    depth_m: 100
    speed_mps: 1.5
    path: {waypoints: [{x_m: 800, y_m: 0}, {x_m: 800, y_m: 800}, {x_m: 0, y_m: 800}]}
    turn_rate_deg_s: 4
    sensors: {speed_sigma_mps: 0.1, heading_sigma_deg: 2.0}
    prior: {error_sigma_m: 3, sigma_m: 3}
beacons:
  - name: asv1
    start: {x_m: 0, y_m: 200}
    adaptive: {radius_m: 200, step_deg: 30}
estimators:
  ekf: {gate_nis: 0}
  pf: {particles: 2000, init: disc, disc_radius_m: 0}
  dr_model: {speed_sigma_mps: 0.1, speed_bias_sigma_mps: 0, heading_sigma_deg: 2.0, heading_bias_sigma_deg: 0, random_walk_m2ps: 0}
)",
                       "consistency.yaml");
}

double inside_fraction(const SweepResult& r, const std::string& est) {
  double inside = 0.0, n = 0.0;
  for (const auto& s : r.summaries) {
    const auto& e = s["vehicles"]["auv1"][est];
    inside += e["inside_95_fraction"].get<double>() * e["samples"].get<double>();
    n += e["samples"].get<double>();
  }
  return inside / n;
}

class Consistency : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    mission_ = new Mission(matched_mission());
    std::vector<std::uint64_t> seeds;
    for (std::uint64_t s = 1; s <= 40; ++s) seeds.push_back(s);
    result_ = new SweepResult(run_sweep(*mission_, seeds, 2));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete mission_;
  }
  static Mission* mission_;
  static SweepResult* result_;
};
Mission* Consistency::mission_ = nullptr;
SweepResult* Consistency::result_ = nullptr;

TEST_F(Consistency, ekf_errors_fall_inside_its_95_percent_ellipse_95_percent_of_the_time) {
  const double f = inside_fraction(*result_, "ekf");
  RecordProperty("ekf_inside_95", std::to_string(f));
  EXPECT_GT(f, 0.92);
  EXPECT_LT(f, 0.98);
}

TEST_F(Consistency, pf_errors_fall_inside_its_95_percent_ellipse_95_percent_of_the_time) {
  const double f = inside_fraction(*result_, "pf");
  RecordProperty("pf_inside_95", std::to_string(f));
  EXPECT_GT(f, 0.92);
  EXPECT_LT(f, 0.98);
}

}  // namespace
