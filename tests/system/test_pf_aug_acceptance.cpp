// pf_aug over seeds: the numbers issue 17 asks of the augmented particle filter.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "support/pf_aug_world.hpp"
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

/// paper_sim, or paper_sim_bias3x (`bias_factor` 3: 3 times the simulated biases, the same
/// filter settings), with its pf_aug entry beside the paper's filters: the true sensor sigmas,
/// bias priors three times the sensors' specification (docs/architecture.md, "Augmented
/// particle filter").
std::string paper_sim_with_pf_aug(int bias_factor) {
  const std::string m = read_text(SBNAV_SOURCE_DIR "/missions/" +
                                  std::string(bias_factor == 3 ? "paper_sim_bias3x" : "paper_sim") + ".yaml");
  EXPECT_TRUE(bias_factor == 1 || bias_factor == 3);
  EXPECT_NE(m.find("type: pf_aug"), std::string::npos);
  return m;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// 20 seeds of `text`: pf_aug's median RMS and median fraction inside its 95 % ellipse.
std::pair<double, double> pf_aug_sweep(const std::string& text) {
  const sim::Mission m = sim::parse_mission(text, "paper_sim_pf_aug.yaml");
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t s = 1; s <= 20; ++s) seeds.push_back(s);
  const auto j = sim::sweep_json(m, sim::run_sweep(m, seeds, 2));
  std::vector<double> in95;
  for (const auto& p : j["per_seed"])
    in95.push_back(p["vehicles"]["auv1"]["pf_aug"]["inside_95_fraction"].get<double>());
  return {j["stats"]["auv1"]["pf_aug"]["rms_m"]["median"].get<double>(), median(in95)};
}

TEST(AcceptancePfAug, paper_sim_rms_at_most_0_8_m_consistent_and_unchanged_with_3x_the_biases) {
  const auto [rms, in95] = pf_aug_sweep(paper_sim_with_pf_aug(1));
  EXPECT_LE(rms, 0.8);
  EXPECT_GE(in95, 0.92);
  EXPECT_LE(in95, 0.98);
  const auto [rms3, in95_3] = pf_aug_sweep(paper_sim_with_pf_aug(3));
  EXPECT_LE(std::fabs(rms3 - rms), 0.10 * rms) << rms3 << " vs " << rms;
  EXPECT_GE(in95_3, 0.92);
  EXPECT_LE(in95_3, 0.98);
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
