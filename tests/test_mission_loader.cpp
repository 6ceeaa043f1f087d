#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "sbnav/common/units.hpp"
#include "sbnav/sim/mission_loader.hpp"

namespace {
using namespace sbnav::sim;

const std::string kMinimal = R"(mission: tiny
duration_s: 100
acoustic:
  cycle_s: 10
auvs:
  - name: a1
    depth_m: 20
    speed_mps: 1.5
    path:
      straight: {heading_deg: 90}
beacons:
  - name: b1
    start: {x_m: 0, y_m: 100}
    adaptive: {radius_m: 50}
)";

std::string error_of(const std::string& yaml) {
  try {
    parse_mission(yaml, "m.yaml");
  } catch (const MissionError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

TEST(MissionLoader, reads_a_minimal_mission_with_defaults_and_units) {
  const Mission m = parse_mission(kMinimal, "m.yaml");
  EXPECT_EQ(m.name, "tiny");
  EXPECT_EQ(m.duration_ns, 100 * sbnav::kNsPerS);
  EXPECT_EQ(m.dr_period_ns, 100'000'000);
  EXPECT_EQ(m.acoustic.cycle_ns, 10 * sbnav::kNsPerS);
  ASSERT_EQ(m.auvs.size(), 1u);
  EXPECT_DOUBLE_EQ(m.auvs[0].start_speed_mps, 1.5);
  ASSERT_EQ(m.auvs[0].waypoints.size(), 1u);
  EXPECT_NEAR(m.auvs[0].waypoints[0].xy_m.y(), 1e7, 1e-3);  // heading 90 deg = east
  EXPECT_TRUE(m.beacons[0].adaptive);
  EXPECT_DOUBLE_EQ(m.beacons[0].planner.radius_m, 50.0);
  EXPECT_TRUE(m.estimators.ekf && m.estimators.pf && m.estimators.dr);
}

TEST(MissionLoader, unknown_keys_are_errors_naming_key_and_line) {
  const std::string e = error_of(replace(kMinimal, "    depth_m: 20\n", "    depth_m: 20\n    dpeth_m: 3\n"));
  EXPECT_NE(e.find("m.yaml:8:"), std::string::npos) << e;
  EXPECT_NE(e.find("auvs[0].dpeth_m"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(MissionLoader, nan_negative_and_out_of_range_values_are_rejected) {
  struct Case {
    std::string from, to, key;
  };
  const std::vector<Case> cases = {
      {"duration_s: 100", "duration_s: .nan", "duration_s"},
      {"duration_s: 100", "duration_s: -5", "duration_s"},
      {"cycle_s: 10", "cycle_s: 0", "acoustic.cycle_s"},
      {"speed_mps: 1.5", "speed_mps: .inf", "auvs[0].speed_mps"},
      {"depth_m: 20", "depth_m: -1", "auvs[0].depth_m"},
      {"radius_m: 50", "radius_m: fifty", "beacons[0].adaptive.radius_m"},
      {"cycle_s: 10", "cycle_s: 10\n  lost_fraction: 1.5", "acoustic.lost_fraction"},
      {"cycle_s: 10", "cycle_s: 10.05", "acoustic.cycle_s"},  // not on the DR grid
  };
  for (const auto& c : cases) {
    const std::string e = error_of(replace(kMinimal, c.from, c.to));
    EXPECT_NE(e.find("'" + c.key + "'"), std::string::npos) << c.to << " -> " << e;
    EXPECT_TRUE(std::regex_search(e, std::regex("m\\.yaml:[0-9]+:[0-9]+: "))) << e;
  }
}

TEST(MissionLoader, missing_required_keys_and_bad_structure_are_reported) {
  EXPECT_NE(error_of(replace(kMinimal, "duration_s: 100\n", "")).find("'duration_s': required"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kMinimal, "    adaptive: {radius_m: 50}\n", "")).find("exactly one of adaptive, rigid"),
            std::string::npos);
  EXPECT_NE(error_of("- a\n- b\n").find("must be a YAML map"), std::string::npos);
  EXPECT_NE(error_of("mission: [unclosed\n").find("YAML syntax error"), std::string::npos);
  EXPECT_NE(error_of(replace(kMinimal, "name: b1", "name: a1")).find("duplicate"), std::string::npos);
  EXPECT_NE(error_of(replace(kMinimal, "    adaptive:", "    serves: [nobody]\n    adaptive:")).find("no AUV named 'nobody'"),
            std::string::npos);
}

TEST(MissionLoader, a_missing_file_is_a_clear_error) {
  try {
    load_mission("/nonexistent/mission.yaml");
    FAIL();
  } catch (const MissionError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(MissionLoader, every_shipped_mission_loads) {
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(SBNAV_SOURCE_DIR "/missions")) {
    if (f.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(load_mission(f.path().string())) << f.path();
    ++n;
  }
  EXPECT_GE(n, 4);
}

TEST(MissionLoader, paper_mission_is_section_3_of_the_paper) {
  const Mission m = load_mission(SBNAV_SOURCE_DIR "/missions/paper_sim.yaml");
  EXPECT_EQ(m.duration_ns, 6 * 3600 * sbnav::kNsPerS);
  EXPECT_EQ(m.dr_period_ns, 100'000'000);
  EXPECT_EQ(m.acoustic.cycle_ns, 50 * sbnav::kNsPerS);
  EXPECT_DOUBLE_EQ(m.acoustic.noise.fraction, 0.001);
  const auto& a = m.auvs.at(0);
  EXPECT_EQ(a.start_m, Eigen::Vector2d(0, 0));
  EXPECT_DOUBLE_EQ(a.start_heading_rad, 0.0);
  EXPECT_DOUBLE_EQ(a.start_speed_mps, 1.0);
  EXPECT_DOUBLE_EQ(a.start_depth_m, 500.0);
  EXPECT_DOUBLE_EQ(a.sensors.speed_bias_mps, 0.01);
  EXPECT_DOUBLE_EQ(a.sensors.speed_sigma_mps, 0.05);
  EXPECT_NEAR(a.sensors.heading_bias_rad, sbnav::deg_to_rad(0.1), 1e-15);
  EXPECT_NEAR(a.sensors.heading_sigma_rad, sbnav::deg_to_rad(0.5), 1e-15);
  const auto& b = m.beacons.at(0);
  EXPECT_DOUBLE_EQ(b.depth_m, 1.0);
  EXPECT_DOUBLE_EQ(b.max_speed_mps, 4.0);
  EXPECT_TRUE(b.adaptive);
  EXPECT_EQ(m.estimators.pf_config.particles, 1000);
  EXPECT_EQ(m.world_mode, WorldMode::kPerEstimator);
}

}  // namespace
