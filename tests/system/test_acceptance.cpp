#include <gtest/gtest.h>

#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/report.hpp"
#include "sbnav/sim/simulator.hpp"
#include "sbnav/sim/sweep.hpp"

namespace {
using namespace sbnav::sim;

// The numbers the navigation-core issue asks for, over 20 seeds of the shipped missions.
nlohmann::json sweep(const std::string& name, int runs) {
  const Mission m = load_mission(std::string(SBNAV_SOURCE_DIR "/missions/") + name + ".yaml");
  std::vector<std::uint64_t> seeds;
  for (int i = 1; i <= runs; ++i) seeds.push_back(static_cast<std::uint64_t>(i));
  return sweep_json(m, run_sweep(m, seeds, 2));
}

TEST(Acceptance, paper_sim_dr_drifts_about_146_m_in_4_h_and_both_filters_stay_within_3_m) {
  const auto j = sweep("paper_sim", 20);
  const auto& s = j["stats"]["auv1"];
  // The biases alone give sqrt((0.01 * 14400)^2 + (14400 * tan 0.1 deg)^2) = 146.2 m.
  EXPECT_GE(s["dr"]["at_s"]["14400"]["min"].get<double>(), 135.0);
  EXPECT_LE(s["dr"]["at_s"]["14400"]["max"].get<double>(), 160.0);
  EXPECT_LE(s["ekf"]["rms_m"]["median"].get<double>(), 3.0);
  EXPECT_LE(s["pf"]["rms_m"]["median"].get<double>(), 3.0);
}

TEST(Acceptance, novik_bay_dr_ends_41_m_off_and_the_filters_within_2_5_and_1_5_m) {
  const auto j = sweep("novik_bay_2014", 20);
  const auto& s = j["stats"]["auv1"];
  for (const auto& p : j["per_seed"]) {
    const double dr = p["vehicles"]["auv1"]["dr"]["final_m"].get<double>();
    EXPECT_NEAR(dr, 41.0, 4.0) << "seed " << p["seed"];
  }
  EXPECT_LE(s["ekf"]["final_m"]["median"].get<double>(), 2.5);
  EXPECT_LE(s["pf"]["final_m"]["median"].get<double>(), 1.5);
}

TEST(Acceptance, unknown_start_pf_converges_below_10_m_within_10_cycles) {
  const Mission m = load_mission(SBNAV_SOURCE_DIR "/missions/unknown_start.yaml");
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const auto r = run_mission(m, seed);
    for (const auto& s : r.series) {
      if (s.estimator != "pf") continue;
      ASSERT_GE(s.samples.size(), 10u);
      // Sample k is taken at the start of cycle k + 1, after k ranges.
      const auto& tenth = s.samples[10];
      EXPECT_LT((tenth.est_m - tenth.truth_m).norm(), 10.0) << "seed " << seed;
      const double initial = (s.samples[0].est_m - s.samples[0].truth_m).norm();
      EXPECT_GT(initial, 0.0);
    }
  }
}

// The robustness issue's faulty channel: 15 % lost, 5 % multipath (+5..+100 m), a 10-minute
// blackout at 3 h. The filters must keep within 1.5 x their clean RMS and recover after the
// blackout.
TEST(Acceptance, faulty_channel_costs_at_most_half_again_the_clean_rms_and_recovers_after_blackout) {
  const auto faulty = sweep("faulty_channel", 20);
  const auto clean = sweep("paper_sim", 20);
  for (const std::string e : {"ekf", "pf"}) {
    const double f = faulty["stats"]["auv1"][e]["rms_m"]["median"].get<double>();
    const double c = clean["stats"]["auv1"][e]["rms_m"]["median"].get<double>();
    EXPECT_LE(f, 1.5 * c) << e;
  }
  std::uint64_t gated = 0;
  for (const auto& p : faulty["per_seed"]) {
    for (const auto& w : p["worlds"]) {
      EXPECT_GT(w["acoustic"]["multipath"].get<int>(), 0);
      EXPECT_GT(w["acoustic"]["blackout"].get<int>(), 0);
      if (w["estimator"]["rejected"].contains("ekf"))
        gated += w["estimator"]["rejected"]["ekf"].value("gate", 0ULL);
    }
  }
  EXPECT_GT(gated, 0u);  // the EKF's gate did reject outliers
  const Mission m = load_mission(SBNAV_SOURCE_DIR "/missions/faulty_channel.yaml");
  const std::int64_t end_ns = 11400LL * 1'000'000'000LL;  // blackout end
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto r = run_mission(m, seed);
    for (const auto& s : r.series) {
      if (s.estimator == "dr") continue;
      std::int64_t back = -1;
      for (const auto& x : s.samples) {
        if (x.t_ns > end_ns && (x.est_m - x.truth_m).norm() < 5.0) {
          back = x.t_ns;
          break;
        }
      }
      ASSERT_GT(back, 0) << s.estimator << " seed " << seed << " never back under 5 m";
      EXPECT_LE(back - end_ns, 10 * m.acoustic.cycle_ns) << s.estimator << " seed " << seed;
    }
  }
}

TEST(Acceptance, multi_auv_each_vehicle_is_navigated_by_the_shared_beacon) {
  const auto j = sweep("multi_auv", 4);
  for (const auto& [vehicle, ests] : j["stats"].items()) {
    EXPECT_GT(ests["dr"]["final_m"]["median"].get<double>(), 10.0) << vehicle;
    EXPECT_LT(ests["ekf"]["rms_m"]["median"].get<double>(), 5.0) << vehicle;
    EXPECT_LT(ests["pf"]["rms_m"]["median"].get<double>(), 5.0) << vehicle;
  }
  EXPECT_EQ(j["stats"].size(), 3u);
}

}  // namespace
