#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "sbnav/common/rng.hpp"
#include "sbnav/estimator/dead_reckoning.hpp"

namespace {
using sbnav::estimator::DeadReckoner;
using sbnav::estimator::DrErrorModel;
using sbnav::estimator::DrSample;

constexpr std::int64_t kDt = 100'000'000;  // 0.1 s

DrErrorModel no_noise() {
  DrErrorModel m;
  m.speed_sigma_mps = m.speed_bias_sigma_mps = 0.0;
  m.heading_sigma_rad = m.heading_bias_sigma_rad = 0.0;
  return m;
}

TEST(DeadReckoning, integrates_eq1_along_an_analytic_circle) {
  const double v = 2.0, w = 0.02;  // 100 m radius, one turn in 314 s
  DeadReckoner dr(no_noise());
  for (std::int64_t k = 0; k <= 3200; ++k) {
    const double t = 0.1 * static_cast<double>(k);
    ASSERT_TRUE(dr.add({k * kDt, v, w * t, 10.0}));
  }
  for (std::int64_t k : {500, 1570, 3141, 3200}) {
    const double t = 0.1 * static_cast<double>(k);
    const Eigen::Vector2d p = dr.position_at(k * kDt);
    EXPECT_NEAR(p.x(), v / w * std::sin(w * t), 1e-3) << "t=" << t;
    EXPECT_NEAR(p.y(), v / w * (1.0 - std::cos(w * t)), 1e-3) << "t=" << t;
  }
  EXPECT_DOUBLE_EQ(dr.depth_at(55 * kDt), 10.0);
}

TEST(DeadReckoning, displacement_between_instants_interpolates_inside_a_step) {
  DeadReckoner dr(no_noise());
  for (std::int64_t k = 0; k <= 20; ++k) dr.add({k * kDt, 1.0, 0.0, 0.0});
  const auto d = dr.between(kDt / 2, 10 * kDt + kDt / 4);
  EXPECT_NEAR(d.d_m.x(), 0.975, 1e-12);
  EXPECT_NEAR(d.d_m.y(), 0.0, 1e-12);
  EXPECT_NEAR(d.dt_s, 0.975, 1e-12);
}

TEST(DeadReckoning, rejects_out_of_order_and_non_finite_samples) {
  DeadReckoner dr;
  EXPECT_TRUE(dr.add({kDt, 1.0, 0.0, 0.0}));
  EXPECT_FALSE(dr.add({kDt, 1.0, 0.0, 0.0}));
  EXPECT_FALSE(dr.add({0, 1.0, 0.0, 0.0}));
  EXPECT_FALSE(dr.add({2 * kDt, std::nan(""), 0.0, 0.0}));
  EXPECT_FALSE(dr.add({2 * kDt, 1.0, INFINITY, 0.0}));
  EXPECT_TRUE(dr.add({2 * kDt, 1.0, 0.0, 0.0}));
  EXPECT_THROW(dr.position_at(3 * kDt), std::out_of_range);
}

TEST(DeadReckoning, bias_part_of_nk_is_the_bias_times_the_interval) {
  DrErrorModel m = no_noise();
  m.speed_bias_sigma_mps = 0.01;
  m.heading_bias_sigma_rad = 0.002;
  DeadReckoner dr(m);
  for (std::int64_t k = 0; k <= 500; ++k) dr.add({k * kDt, 1.0, 0.0, 0.0});
  const auto d = dr.between(0, 500 * kDt);
  EXPECT_NEAR(d.cov_m2(0, 0), std::pow(50.0 * 0.01, 2), 1e-9);   // along track
  EXPECT_NEAR(d.cov_m2(1, 1), std::pow(50.0 * 0.002, 2), 1e-9);  // across track
  EXPECT_NEAR(d.cov_m2(0, 1), 0.0, 1e-12);
}

// N_k from white noise against a Monte Carlo of noisy samples along a turning path.
TEST(DeadReckoning, white_noise_part_of_nk_matches_monte_carlo) {
  DrErrorModel m = no_noise();
  m.speed_sigma_mps = 0.05;
  m.heading_sigma_rad = 0.02;
  const int steps = 500, runs = 4000;
  auto heading = [](int k) { return 0.3 + 0.002 * k; };
  DeadReckoner model(m);
  for (int k = 0; k <= steps; ++k) model.add({k * kDt, 1.5, heading(k), 0.0});
  const Eigen::Matrix2d predicted = model.between(0, steps * kDt).cov_m2;
  const Eigen::Vector2d truth = model.between(0, steps * kDt).d_m;
  sbnav::Rng rng(3);
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  for (int r = 0; r < runs; ++r) {
    DeadReckoner dr(no_noise());
    for (int k = 0; k <= steps; ++k)
      dr.add({k * kDt, 1.5 + 0.05 * rng.normal(), heading(k) + 0.02 * rng.normal(), 0.0});
    const Eigen::Vector2d e = dr.between(0, steps * kDt).d_m - truth;
    c += e * e.transpose();
  }
  c /= runs;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      EXPECT_NEAR(c(i, j), predicted(i, j), 0.08 * predicted.diagonal().maxCoeff())
          << i << "," << j;
}

TEST(DeadReckoning, forgetting_history_keeps_positions_and_covers_the_rest) {
  DeadReckoner dr(no_noise());
  for (std::int64_t k = 0; k <= 100; ++k) dr.add({k * kDt, 1.0, 0.0, 0.0});
  const Eigen::Vector2d before = dr.position_at(80 * kDt);
  dr.forget_before(50 * kDt + 3);
  EXPECT_TRUE(dr.covers(50 * kDt + 3));
  EXPECT_FALSE(dr.covers(49 * kDt));
  EXPECT_EQ(dr.position_at(80 * kDt), before);
}

}  // namespace
