// Ranges corrected with a sound speed profile (sound_speed_correction.hpp): the correction
// itself against the simulator's travel times, the estimator configuration that asks for it,
// and profiles arriving during a mission (the SoundSpeedProfile topic) through the fusion.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "support/paper_bank.hpp"
#include "sbnav/common/yaml_schema.hpp"
#include "sbnav/estimator/aug_model.hpp"
#include "sbnav/estimator/estimator_set.hpp"
#include "sbnav/estimator/fusion.hpp"
#include "sbnav/estimator/sound_speed_correction.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/models.hpp"
#include "sbnav/sim/report.hpp"
#include "sbnav/sim/simulator.hpp"
#include "sbnav/sim/world.hpp"

namespace {
using namespace sbnav;

const std::string kMissions = SBNAV_SOURCE_DIR "/missions/";
const std::string kFig6 = kMissions + "profiles/fig6_like.csv";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// ---------------------------------------------------------------------------------------------
// The correction.

TEST(SoundSpeedCorrection, a_simulated_range_is_corrected_to_the_true_slant_range) {
  sim::AcousticSpec spec;
  spec.noise.fraction = 0.0;
  spec.noise.abs_sigma_m = 0.0;
  spec.sound_speed_profile = estimator::load_profile_csv(kFig6);
  spec.sound_speed_assumed_mps = 1500.0;
  sim::AcousticChannel ch(spec, 1, "b/a");
  sim::AuvState auv;
  auv.xy_m = {600.0, 150.0};
  auv.depth_m = 500.0;
  auv.speed_mps = 1.0;  // moving: the slant range at reception, as the simulator defines it
  auv.heading_rad = 0.3;
  const Eigen::Vector3d beacon(0.0, 500.0, 1.0);
  const auto out = ch.ping(0, beacon, beacon, auv, 0);
  ASSERT_TRUE(out.obs);
  const double measured = out.obs->range_m;
  ASSERT_GT(std::fabs(measured - out.true_slant_m), 5.0) << "the profile makes the range ~0.9 % long";

  estimator::SoundSpeedConfig c;
  c.assumed_mps = 1500.0;
  c.profile = std::make_shared<const estimator::SoundSpeedProfile>(estimator::load_profile_csv(kFig6));
  estimator::RangeObs obs = *out.obs;
  obs.sigma_m = 0.7;
  estimator::correct_for_sound_speed(c, nullptr, auv.depth_m, obs);
  EXPECT_NEAR(obs.range_m, out.true_slant_m, 1e-9 * out.true_slant_m);
  EXPECT_DOUBLE_EQ(obs.sigma_m, 0.7 * obs.range_m / measured) << "the sigma scales as the range";

  // A coarser cast (every other point): off by no more than its interpolation error, the
  // largest difference between the two c(z), relative to the slowest water.
  std::vector<estimator::SoundSpeedProfile::Point> coarse;
  const auto& fine = c.profile->points();
  double max_dc = 0.0;
  for (std::size_t i = 0; i < fine.size(); i += 2) coarse.push_back(fine[i]);
  if (coarse.back().depth_m != fine.back().depth_m) coarse.push_back(fine.back());
  const estimator::SoundSpeedProfile cast(coarse);
  for (double z = 0.0; z <= 600.0; z += 0.25)
    max_dc = std::max(max_dc, std::fabs(cast.c_at(z) - c.profile->c_at(z)));
  ASSERT_GT(max_dc, 0.1) << "the cast must differ for the test to mean something";
  c.profile = std::make_shared<const estimator::SoundSpeedProfile>(cast);
  estimator::RangeObs from_cast = *out.obs;
  estimator::correct_for_sound_speed(c, nullptr, auv.depth_m, from_cast);
  EXPECT_LE(std::fabs(from_cast.range_m - out.true_slant_m), out.true_slant_m * max_dc / 1480.0);
  EXPECT_NE(from_cast.range_m, obs.range_m);
}

TEST(SoundSpeedCorrection, the_topic_profile_wins_and_without_any_the_range_is_untouched) {
  estimator::SoundSpeedConfig c;
  c.assumed_mps = 1500.0;
  estimator::RangeObs obs;
  obs.range_m = 700.0;
  obs.sigma_m = 0.7;
  obs.beacon_m = {0.0, 0.0, 1.0};
  estimator::correct_for_sound_speed(c, nullptr, 500.0, obs);  // `ctd` before the first cast
  EXPECT_TRUE(same_bits(obs.range_m, 700.0));
  EXPECT_TRUE(same_bits(obs.sigma_m, 0.7));
  c.profile = std::make_shared<const estimator::SoundSpeedProfile>(
      estimator::SoundSpeedProfile({{0.0, 1500.0}, {1000.0, 1500.0}}));
  const estimator::SoundSpeedProfile cast({{0.0, 1470.0}, {1000.0, 1470.0}});
  estimator::correct_for_sound_speed(c, &cast, 500.0, obs);
  EXPECT_NEAR(obs.range_m, 700.0 * 1470.0 / 1500.0, 1e-9);
}

TEST(ProfileTimeline, a_profile_applies_from_its_stamp_and_bad_ones_are_refused) {
  estimator::ProfileTimeline t;
  EXPECT_EQ(t.at(0), nullptr);
  EXPECT_EQ(t.add(100, {0.0, 50.0}, {1500.0, 1490.0}), "");
  EXPECT_EQ(t.at(99), nullptr);
  ASSERT_NE(t.at(100), nullptr);
  EXPECT_EQ(t.at(100)->c_at(50.0), 1490.0);
  EXPECT_EQ(t.add(200, {0.0}, {1480.0}), "");
  EXPECT_EQ(t.at(199)->c_at(0.0), 1500.0);
  EXPECT_EQ(t.at(5000)->c_at(0.0), 1480.0);
  EXPECT_EQ(t.add(200, {0.0}, {1470.0}), "") << "the same stamp again replaces it";
  EXPECT_EQ(t.at(200)->c_at(0.0), 1470.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(t.add(300, {}, {}), "");
  EXPECT_NE(t.add(300, {0.0, 10.0}, {1500.0}).find("1 speeds"), std::string::npos);
  EXPECT_NE(t.add(300, {10.0, 5.0}, {1500.0, 1500.0}).find("increase"), std::string::npos);
  EXPECT_NE(t.add(300, {nan}, {1500.0}), "");
  EXPECT_NE(t.add(300, {0.0}, {nan}), "");
  EXPECT_NE(t.add(300, {0.0}, {2500.0}).find("1800"), std::string::npos);
  EXPECT_NE(t.add(300, {-5.0}, {1500.0}), "");
  EXPECT_EQ(t.at(5000)->c_at(0.0), 1470.0) << "nothing refused was taken";
}

// ---------------------------------------------------------------------------------------------
// Configuration.

// missions/sound_speed.yaml with other estimators; "test.yaml" beside it, so that relative
// files resolve as the shipped mission's.
std::string with_estimators(const std::string& estimators) {
  const std::string base = slurp(kMissions + "sound_speed.yaml");
  return base.substr(0, base.find("\nestimators:")) + "\nestimators:\n" + estimators;
}
sim::Mission parse(const std::string& estimators) {
  return sim::parse_mission(with_estimators(estimators), kMissions + "test.yaml");
}
// The 1-based line of the first line of `text`'s estimators containing `what`.
int line_of(const std::string& text, const std::string& what) {
  const auto at = text.find(what, text.find("\nestimators:\n"));
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

TEST(SoundSpeedConfig, an_entry_takes_a_file_a_list_or_ctd_and_the_others_take_nothing) {
  const sim::Mission m = parse(
      "  - {name: ekf, type: ekf}\n"
      "  - name: ekf_ctd\n"
      "    type: ekf\n"
      "    range_model: {sigma_m: 0.0, fraction: 0.001, sound_speed_assumed_mps: 1500,\n"
      "                  sound_speed_profile: profiles/fig6_like.csv}\n"
      "  - name: ekf_list\n"
      "    type: ekf\n"
      "    range_model:\n"
      "      fraction: 0.001\n"
      "      sound_speed_assumed_mps: 1490\n"
      "      sound_speed_profile: [{depth_m: 0, c_mps: 1510}, {depth_m: 100, c_mps: 1480}]\n"
      "  - name: pf_topic\n"
      "    type: pf\n"
      "    range_model: {fraction: 0.001, sound_speed_assumed_mps: 1500, sound_speed_profile: ctd}\n");
  ASSERT_EQ(m.estimators.size(), 4u);
  EXPECT_FALSE(m.estimators[0].sound_speed);
  ASSERT_TRUE(m.estimators[1].sound_speed);
  EXPECT_EQ(m.estimators[1].sound_speed->assumed_mps, 1500.0);
  const auto fig6 = estimator::load_profile_csv(kFig6).points();
  ASSERT_EQ(m.estimators[1].sound_speed->profile->points().size(), fig6.size());
  for (std::size_t i = 0; i < fig6.size(); ++i)
    EXPECT_EQ(m.estimators[1].sound_speed->profile->points()[i].c_mps, fig6[i].c_mps);
  ASSERT_TRUE(m.estimators[2].sound_speed);
  EXPECT_EQ(m.estimators[2].sound_speed->assumed_mps, 1490.0);
  EXPECT_EQ(m.estimators[2].sound_speed->profile->c_at(50.0), 1495.0);
  ASSERT_TRUE(m.estimators[3].sound_speed);
  EXPECT_EQ(m.estimators[3].sound_speed->profile, nullptr);
  // The bank gets them.
  const auto bank = sim::vehicle_estimators(m, m.auvs[0], 1, {"ekf", "ekf_ctd", "ekf_list", "pf_topic"}).bank();
  EXPECT_FALSE(bank.estimators[0].sound_speed);
  EXPECT_TRUE(bank.estimators[1].sound_speed);
}

TEST(SoundSpeedConfig, the_vehicle_file_written_for_a_run_carries_the_profile_bit_for_bit) {
  const sim::Mission m = parse(
      "  - name: ekf_ctd\n"
      "    type: ekf\n"
      "    range_model: {fraction: 0.001, sound_speed_assumed_mps: 1500, sound_speed_profile: profiles/fig6_like.csv}\n");
  const auto v = sim::vehicle_estimators(m, m.auvs[0], 1, {"ekf_ctd"});
  // Read from another folder than the mission's: the file cannot name the CSV.
  const estimator::VehicleEstimators back =
      estimator::parse_vehicle_estimators(sim::vehicle_estimators_yaml(m, v), "/nonexistent/auv1.yaml");
  ASSERT_TRUE(back.estimators[0].sound_speed);
  const auto& a = m.estimators[0].sound_speed->profile->points();
  const auto& b = back.estimators[0].sound_speed->profile->points();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(same_bits(a[i].depth_m, b[i].depth_m));
    EXPECT_TRUE(same_bits(a[i].c_mps, b[i].c_mps));
  }
  EXPECT_EQ(back.estimators[0].sound_speed->assumed_mps, 1500.0);
}

void expect_error(const std::string& estimators, const std::string& line_has, const std::string& says) {
  const std::string text = with_estimators(estimators);
  try {
    sim::parse_mission(text, kMissions + "test.yaml");
    ADD_FAILURE() << "accepted:\n" << estimators;
  } catch (const sim::MissionError& e) {
    const std::string where = kMissions + "test.yaml:" + std::to_string(line_of(text, line_has)) + ":";
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what() << "\nwant " << where;
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
  }
}

TEST(SoundSpeedConfig, errors_name_the_file_line_and_key) {
  expect_error("  - name: ekf\n    range_model:\n      fraction: 0.001\n      sound_speed_profile: ctd\n",
               "fraction: 0.001", "sound_speed_assumed_mps");
  expect_error("  - name: ekf\n    range_model:\n      fraction: 0.001\n      sound_speed_assumed_mps: 1500\n",
               "sound_speed_assumed_mps: 1500", "needs a sound_speed_profile");
  expect_error("  - name: ekf\n    range_model:\n      sound_speed_assumed_mps: 1500\n"
               "      sound_speed_profile: profiles/nonexistent.csv\n",
               "nonexistent.csv", "profiles/nonexistent.csv");
  expect_error("  - name: ekf\n    range_model:\n      sound_speed_assumed_mps: 1500\n"
               "      sound_speed_profile:\n        - {depth_m: 10, c_mps: 1500}\n        - {depth_m: 5, c_mps: 1500}\n",
               "depth_m: 5", "depths must increase");
  expect_error("  - name: ekf\n    range_model:\n      sound_speed_assumed_mps: 150\n"
               "      sound_speed_profile: ctd\n",
               "assumed_mps: 150", "sound_speed_assumed_mps");
  expect_error("  - name: ekf\n    range_model:\n      sound_speed_assumed_mps: 1500\n"
               "      sound_speed_profile: 7\n",
               "profile: 7", "sound_speed_profile");
}

TEST(SoundSpeedConfig, a_vehicle_files_shared_range_model_takes_no_profile) {
  try {
    estimator::parse_vehicle_estimators(
        "output_period_s: 5\nprior: {x_m: 0, y_m: 0}\n"
        "range_model: {fraction: 0.001, sound_speed_assumed_mps: 1500, sound_speed_profile: ctd}\n"
        "estimators: [{name: ekf}]\n",
        "auv1.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const estimator::VehicleConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("auv1.yaml:3:"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// In the simulator: the paper's EKF given the mission's own profile navigates as on paper_sim.

TEST(SoundSpeedInSim, the_paper_ekf_given_the_profile_loses_the_range_bias) {
  sim::Mission m = parse(
      "  - name: ekf\n"
      "    type: ekf\n"
      "    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.025, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.25, random_walk_m2ps: 0.0}\n"
      "    range_model: {sigma_m: 0.0, fraction: 0.001}\n"
      "    gate_nis: 25\n"
      "  - name: ekf_ssp\n"
      "    type: ekf\n"
      "    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.025, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.25, random_walk_m2ps: 0.0}\n"
      "    range_model: {sigma_m: 0.0, fraction: 0.001, sound_speed_assumed_mps: 1500, sound_speed_profile: profiles/fig6_like.csv}\n"
      "    gate_nis: 25\n");
  m.duration_ns = 7200LL * 1'000'000'000;
  const sim::MissionResult r = sim::run_mission(m, 1);
  std::map<std::string, double> rms;
  for (const auto& s : r.series) rms[s.estimator] = sim::error_stats(s, m.acoustic.cycle_ns).rms_m;
  EXPECT_GT(rms["ekf"], 5.0) << "without the profile every range is ~6 m long";
  EXPECT_LT(rms["ekf_ssp"], 2.5);
}

// ---------------------------------------------------------------------------------------------
// Profiles from the topic, through the fusion: from their stamp on, whenever they arrive.

constexpr std::int64_t kSec = 1'000'000'000;
constexpr std::int64_t kDt = kSec / 10;
constexpr std::int64_t kCycle = 50 * kSec;
constexpr double kTrueC = 1490.0, kDepth = 500.0;
const Eigen::Vector3d kBeacon(0.0, 400.0, 1.0);

using Log = std::map<std::pair<std::string, std::int64_t>, estimator::Estimate>;

struct Drive {
  Log estimates;
  estimator::BankCounters counters;
};

// An AUV going north at 1 m/s for an hour; a range every 50 s, converted with 1500 m/s through
// water of 1490 m/s. `hook(fusion, t)` runs after the DR sample of every instant t.
Drive drive(const std::function<void(estimator::FusionEstimator&, std::int64_t)>& hook) {
  test::PaperBank pb;
  pb.dr_model.speed_bias_sigma_mps = 0.0;
  pb.dr_model.heading_bias_sigma_rad = 0.0;
  pb.pf_config.particles = 300;
  estimator::BankConfig bank = pb;
  for (auto& e : bank.estimators) {
    if (e.name == "dr") continue;
    estimator::SoundSpeedConfig c;
    c.assumed_mps = 1500.0;  // `ctd`: no profile until the topic brings one
    e.sound_speed = c;
  }
  estimator::FusionConfig fc;
  fc.output_period_ns = 10 * kSec;
  estimator::FusionEstimator f(bank, fc);
  Drive run;
  auto take = [&] {
    for (auto& e : f.take_ready()) run.estimates[{e.estimator, e.stamp_ns}] = e;
  };
  estimator::RangeInput sched;
  sched.status = estimator::RangeInput::Status::kSchedule;
  sched.next_ping_ns = kCycle - kSec;
  f.on_range(sched);
  for (std::int64_t t = 0; t <= 3600 * kSec; t += kDt) {
    const double north = 1.0 * static_cast<double>(t) / kSec;
    f.on_velocity(t, 1.0, true);
    f.on_attitude(t, 0.0);
    f.on_depth(t, kDepth);
    hook(f, t);
    if (t > 0 && t % kCycle == 0) {
      estimator::RangeInput r;
      r.transmit_ns = t - kSec;
      r.next_ping_ns = t + kCycle - kSec;
      r.obs.stamp_ns = t;
      r.obs.beacon_m = kBeacon;
      const double slant = (Eigen::Vector3d(north, 0.0, kDepth) - kBeacon).norm();
      r.obs.range_m = slant * 1500.0 / kTrueC;
      f.on_range(r);
    }
    take();
  }
  run.counters = f.bank().counters();
  return run;
}

const std::vector<double> kCastDepth = {0.0, 1000.0}, kCastC = {kTrueC, kTrueC};
constexpr std::int64_t kCastStamp = 1800 * kSec;  // a cycle instant: its range is corrected

bool identical(const estimator::Estimate& a, const estimator::Estimate& b) {
  return a.x_m == b.x_m && a.p_m2 == b.p_m2 && a.ranges_accepted == b.ranges_accepted &&
         same_bits(a.last_range_innovation_m, b.last_range_innovation_m);
}

TEST(SoundSpeedTopic, a_cast_mid_run_changes_the_estimates_from_its_stamp_on_whenever_it_arrived) {
  const Drive none = drive([](estimator::FusionEstimator&, std::int64_t) {});
  const Drive early = drive([](estimator::FusionEstimator& f, std::int64_t t) {
    if (t == 0) {
      EXPECT_EQ(f.on_sound_speed(kCastStamp, kCastDepth, kCastC), "");
    }
  });
  const Drive just_in_time = drive([](estimator::FusionEstimator& f, std::int64_t t) {
    if (t == kCastStamp) {
      EXPECT_EQ(f.on_sound_speed(kCastStamp, kCastDepth, kCastC), "");
    }
  });
  ASSERT_EQ(none.estimates.size(), early.estimates.size());
  ASSERT_EQ(early.estimates.size(), just_in_time.estimates.size());
  EXPECT_EQ(early.counters.sound_speed_profiles, 1u);
  EXPECT_EQ(early.counters.sound_speed_late, 0u);
  EXPECT_EQ(just_in_time.counters.sound_speed_late, 0u);
  std::size_t changed = 0;
  for (const auto& [key, e] : early.estimates) {
    const auto& [name, t] = key;
    EXPECT_TRUE(identical(e, just_in_time.estimates.at(key))) << name << " at " << t;
    if (name == "dr" || t < kCastStamp) {
      EXPECT_TRUE(identical(e, none.estimates.at(key))) << name << " at " << t << ": before the cast";
    } else if (!identical(e, none.estimates.at(key))) {
      ++changed;
    }
  }
  EXPECT_EQ(changed, 2u * (3600 - 1800) / 10 + 2) << "ekf and pf, every instant from the cast on";
  // The ranges are right from the cast on: the filters get closer to the truth.
  const auto err = [](const Drive& r, const std::string& name) {
    const auto& e = r.estimates.at({name, 3600 * kSec});
    return (e.x_m - Eigen::Vector2d(3600.0, 0.0)).norm();
  };
  EXPECT_LT(err(early, "ekf"), 0.5 * err(none, "ekf"));
}

TEST(SoundSpeedTopic, a_late_cast_is_counted_and_bad_casts_are_refused_counted_and_change_nothing) {
  const Drive none = drive([](estimator::FusionEstimator&, std::int64_t) {});
  const Drive late = drive([](estimator::FusionEstimator& f, std::int64_t t) {
    if (t == kCastStamp + 2 * kCycle) f.on_sound_speed(kCastStamp, kCastDepth, kCastC);
  });
  EXPECT_EQ(late.counters.sound_speed_late, 1u);
  EXPECT_EQ(late.counters.sound_speed_profiles, 1u);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Drive bad = drive([&](estimator::FusionEstimator& f, std::int64_t t) {
    if (t != 600 * kSec) return;
    EXPECT_NE(f.on_sound_speed(0, {}, {}), "");
    EXPECT_NE(f.on_sound_speed(0, {0.0, 10.0}, {1500.0}), "");
    EXPECT_NE(f.on_sound_speed(0, {10.0, 0.0}, {1500.0, 1500.0}), "");
    EXPECT_NE(f.on_sound_speed(0, {0.0}, {nan}), "");
    EXPECT_NE(f.on_sound_speed(0, {0.0}, {3000.0}), "");
  });
  EXPECT_EQ(bad.counters.sound_speed_rejected, 5u);
  EXPECT_EQ(bad.counters.sound_speed_profiles, 0u);
  for (const auto& [key, e] : none.estimates)
    EXPECT_TRUE(identical(e, bad.estimates.at(key))) << key.first << " at " << key.second;
}

}  // namespace

namespace {

// The documented example: with a profile, the range-scale state starts at 1 with a small sigma.
TEST(SoundSpeedConfig, the_example_gives_the_range_scale_state_1_and_a_small_sigma_with_a_profile) {
  const std::string path = SBNAV_SOURCE_DIR "/tests/data/estimators/sound_speed_ctd_auv1.yaml";
  const YAML::Node root = YAML::LoadFile(path);
  int with_profile = 0, with_scale = 0;
  for (const auto& e : root["estimators"]) {
    yaml::Section entry(e, "estimators." + e["name"].Scalar(), &path);
    yaml::Section r = entry.section("range_model");
    const auto ss = estimator::read_sound_speed(r);
    ASSERT_TRUE(ss) << e["name"].Scalar();
    EXPECT_EQ(ss->assumed_mps, 1500.0);
    if (ss->profile) {
      ++with_profile;
      EXPECT_EQ(ss->profile->points().size(), estimator::load_profile_csv(kFig6).points().size());
    }
    if (!e["states"]) continue;
    const estimator::AugModelConfig aug = estimator::read_aug_model(entry, estimator::DrErrorModel{});
    ASSERT_TRUE(aug.range_scale.enabled);
    EXPECT_EQ(aug.range_scale.initial, 1.0);
    EXPECT_GT(aug.range_scale.sigma, 0.0);
    EXPECT_LE(aug.range_scale.sigma, 0.001) << "a profile leaves only its own error";
    ++with_scale;
  }
  EXPECT_EQ(with_profile, 1);
  EXPECT_EQ(with_scale, 1);
}

}  // namespace
