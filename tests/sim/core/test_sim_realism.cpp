#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sbnav/common/units.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/models.hpp"
#include "sbnav/sim/simulator.hpp"
#include "sbnav/sim/sound_speed.hpp"

// The simulator's realism options: water current, DVL track and scale factor, drifting
// heading bias, sound speed profile; and the errors of bad input for them.

namespace {
using namespace sbnav::sim;
using sbnav::deg_to_rad;
namespace fs = std::filesystem;

std::string error_of(const std::string& yaml, const std::string& source = "m.yaml") {
  try {
    parse_mission(yaml, source);
  } catch (const MissionError& e) {
    return e.what();
  }
  return "";
}

std::string profile_error(const std::string& csv) {
  try {
    parse_profile_csv(csv, "p.csv");
  } catch (const ProfileError& e) {
    return e.what();
  }
  return "";
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sbnav_realism_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// One AUV going north at 1 m/s for `duration_s`, DR only, error-free sensors unless `sensors`
// says otherwise; `extra` goes at the top level, `dvl` under sensors.dvl.
std::string drift_mission(const std::string& extra, const std::string& dvl,
                          const std::string& sensors = "", int duration_s = 1000) {
  return "mission: drift\nduration_s: " + std::to_string(duration_s) +
         "\nacoustic: {cycle_s: 50}\n" + extra +
         "auvs:\n"
         "  - name: a1\n"
         "    depth_m: 500\n"
         "    speed_mps: 1.0\n"
         "    path: {straight: {heading_deg: 0}}\n"
         "    sensors:\n" +
         sensors + "      dvl: {" + dvl +
         "}\n"
         "estimators:\n"
         "  ekf: {enabled: false}\n"
         "  pf: {enabled: false}\n";
}

// DR estimate and truth at the last evaluation instant.
std::pair<Eigen::Vector2d, Eigen::Vector2d> final_dr(const Mission& m) {
  const MissionResult r = run_mission(m, 1);
  for (const auto& s : r.series)
    if (s.estimator == "dr") return {s.samples.back().est_m, s.samples.back().truth_m};
  ADD_FAILURE() << "no dr series";
  return {};
}

TEST(SoundSpeedProfile, harmonic_mean_of_a_two_layer_profile_is_the_hand_computed_one) {
  // 0-100 m: 1500 m/s; 100-200 m: linear to 1450 m/s. Integral of 1/c over 0-200 m:
  // 100/1500 + (100/50) ln(1500/1450) s, so c_eff = 200 / that = 1487.32313569945 m/s.
  const SoundSpeedProfile p({{0.0, 1500.0}, {100.0, 1500.0}, {200.0, 1450.0}});
  EXPECT_NEAR(p.effective_mps(0.0, 200.0), 1487.3231356994534, 1e-9);
  EXPECT_NEAR(p.effective_mps(200.0, 0.0), 1487.3231356994534, 1e-9);  // either direction
  // 50-150 m: 50/1500 + (50/25) ln(1500/1475) s over 100 m.
  EXPECT_NEAR(p.effective_mps(50.0, 150.0), 1493.7061950216123, 1e-9);
  EXPECT_DOUBLE_EQ(p.effective_mps(150.0, 150.0), 1475.0);  // equal depths: c there
  EXPECT_DOUBLE_EQ(p.effective_mps(300.0, 400.0), 1450.0);  // constant beyond the last point
  EXPECT_DOUBLE_EQ(p.c_at(-5.0), 1500.0);
}

TEST(SoundSpeedProfile, mean_slowness_agrees_with_quadrature_on_the_shipped_profile) {
  const SoundSpeedProfile p = load_profile_csv(SBNAV_SOURCE_DIR "/missions/profiles/fig6_like.csv");
  const double a = 1.0, b = 500.0;
  const int n = 200000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += 1.0 / p.c_at(a + (i + 0.5) * (b - a) / n);
  EXPECT_NEAR(p.mean_slowness(a, b), sum / n, 1e-12);
  EXPECT_NEAR(p.effective_mps(a, b), 1487.0, 1.0);
  EXPECT_DOUBLE_EQ(p.c_at(0.0), 1520.0);
}

TEST(SoundSpeedProfile, csv_errors_name_the_file_line_and_key) {
  EXPECT_EQ(profile_error("depth_m,c_mps\n0,1500\n10,1490\n10,1480\n"),
            "p.csv:4: 'depth_m': depths must increase: 10 after 10");
  EXPECT_EQ(profile_error("# comment\n0,1500\n5,1490\n3,1480\n"),
            "p.csv:4: 'depth_m': depths must increase: 3 after 5");
  EXPECT_EQ(profile_error("depth_m,c_mps\n0,1500\n10,-1490\n"),
            "p.csv:3: 'c_mps': a sound speed must be positive, got -1490");
  EXPECT_EQ(profile_error("depth_m,c_mps\n0,1500\n10,nan\n"),
            "p.csv:3: 'c_mps': NaN is not a sound speed");
  EXPECT_EQ(profile_error("0,1500\nNaN,1490\n"), "p.csv:2: 'depth_m': NaN is not a depth");
  EXPECT_EQ(profile_error("0,1500\n10,fast\n"), "p.csv:2: 'c_mps': not a number: 'fast'");
  EXPECT_EQ(profile_error("0,1500\n10,1490,3\n"),
            "p.csv:2: expected two fields 'depth_m,c_mps', got '10,1490,3'");
  EXPECT_EQ(profile_error("0,1500\n10,2500\n"),
            "p.csv:2: 'c_mps': 2500 m/s is outside sea water's [1300, 1800] m/s");
  EXPECT_EQ(profile_error("# nothing\n"), "p.csv:1: no 'depth_m,c_mps' rows");
}

TEST(SoundSpeedProfile, a_mission_names_its_bad_profile_file_line_and_key) {
  const fs::path d = temp_dir("profile");
  std::ofstream(d / "bad.csv") << "depth_m,c_mps\n0,1520\n50,1500\n40,1490\n";
  const std::string yaml = drift_mission("", "");
  std::string m = yaml;
  m.replace(m.find("acoustic: {cycle_s: 50}"), 23,
            "acoustic:\n  cycle_s: 50\n  sound_speed_profile: bad.csv");
  std::ofstream(d / "m.yaml") << m;
  try {
    load_mission((d / "m.yaml").string());
    FAIL();
  } catch (const MissionError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((d / "m.yaml").string() + ":5:24: 'acoustic.sound_speed_profile': "),
              std::string::npos)
        << what;
    EXPECT_NE(what.find((d / "bad.csv").string() + ":4: 'depth_m': depths must increase"),
              std::string::npos)
        << what;
  }
  // Inline: the entry's key and line.
  m = yaml;
  m.replace(m.find("acoustic: {cycle_s: 50}"), 23,
            "acoustic:\n  cycle_s: 50\n  sound_speed_profile:\n    - {depth_m: 0, c_mps: 1500}\n"
            "    - {depth_m: 10, c_mps: -3}\n");
  EXPECT_EQ(error_of(m).rfind("m.yaml:7:28: ", 0), 0u) << error_of(m);
  EXPECT_NE(error_of(m).find("'acoustic.sound_speed_profile[1].c_mps': a sound speed must be "
                             "positive"),
            std::string::npos)
      << error_of(m);
  m = yaml;
  m.replace(m.find("acoustic: {cycle_s: 50}"), 23,
            "acoustic:\n  cycle_s: 50\n  sound_speed_profile:\n    - {depth_m: 0, c_mps: 1500}\n"
            "    - {depth_m: .nan, c_mps: 1490}\n");
  EXPECT_NE(error_of(m).find("m.yaml:7:17: 'acoustic.sound_speed_profile[1].depth_m': NaN"),
            std::string::npos)
      << error_of(m);
  m = yaml;
  m.replace(m.find("acoustic: {cycle_s: 50}"), 23,
            "acoustic:\n  cycle_s: 50\n  sound_speed_profile: none.csv\n");
  EXPECT_NE(error_of(m).find("'acoustic.sound_speed_profile': none.csv: cannot open"),
            std::string::npos)
      << error_of(m);
  fs::remove_all(d);
}

TEST(MissionLoader, a_current_faster_than_the_auv_is_an_error_naming_line_and_key) {
  const std::string e = error_of(drift_mission("current: {north_mps: 0.6, east_mps: 0.8}\n", ""));
  EXPECT_EQ(e,
            "m.yaml:4:10: 'current': a current of 1 m/s (mean + 3 sigma) is not slower than a1's "
            "speed of 1 m/s");
  const std::string gm = error_of(
      drift_mission("current:\n  east_mps: 0.5\n  drift: {sigma_mps: 0.2, tau_s: 600}\n", ""));
  EXPECT_NE(gm.find("m.yaml:5:3: 'current': a current of 1.1 m/s"), std::string::npos) << gm;
  EXPECT_EQ(error_of(drift_mission("current: {east_mps: 0.2}\n", "")), "");
}

TEST(MissionLoader, a_dvl_scale_factor_outside_half_to_one_and_a_half_is_an_error) {
  for (const std::string v : {"0.5", "1.5", "2", "0.2"}) {
    const std::string e = error_of(drift_mission("", "scale_factor: " + v));
    EXPECT_EQ(e,
              "m.yaml:10:27: 'auvs[0].sensors.dvl.scale_factor': must be in (0.5, 1.5), got " + v)
        << e;
  }
  EXPECT_NE(error_of(drift_mission("", "scale_factor: -1")).find("scale_factor"),
            std::string::npos);
  EXPECT_EQ(error_of(drift_mission("", "scale_factor: 1.01")), "");
}

TEST(MissionLoader, realism_options_reject_unknown_keys_and_incomplete_settings) {
  EXPECT_NE(
      error_of(drift_mission("", "scale: 1.01")).find("'auvs[0].sensors.dvl.scale': unknown key"),
      std::string::npos);
  EXPECT_NE(
      error_of(drift_mission("current: {east: 0.2}\n", "")).find("'current.east': unknown key"),
      std::string::npos);
  EXPECT_NE(
      error_of(drift_mission("", "track: altitude")).find("needs the mission's seabed_depth_m"),
      std::string::npos);
  EXPECT_NE(error_of(drift_mission("", "track: schedule")).find("'auvs[0].sensors.dvl.schedule'"),
            std::string::npos);
  EXPECT_NE(error_of(drift_mission("", "track: schedule, schedule: [{t_s: 10, track: water}]"))
                .find("the first entry must be at t_s 0"),
            std::string::npos);
  EXPECT_NE(error_of(drift_mission("", "", "      heading_bias_drift: {sigma_deg: 1}\n"))
                .find("'auvs[0].sensors.heading_bias_drift.tau_s': required key is missing"),
            std::string::npos);
  std::string both = drift_mission("", "");
  both.replace(both.find("acoustic: {cycle_s: 50}"), 23,
               "acoustic: {cycle_s: 50, sound_speed_true_mps: 1490, sound_speed_profile: "
               "[{depth_m: 0, c_mps: 1500}]}");
  EXPECT_NE(error_of(both).find("not both"), std::string::npos) << error_of(both);
}

TEST(WaterCurrent, water_track_dr_drifts_by_current_times_time_and_the_auv_with_it) {
  // Water-track is blind to the current; the AUV steers by its DR, so it believes it is on
  // track while the water carries it east.
  const Mission m =
      parse_mission(drift_mission("current: {east_mps: 0.2}\n", "track: water"), "m.yaml");
  EXPECT_EQ(m.auvs[0].guidance, Guidance::kDr);
  const auto [dr, truth] = final_dr(m);
  EXPECT_NEAR(truth.y() - dr.y(), 0.2 * 1000.0, 1e-6);
  EXPECT_NEAR(truth.x() - dr.x(), 0.0, 1e-6);
  EXPECT_NEAR(dr.y(), 0.0, 1e-9);
}

TEST(WaterCurrent, bottom_track_dr_sees_the_current_and_the_auv_holds_its_track) {
  const Mission m =
      parse_mission(drift_mission("current: {east_mps: 0.2}\n", "track: bottom"), "m.yaml");
  const auto [dr, truth] = final_dr(m);
  EXPECT_LT((truth - dr).norm(), 0.05);
  // It crabs into the current within seconds: the track stays within a metre of the plan, and
  // it makes good sqrt(1 - 0.2^2) m/s.
  EXPECT_LT(std::fabs(truth.y()), 1.0);
  EXPECT_NEAR(truth.x(), 1000.0 * std::sqrt(1.0 - 0.04), 2.0);
}

TEST(WaterCurrent, steered_by_the_truth_the_auv_still_moves_with_the_water) {
  std::string yaml = drift_mission("current: {east_mps: 0.2}\n", "track: water");
  yaml.insert(yaml.find("    sensors:"), "    guidance: truth\n");
  const Mission m = parse_mission(yaml, "m.yaml");
  EXPECT_EQ(m.auvs[0].guidance, Guidance::kTruth);
  const auto [dr, truth] = final_dr(m);
  // Heading on the waypoint 10^7 m north, carried east: DR misses the whole drift.
  EXPECT_NEAR(truth.y() - dr.y(), 200.0, 1e-3);
}

TEST(WaterCurrent, gauss_markov_current_has_its_mean_and_sigma) {
  CurrentSpec spec;
  spec.enabled = true;
  spec.mean_mps = {0.1, -0.2};
  spec.drift = {0.05, 600.0};
  WaterCurrent c(spec, 7);
  const int n = 2'000'000;  // 10 s steps: 33 000 time constants
  double sn = 0, se = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    c.step(10.0);
    const Eigen::Vector2d v = c.velocity_mps();
    sn += v.x(), se += v.y(), sn2 += (v.x() - 0.1) * (v.x() - 0.1);
  }
  EXPECT_NEAR(sn / n, 0.1, 0.003);
  EXPECT_NEAR(se / n, -0.2, 0.003);
  EXPECT_NEAR(std::sqrt(sn2 / n), 0.05, 0.005);
}

TEST(Dvl, scale_factor_shows_in_the_dr_distance) {
  const Mission m = parse_mission(drift_mission("", "scale_factor: 1.01"), "m.yaml");
  const auto [dr, truth] = final_dr(m);
  EXPECT_NEAR(dr.x(), 1.01 * truth.x(), 1e-6);
  EXPECT_NEAR(truth.x(), 1000.0, 1e-6);
}

TEST(Dvl, track_switches_by_altitude_and_by_time_table) {
  AuvSensors s;
  s.dvl.switching = DvlSpec::Switching::kAltitude;
  s.dvl.seabed_depth_m = 700.0;
  s.dvl.bottom_lock_range_m = 200.0;
  DrSensorModel alt(s, 1, "a");
  AuvState truth;
  truth.speed_mps = 1.0;
  truth.current_mps = {0.0, 0.3};
  truth.depth_m = 500.0;  // altitude 200 m: not below the lock range
  const auto w = alt.sample(0, truth);
  EXPECT_EQ(alt.last_track(), DvlTrack::kWater);
  EXPECT_DOUBLE_EQ(w.speed_mps, 1.0);
  EXPECT_DOUBLE_EQ(w.heading_rad, 0.0);
  truth.depth_m = 501.0;
  const auto b = alt.sample(100'000'000, truth);
  EXPECT_EQ(alt.last_track(), DvlTrack::kBottom);
  EXPECT_NEAR(b.speed_mps, std::hypot(1.0, 0.3), 1e-12);  // over ground
  EXPECT_NEAR(b.heading_rad, std::atan2(0.3, 1.0), 1e-12);

  AuvSensors t;
  t.dvl.switching = DvlSpec::Switching::kSchedule;
  t.dvl.schedule = {{0, DvlTrack::kWater}, {1800 * sbnav::kNsPerS, DvlTrack::kBottom}};
  DrSensorModel table(t, 1, "a");
  table.sample(1799 * sbnav::kNsPerS, truth);
  EXPECT_EQ(table.last_track(), DvlTrack::kWater);
  table.sample(1800 * sbnav::kNsPerS, truth);
  EXPECT_EQ(table.last_track(), DvlTrack::kBottom);
}

TEST(HeadingBias, gauss_markov_drift_has_the_stationary_sigma_and_correlation_time) {
  AuvSensors s;
  s.heading_bias_rad = deg_to_rad(0.1);
  s.heading_bias_drift = {deg_to_rad(1.5), 3600.0};
  DrSensorModel m(s, 3, "a");
  AuvState truth;
  truth.speed_mps = 1.0;
  // 10^6 samples 10 s apart: 2 800 time constants, so the sample sigma is within ~2 %.
  const int n = 1'000'000;
  const std::int64_t dt_ns = 10 * sbnav::kNsPerS;
  double sum = 0, sum2 = 0, lag = 0;
  const int lag_steps = 360;  // one time constant
  std::vector<double> hist(lag_steps, 0.0);
  for (int i = 0; i < n; ++i) {
    const double b = m.sample(i * dt_ns, truth).heading_rad - deg_to_rad(0.1);
    sum += b, sum2 += b * b;
    if (i >= lag_steps) lag += b * hist[i % lag_steps];
    hist[i % lag_steps] = b;
  }
  const double var = sum2 / n - (sum / n) * (sum / n);
  EXPECT_NEAR(std::sqrt(var), deg_to_rad(1.5), 0.1 * deg_to_rad(1.5));
  EXPECT_NEAR(sum / n, 0.0, 0.15 * deg_to_rad(1.5));
  // Autocorrelation at one tau: e^-1.
  EXPECT_NEAR(lag / (n - lag_steps) / var, std::exp(-1.0), 0.1);
}

TEST(SoundSpeed, travel_time_follows_the_profile_and_the_range_uses_the_assumed_speed) {
  AcousticSpec spec;
  spec.noise.fraction = 0.0;
  spec.noise.abs_sigma_m = 0.0;
  spec.sound_speed_profile = SoundSpeedProfile({{0.0, 1500.0}, {100.0, 1500.0}, {200.0, 1450.0}});
  spec.sound_speed_assumed_mps = 1500.0;
  AcousticChannel ch(spec, 1, "b/a");
  AuvState auv;
  auv.xy_m = {300.0, 0.0};
  auv.depth_m = 200.0;
  const Eigen::Vector3d beacon(0.0, 0.0, 0.0);
  const auto out = ch.ping(0, beacon, beacon, auv, 0);
  const double slant = std::hypot(300.0, 200.0);
  EXPECT_NEAR(out.travel_time_s, slant / 1487.3231356994534, 1e-12);
  EXPECT_NEAR(out.obs->range_m, 1500.0 * slant / 1487.3231356994534, 1e-9);
}

TEST(NewMissions, the_four_realism_missions_load_and_run_in_one_process) {
  for (const std::string name : {"current_drift", "dvl_scale", "sound_speed", "compass_bias"}) {
    const Mission m = load_mission(SBNAV_SOURCE_DIR "/missions/" + name + ".yaml");
    const MissionResult r = run_mission(m, 1);
    // dr, ekf, pf, ekf_aug, pf_aug; sound_speed also ekf_aug_ctd
    ASSERT_EQ(r.series.size(), name == "sound_speed" ? 6u : 5u) << name;
    for (const auto& s : r.series) {
      ASSERT_FALSE(s.samples.empty()) << name << " " << s.estimator;
      EXPECT_TRUE(s.samples.back().est_m.allFinite()) << name << " " << s.estimator;
    }
  }
  // current_drift: 30 min of water-track carry DR hundreds of metres off.
  const Mission m = load_mission(SBNAV_SOURCE_DIR "/missions/current_drift.yaml");
  const auto [dr, truth] = final_dr(m);
  EXPECT_GT((truth - dr).norm(), 300.0);
}

}  // namespace
