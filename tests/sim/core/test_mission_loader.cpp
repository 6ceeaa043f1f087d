#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "sbnav/common/units.hpp"
#include "sbnav/estimator/particle_filter.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/models.hpp"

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
  ASSERT_EQ(m.estimators.size(), 3u);  // no estimators: the paper's three
  EXPECT_EQ(m.estimators[0].name, "dr");
  EXPECT_EQ(m.estimators[1].name, "ekf");
  EXPECT_EQ(m.estimators[2].name, "pf");
}

TEST(MissionLoader, a_datum_section_places_the_local_frame_and_defaults_to_launch_params) {
  const Mission def = parse_mission(kMinimal, "m.yaml");
  EXPECT_DOUBLE_EQ(def.datum.lat_deg, 43.0);
  EXPECT_DOUBLE_EQ(def.datum.lon_deg, 131.9);
  const Mission m = parse_mission(kMinimal + "datum: {lat_deg: -33.5, lon_deg: 151.25, alt_m: 12}\n", "m.yaml");
  EXPECT_DOUBLE_EQ(m.datum.lat_deg, -33.5);
  EXPECT_DOUBLE_EQ(m.datum.lon_deg, 151.25);
  EXPECT_DOUBLE_EQ(m.datum.alt_m, 12.0);
  EXPECT_NE(error_of(kMinimal + "datum: {lat_deg: 91}\n").find("datum.lat_deg"), std::string::npos);
  EXPECT_NE(error_of(kMinimal + "datum: {lat: 1}\n").find("unknown key"), std::string::npos);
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

// A required key of a section that is not there at all is reported where the section should
// have been (the map that lacks it, or the bare `key:`), not at yaml-cpp's null mark 0:0.
TEST(MissionLoader, a_required_key_of_a_missing_section_names_a_real_line) {
  const std::string e = error_of(replace(kMinimal, "acoustic:\n  cycle_s: 10\n", ""));
  EXPECT_NE(e.find("'acoustic.cycle_s': required key is missing"), std::string::npos) << e;
  EXPECT_NE(e.find("m.yaml:1:1: "), std::string::npos) << e;  // the top map that lacks it
  const std::string bare = error_of(replace(kMinimal, "  cycle_s: 10\n", ""));
  EXPECT_NE(bare.find("'acoustic.cycle_s': required key is missing"), std::string::npos) << bare;
  EXPECT_NE(bare.find("m.yaml:3:1: "), std::string::npos) << bare;  // the bare `acoustic:`
  // A required scalar written without a value is reported at its key, not the next line.
  const std::string empty = error_of(replace(kMinimal, "duration_s: 100\n", "duration_s:\n"));
  EXPECT_NE(empty.find("m.yaml:2:1: 'duration_s': required key is missing"), std::string::npos)
      << empty;
}

// Found by the mission fuzzer (sim/core/fuzz, regression_* seeds): values in range whose
// consequences were not. Every position and time the loader computes must be finite and fit.
TEST(MissionLoader, coordinates_and_lengths_are_bounded_so_every_position_is_finite) {
  struct Case {
    std::string from, to, key;
  };
  const std::vector<Case> cases = {
      {"straight: {heading_deg: 90}", "straight: {heading_deg: 90, length_m: 1e308}",
       "auvs[0].path.straight.length_m"},
      {"    speed_mps: 1.5\n", "    speed_mps: 1.5\n    start: {x_m: 1e308}\n",
       "auvs[0].start.x_m"},
      {"straight: {heading_deg: 90}", "lawnmower: {leg_length_m: 1e308, spacing_m: 1}",
       "auvs[0].path.lawnmower.leg_length_m"},
      {"straight: {heading_deg: 90}", "lawnmower: {leg_length_m: 1, spacing_m: 1.5e8}",
       "auvs[0].path.lawnmower.spacing_m"},
      {"straight: {heading_deg: 90}", "waypoints: [{x_m: 0, y_m: -2e8}]",
       "auvs[0].path.waypoints[0].y_m"},
      {"adaptive: {radius_m: 50}", "rigid: {orbit: {x_m: 1e308, radius_m: 1e308, period_s: 1e308}}",
       "beacons[0].rigid.orbit.x_m"},
      {"adaptive: {radius_m: 50}", "rigid: {orbit: {radius_m: 1e300, period_s: 1e300}}",
       "beacons[0].rigid.orbit.radius_m"},
      {"adaptive: {radius_m: 50}", "rigid: {points: [{t_s: 0, x_m: 1e9, y_m: 0}]}",
       "beacons[0].rigid.points[0].x_m"},
      {"adaptive: {radius_m: 50}", "adaptive: {radius_m: 1e9}", "beacons[0].adaptive.radius_m"},
      {"start: {x_m: 0, y_m: 100}", "start: {x_m: 0, y_m: -1e300}", "beacons[0].start.y_m"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of(replace(kMinimal, c.from, c.to));
    EXPECT_NE(e.find("'" + c.key + "': value "), std::string::npos) << c.to << " -> " << e;
    EXPECT_NE(e.find("out of range"), std::string::npos) << c.to << " -> " << e;
  }
  // The bounds themselves are fine, and so are the longest paths they allow.
  const Mission m = parse_mission(
      replace(
          replace(kMinimal, "straight: {heading_deg: 90}",
                  "lawnmower: {heading_deg: 45, leg_length_m: 1e8, spacing_m: 1e8, legs: 10000}"),
          "    speed_mps: 1.5\n", "    speed_mps: 1.5\n    start: {x_m: -1e8, y_m: 1e8}\n"),
      "m.yaml");
  ASSERT_EQ(m.auvs[0].waypoints.size(), 19999u);
  for (const Waypoint& w : m.auvs[0].waypoints) ASSERT_TRUE(w.xy_m.allFinite());
  EXPECT_GT(m.auvs[0].waypoints.back().xy_m.norm(), 1e11);
}

TEST(MissionLoader, times_in_nanoseconds_cannot_overflow) {
  // slot_s 1e300 gave slot_ns INT64_MIN (a multiple of a 2^20 ns DR period), a blackout of
  // [1e300, 1e301) s became [INT64_MIN, INT64_MIN) ns: both loaded without an error.
  const std::string grid = replace(
      replace(kMinimal, "duration_s: 100", "duration_s: 1.048576\ndr_period_s: 0.001048576"),
      "cycle_s: 10", "cycle_s: 1.048576");
  EXPECT_NO_THROW(parse_mission(grid, "m.yaml"));
  struct Case {
    std::string to, key, what;
  };
  const std::vector<Case> cases = {
      {"cycle_s: 1.048576\n  slot_s: 1e300", "acoustic.slot_s", "out of range"},
      {"cycle_s: 1.048576\n  slot_s: 9.3e9", "acoustic.slot_s", "out of range"},
      {"cycle_s: 1.048576\n  blackouts: [{start_s: 1e300, end_s: 1e301}]",
       "acoustic.blackouts[0].start_s", "out of range"},
      {"cycle_s: 1.048576\n  blackouts: [{start_s: 1, end_s: 2592001}]",
       "acoustic.blackouts[0].end_s", "out of range"},
      // after start_s in seconds, but the same nanosecond
      {"cycle_s: 1.048576\n  blackouts: [{start_s: 1, end_s: 1.0000000000001}]",
       "acoustic.blackouts[0].end_s", "must be after start_s"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of(replace(grid, "cycle_s: 1.048576", c.to));
    EXPECT_NE(e.find("'" + c.key + "'"), std::string::npos) << c.to << " -> " << e;
    EXPECT_NE(e.find(c.what), std::string::npos) << c.to << " -> " << e;
  }
  const Mission m = parse_mission(
      replace(kMinimal, "cycle_s: 10",
              "cycle_s: 10\n  slot_s: 3600\n  blackouts: [{start_s: 0, end_s: 2592000}]"),
      "m.yaml");
  EXPECT_EQ(m.acoustic.slot_ns, 3600 * sbnav::kNsPerS);
  ASSERT_EQ(m.acoustic.blackouts_ns.size(), 1u);
  EXPECT_EQ(m.acoustic.blackouts_ns[0].second, 2592000 * sbnav::kNsPerS);
}

TEST(MissionLoader, an_orbit_is_not_a_time_table_of_the_whole_mission) {
  // A 30-day orbit was a table of 2.6 million points (62 MB, seconds to build under the
  // sanitizers), copied into each world's BeaconMotion; the fuzzer spent most of its time there.
  // The orbit is now kept as a circle and sampled on demand, and a too fast one is rejected.
  const std::string month = replace(kMinimal, "duration_s: 100", "duration_s: 2592000");
  std::string e = error_of(
      replace(month, "adaptive: {radius_m: 50}", "rigid: {orbit: {radius_m: 1000, period_s: 10}}"));
  EXPECT_NE(e.find("'beacons[0].rigid.orbit': orbit is faster"), std::string::npos) << e;
  const Mission m = parse_mission(
      replace(month, "adaptive: {radius_m: 50}",
              "rigid: {orbit: {x_m: 5, y_m: -7, radius_m: 100, period_s: 600, phase_deg: 30}}"),
      "m.yaml");
  const BeaconSpec& b = m.beacons.at(0);
  ASSERT_TRUE(b.orbit.has_value());
  EXPECT_TRUE(b.rigid.empty());
  EXPECT_EQ(b.orbit->last_t_s, 2592001.0);
  EXPECT_DOUBLE_EQ(b.orbit->radius_m, 100.0);
  EXPECT_NEAR(b.start_m.x(), 5.0 + 100.0 * std::cos(sbnav::deg_to_rad(30.0)), 1e-9);
  EXPECT_NEAR(b.start_m.y(), -7.0 + 100.0 * std::sin(sbnav::deg_to_rad(30.0)), 1e-9);
}

TEST(MissionLoader, an_orbit_moves_the_beacon_exactly_as_its_old_time_table_did) {
  const Mission m = parse_mission(
      replace(kMinimal, "adaptive: {radius_m: 50}",
              "rigid: {orbit: {x_m: 75, y_m: 0, radius_m: 60, period_s: 120, phase_deg: -45}}"),
      "m.yaml");
  const BeaconSpec& spec = m.beacons.at(0);
  ASSERT_TRUE(spec.orbit.has_value());
  // The table the loader used to build: one point a second up to the first after the end.
  BeaconSpec table = spec;
  table.orbit.reset();
  const double phase = sbnav::deg_to_rad(-45.0);
  const Eigen::Vector2d c(75.0, 0.0);
  for (double t = 0.0; t <= 100.0 + 1.0; t += 1.0) {
    const double a = phase + 2.0 * sbnav::kPi * t / 120.0;
    table.rigid.push_back({t, c + 60.0 * Eigen::Vector2d(std::cos(a), std::sin(a))});
  }
  ASSERT_EQ(table.rigid.size(), 102u);
  BeaconMotion lazy(spec), old(table);
  EXPECT_EQ(lazy.xy_m(), old.xy_m());
  EXPECT_EQ(spec.start_m, table.rigid.front().xy_m);
  for (std::int64_t t_ns = -1'000'000'000; t_ns <= 110'000'000'000; t_ns += 37'000'000) {
    lazy.step(t_ns, 0.037);
    old.step(t_ns, 0.037);
    ASSERT_EQ(lazy.xy_m(), old.xy_m()) << t_ns;  // bit for bit
  }
  EXPECT_EQ(lazy.xy_m(), table.rigid.back().xy_m);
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
  ASSERT_EQ(m.estimators.size(), 5u);  // the paper's dr, ekf, pf, and ekf_aug, pf_aug beside them
  EXPECT_EQ(m.estimators[2].type, "pf");
  EXPECT_EQ(m.estimators[3].type, "ekf_aug");
  EXPECT_EQ(m.estimators[4].type, "pf_aug");
  const auto* pf = dynamic_cast<const sbnav::estimator::SettingsOf<sbnav::estimator::PfConfig>*>(m.estimators[2].settings.get());
  ASSERT_NE(pf, nullptr);
  EXPECT_EQ(pf->config.particles, 1000);
  EXPECT_EQ(m.world_mode, WorldMode::kPerEstimator);
}

}  // namespace
