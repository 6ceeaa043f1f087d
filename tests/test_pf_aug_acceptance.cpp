// pf_aug over seeds: the numbers issue 17 asks of the augmented particle filter.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "pf_aug_world.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/sweep.hpp"

namespace {
using namespace sbnav;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// paper_sim with a pf_aug entry beside the paper's filters, the true sensor sigmas.
std::string paper_sim_with_pf_aug() {
  return read_text(SBNAV_SOURCE_DIR "/missions/paper_sim.yaml") + R"(
  - name: pf_aug
    type: pf_aug
    dr_model: {speed_sigma_mps: 0.05, speed_bias_sigma_mps: 0.01, heading_sigma_deg: 0.5, heading_bias_sigma_deg: 0.1, random_walk_m2ps: 0.0}
    range_model: {sigma_m: 0.0, fraction: 0.001}
    particles: 10000
    init: disc
    disc_radius_m: 2
)";
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

TEST(AcceptancePfAug, paper_sim_rms_at_most_0_8_m_and_consistent_over_20_seeds) {
  const sim::Mission m = sim::parse_mission(paper_sim_with_pf_aug(), "paper_sim_pf_aug.yaml");
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t s = 1; s <= 20; ++s) seeds.push_back(s);
  const auto j = sim::sweep_json(m, sim::run_sweep(m, seeds, 2));
  const auto& s = j["stats"]["auv1"]["pf_aug"];
  EXPECT_LE(s["rms_m"]["median"].get<double>(), 0.8);
  std::vector<double> in95;
  for (const auto& p : j["per_seed"])
    in95.push_back(p["vehicles"]["auv1"]["pf_aug"]["inside_95_fraction"].get<double>());
  EXPECT_GE(median(in95), 0.92);
  EXPECT_LE(median(in95), 0.98);
}

TEST(AcceptancePfAug, final_biases_within_3_sigma_of_the_truth_in_90_percent_of_seeds) {
  int speed_ok = 0, heading_ok = 0;
  std::vector<double> speed_sigma, heading_sigma;
  const int seeds = 20;
  for (int seed = 1; seed <= seeds; ++seed) {
    test::AugWorld w;
    w.seed = static_cast<std::uint64_t>(seed);
    const auto r = test::run_aug_world(
        test::pf_aug_config("{particles: 10000}", 100 + static_cast<std::uint64_t>(seed)), w);
    for (const auto& e : r.last.extra) {
      if (e.name == "speed_bias_mps") {
        speed_ok += std::fabs(e.value - w.speed_bias_mps) <= 3.0 * e.sigma;
        speed_sigma.push_back(e.sigma);
      }
      if (e.name == "heading_bias_rad") {
        heading_ok += std::fabs(e.value - w.heading_bias_rad) <= 3.0 * e.sigma;
        heading_sigma.push_back(e.sigma);
      }
    }
  }
  EXPECT_GE(speed_ok, 18) << "of " << seeds;
  EXPECT_GE(heading_ok, 18) << "of " << seeds;
  ASSERT_EQ(speed_sigma.size(), static_cast<std::size_t>(seeds));
  ASSERT_EQ(heading_sigma.size(), static_cast<std::size_t>(seeds));
  RecordProperty("speed_sigma_median", std::to_string(median(speed_sigma)));
  RecordProperty("heading_sigma_median", std::to_string(median(heading_sigma)));
}

}  // namespace
