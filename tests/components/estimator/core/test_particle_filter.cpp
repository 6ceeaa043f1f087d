#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include "sbnav/common/rng.hpp"
#include "sbnav/estimator/particle_filter.hpp"

namespace {
using namespace sbnav::estimator;

ParticleFilter cloud(std::vector<double> x, std::vector<double> y, std::vector<double> w,
                     PfConfig cfg = {}) {
  cfg.particles = static_cast<int>(x.size());
  ParticleFilter pf(cfg, 1);
  pf.set_particles(std::move(x), std::move(y), std::move(w));
  return pf;
}

TEST(ParticleFilter, n_eff_is_eq9) {
  auto pf = cloud({0, 1, 2, 3}, {0, 0, 0, 0}, {1, 1, 1, 1});
  EXPECT_DOUBLE_EQ(pf.n_eff(), 4.0);
  auto pf2 = cloud({0, 1, 2, 3}, {0, 0, 0, 0}, {0.5, 0.25, 0.125, 0.125});
  EXPECT_DOUBLE_EQ(pf2.n_eff(), 1.0 / (0.25 + 0.0625 + 2 * 0.015625));
  auto pf3 = cloud({0, 1}, {0, 0}, {1, 0});
  EXPECT_DOUBLE_EQ(pf3.n_eff(), 1.0);
}

TEST(ParticleFilter, mean_and_covariance_are_eq10_and_eq11) {
  const std::vector<double> x = {1000.0, 1002.0, 1001.0, 999.0};
  const std::vector<double> y = {-500.0, -499.0, -502.0, -500.5};
  const std::vector<double> w = {0.1, 0.2, 0.3, 0.4};
  auto pf = cloud(x, y, w);
  double mx = 0, my = 0;
  for (int i = 0; i < 4; ++i) {
    mx += w[i] * x[i];
    my += w[i] * y[i];
  }
  double pxx = 0, pxy = 0, pyy = 0;
  for (int i = 0; i < 4; ++i) {
    pxx += w[i] * (x[i] - mx) * (x[i] - mx);
    pxy += w[i] * (x[i] - mx) * (y[i] - my);
    pyy += w[i] * (y[i] - my) * (y[i] - my);
  }
  EXPECT_NEAR(pf.estimate().x(), mx, 1e-9);
  EXPECT_NEAR(pf.estimate().y(), my, 1e-9);
  EXPECT_NEAR(pf.covariance()(0, 0), pxx, 1e-9);
  EXPECT_NEAR(pf.covariance()(0, 1), pxy, 1e-9);
  EXPECT_NEAR(pf.covariance()(1, 0), pxy, 1e-9);
  EXPECT_NEAR(pf.covariance()(1, 1), pyy, 1e-9);
}

TEST(ParticleFilter, max_weight_estimate_uses_the_best_particle_only_above_the_threshold) {
  PfConfig cfg;
  cfg.estimate = PfEstimate::kMaxWeight;
  cfg.max_weight_threshold = 0.5;
  auto pf = cloud({0, 10}, {0, 0}, {0.6, 0.4}, cfg);
  EXPECT_EQ(pf.estimate(), Eigen::Vector2d(0, 0));
  cfg.max_weight_threshold = 0.9;
  auto pf3 = cloud({0, 10}, {0, 0}, {0.6, 0.4}, cfg);
  EXPECT_NEAR(pf3.estimate().x(), 4.0, 1e-12);  // falls back to the mean
}

// Systematic resampling gives particle i, in expectation over the offset, N w_i copies.
TEST(ParticleFilter, systematic_resampling_is_unbiased) {
  const int n = 50;
  sbnav::Rng rng(5);
  std::vector<double> x(n), y(n, 0.0), w(n);
  for (int i = 0; i < n; ++i) {
    x[i] = i;
    w[i] = std::pow(rng.uniform(), 3.0);
  }
  auto pf = cloud(x, y, w);
  const auto& wn = pf.weights();
  std::vector<double> copies(n, 0.0);
  const int trials = 20000;
  for (int t = 0; t < trials; ++t) {
    const auto idx = pf.systematic_indices(rng.uniform());
    ASSERT_EQ(static_cast<int>(idx.size()), n);
    for (int j : idx) copies[j] += 1.0;
  }
  for (int i = 0; i < n; ++i) {
    const double expected = n * wn[i];
    // Systematic resampling gives floor or ceil of N w_i copies: the standard error of the mean
    // count is below 0.5 / sqrt(trials).
    EXPECT_NEAR(copies[i] / trials, expected, 0.02) << "particle " << i;
  }
}

TEST(ParticleFilter, resampling_keeps_the_mean_and_regenerates_around_heavy_particles) {
  PfConfig cfg;
  cfg.particles = 20000;
  ParticleFilter pf(cfg, 9);
  pf.init_disc({0.0, 0.0}, 100.0);
  RangeObs obs;
  obs.beacon_m = {300.0, 0.0, 0.0};
  obs.range_m = 300.0;
  obs.sigma_m = 5.0;
  pf.correct(obs, 0.0);
  const Eigen::Vector2d before = pf.estimate();
  const Eigen::Matrix2d cov_before = pf.covariance();
  pf.resample();
  EXPECT_NEAR(pf.n_eff(), 20000.0, 1e-6);
  EXPECT_NEAR((pf.estimate() - before).norm(), 0.0, 1.0);
  // Kernel spread h^2 P is added to the cloud's covariance (h = N^-1/6 for d = 2).
  const double h2 = std::pow(20000.0, -1.0 / 3.0);
  EXPECT_NEAR(pf.covariance()(0, 0), (1.0 + h2) * cov_before(0, 0), 0.1 * cov_before(0, 0));
  Displacement zero;
  pf.predict(zero);
  EXPECT_NEAR(pf.covariance()(0, 0), (1.0 + h2) * cov_before(0, 0), 0.1 * cov_before(0, 0));
}

TEST(ParticleFilter, ring_initialisation_places_particles_at_the_horizontal_range) {
  PfConfig cfg;
  cfg.particles = 5000;
  cfg.init = PfInit::kRing;
  ParticleFilter pf(cfg, 2);
  RangeObs obs;
  obs.beacon_m = {100.0, 50.0, 1.0};
  obs.range_m = 500.0;
  obs.sigma_m = 0.5;
  pf.init_ring(obs, 301.0);  // vertical 300 m -> horizontal 400 m
  double min_r = 1e9, max_r = 0, sx = 0, sy = 0;
  for (int i = 0; i < pf.size(); ++i) {
    const double r = std::hypot(pf.xs()[i] - 100.0, pf.ys()[i] - 50.0);
    min_r = std::min(min_r, r);
    max_r = std::max(max_r, r);
    sx += pf.xs()[i];
    sy += pf.ys()[i];
  }
  const double width = 6.0 * 0.5 * 500.0 / 400.0;
  EXPECT_GE(min_r, 400.0 - width / 2 - 1e-9);
  EXPECT_LE(max_r, 400.0 + width / 2 + 1e-9);
  EXPECT_NEAR(sx / pf.size(), 100.0, 15.0);  // all around the beacon
  EXPECT_NEAR(sy / pf.size(), 50.0, 15.0);
}

TEST(ParticleFilter, disc_initialisation_stays_inside_the_radius) {
  PfConfig cfg;
  cfg.particles = 5000;
  ParticleFilter pf(cfg, 2);
  pf.init_disc({10.0, -20.0}, 30.0);
  for (int i = 0; i < pf.size(); ++i)
    ASSERT_LE(std::hypot(pf.xs()[i] - 10.0, pf.ys()[i] + 20.0), 30.0);
  // Uniform in the area: the mean squared radius is R^2 / 2.
  double r2 = 0;
  for (int i = 0; i < pf.size(); ++i)
    r2 += std::pow(pf.xs()[i] - 10.0, 2) + std::pow(pf.ys()[i] + 20.0, 2);
  EXPECT_NEAR(r2 / pf.size(), 450.0, 20.0);
}

TEST(ParticleFilter, invalid_ranges_and_displacements_change_nothing) {
  PfConfig cfg;
  cfg.particles = 100;
  ParticleFilter pf(cfg, 3);
  pf.init_disc({0.0, 0.0}, 10.0);
  const auto x0 = pf.xs();
  RangeObs obs;
  obs.beacon_m = {100.0, 0.0, 0.0};
  obs.sigma_m = 1.0;
  for (double bad : {std::nan(""), static_cast<double>(INFINITY)}) {
    obs.range_m = bad;
    EXPECT_FALSE(pf.correct(obs, 0.0).accepted);
  }
  obs.range_m = 100.0;
  obs.beacon_m.x() = std::nan("");
  EXPECT_FALSE(pf.correct(obs, 0.0).accepted);
  Displacement d;
  d.d_m = {std::nan(""), 0.0};
  EXPECT_FALSE(pf.predict(d));
  EXPECT_EQ(pf.xs(), x0);
}

TEST(ParticleFilter, survives_a_range_that_no_particle_explains) {
  PfConfig cfg;
  cfg.particles = 200;
  ParticleFilter pf(cfg, 4);
  pf.init_disc({0.0, 0.0}, 5.0);
  RangeObs obs;
  obs.beacon_m = {100.0, 0.0, 0.0};
  obs.sigma_m = 0.01;
  obs.range_m = 5000.0;  // 500 000 sigma away
  const auto r = pf.correct(obs, 0.0);
  EXPECT_TRUE(r.accepted);
  double sum = 0;
  for (double w : pf.weights()) {
    ASSERT_TRUE(std::isfinite(w));
    sum += w;
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_TRUE(pf.estimate().allFinite());
}

TEST(ParticleFilter, outlier_mixture_limits_the_pull_of_a_multipath_range) {
  auto run = [](double outlier_prob) {
    PfConfig cfg;
    cfg.particles = 4000;
    cfg.outlier_prob = outlier_prob;
    cfg.resample_threshold = 0.0;
    ParticleFilter pf(cfg, 5);
    pf.init_disc({0.0, 0.0}, 20.0);
    RangeObs obs;
    obs.beacon_m = {300.0, 0.0, 0.0};
    obs.sigma_m = 1.0;
    obs.range_m = 300.0 + 60.0;  // a 60 m multipath excess
    pf.correct(obs, 0.0);
    return pf.estimate().norm();
  };
  EXPECT_GT(run(0.0), 10.0);  // the plain Gaussian follows the outlier to the disc's edge
  EXPECT_LT(run(0.05), 3.0);  // the mixture barely moves
}

// Expected normalised weights for a uniform prior: exp(-(D - d_i)^2 / (2 sigma^2)) / sum,
// computed with libm and the best value subtracted.
std::vector<double> expected_weights(const ParticleFilter& pf, const RangeObs& obs, double z_m) {
  std::vector<double> ll(pf.size());
  for (int i = 0; i < pf.size(); ++i) {
    const double e = obs.range_m - expected_range({pf.xs()[i], pf.ys()[i]}, z_m, obs.beacon_m);
    ll[i] = -e * e / (2.0 * obs.sigma_m * obs.sigma_m);
  }
  const double lmax = *std::max_element(ll.begin(), ll.end());
  double sum = 0.0;
  for (double& v : ll) sum += (v = std::exp(v - lmax));
  for (double& v : ll) v /= sum;
  return ll;
}

TEST(ParticleFilter, weights_are_the_normalised_gaussian_likelihood) {
  // 5 particles: an odd count exercises the kernels' last, half-filled pair.
  PfConfig cfg;
  cfg.resample_threshold = 0.0;
  auto pf = cloud({0, 1, 2, 3, 4}, {0, 0.5, -0.5, 1, 2}, {1, 1, 1, 1, 1}, cfg);
  RangeObs obs;
  obs.beacon_m = {100.0, 20.0, 5.0};
  obs.sigma_m = 0.8;
  obs.range_m = 110.0;
  const auto expected = expected_weights(pf, obs, 50.0);
  const auto r = pf.correct(obs, 50.0);
  ASSERT_TRUE(r.accepted);
  double sum = 0.0;
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(pf.weights()[i], expected[i], 1e-13 * expected[i] + 1e-300) << i;
    sum += pf.weights()[i];
  }
  EXPECT_NEAR(sum, 1.0, 1e-15);
  double s2 = 0.0;
  for (double w : expected) s2 += w * w;
  EXPECT_NEAR(r.n_eff, 1.0 / s2, 1e-12);
  // The innovation is against the prior mean (the cloud's centroid here).
  EXPECT_NEAR(r.innovation_m, 110.0 - expected_range({2.0, 0.6}, 50.0, obs.beacon_m), 1e-12);
}

TEST(ParticleFilter, uniform_prior_after_initialisation_weighs_the_same_way) {
  PfConfig cfg;
  cfg.particles = 1001;
  cfg.resample_threshold = 0.0;  // keep the weights to look at
  ParticleFilter pf(cfg, 8);
  pf.init_disc({0.0, 0.0}, 20.0);
  RangeObs obs;
  obs.beacon_m = {300.0, -100.0, 0.0};
  obs.sigma_m = 2.0;
  obs.range_m = 320.0;
  const auto expected = expected_weights(pf, obs, 100.0);
  pf.correct(obs, 100.0);
  for (int i = 0; i < pf.size(); ++i)
    ASSERT_NEAR(pf.weights()[i], expected[i], 1e-12 * expected[i] + 1e-300) << i;
}

TEST(ParticleFilter, a_range_far_from_every_particle_takes_the_careful_path_exactly) {
  // Best particle ~30 sigma off: the likelihood's sum underflows the one-pass path's margin
  // (e^-450), and the careful path (best value subtracted) must give the same weights.
  PfConfig cfg;
  cfg.resample_threshold = 0.0;
  auto pf = cloud({0, 0.1, 0.2, 0.3}, {0, 0, 0, 0}, {1, 2, 3, 4}, cfg);
  RangeObs obs;
  obs.beacon_m = {100.0, 0.0, 0.0};
  obs.sigma_m = 0.1;
  obs.range_m = 103.0;  // 30 sigma beyond the nearest particle
  std::vector<double> ll(4);
  for (int i = 0; i < 4; ++i) {
    const double e = obs.range_m - (100.0 - pf.xs()[i]);
    ll[i] = -e * e / (2.0 * 0.01);
  }
  std::vector<double> expected(4);
  double sum = 0.0;
  const double lmax = *std::max_element(ll.begin(), ll.end());  // particle 0, -450
  for (int i = 0; i < 4; ++i) sum += expected[i] = (i + 1) / 10.0 * std::exp(ll[i] - lmax);
  const auto r = pf.correct(obs, 0.0);
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(pf.collapse_count(), 0u);
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(pf.weights()[i], expected[i] / sum, 1e-12 * expected[i] / sum + 1e-300) << i;
}

TEST(ParticleFilter, resampling_copies_what_the_systematic_pointers_pick) {
  sbnav::Rng rng(11);
  for (int n : {1, 2, 3, 5, 7, 8, 9, 101, 1000}) {
    for (int pattern = 0; pattern < 6; ++pattern) {
      std::vector<double> x(n), y(n), w(n);
      for (int i = 0; i < n; ++i) {
        x[i] = i + 0.25;
        y[i] = -i;
        const double u = rng.uniform();
        w[i] = pattern == 0   ? u
               : pattern == 1 ? std::pow(u, 8.0)               // a few heavy particles
               : pattern == 2 ? (i == n / 3 ? 1.0 : 1e-3 * u)  // one takes most copies
               : pattern == 3 ? (i == n - 1 ? 1.0 : 0.0)       // all on the last one
               : pattern == 4 ? (i == 0 ? 1.0 : 0.0)           // all on the first one
                              : (i % 3 == 1 ? 0.0 : 1.0);      // runs of zeros
      }
      auto pf = cloud(x, y, w);  // seed 1: resample() draws Rng(1)'s first uniform
      const auto wn = pf.weights();
      const auto idx = pf.systematic_indices(sbnav::Rng(1).uniform());
      pf.resample();
      ASSERT_EQ(pf.size(), n);
      std::vector<int> copies(n, 0);
      for (int k = 0; k < n; ++k) {
        ASSERT_EQ(pf.xs()[k], x[idx[k]]) << "n " << n << " pattern " << pattern << " k " << k;
        ASSERT_EQ(pf.ys()[k], y[idx[k]]);
        ++copies[idx[k]];
      }
      // Systematic resampling gives each particle floor or ceil of N w_i copies.
      for (int i = 0; i < n; ++i) {
        const double nw = n * wn[i];
        ASSERT_GE(copies[i], std::floor(nw - 1e-9)) << "n " << n << " pattern " << pattern;
        ASSERT_LE(copies[i], std::ceil(nw + 1e-9)) << "n " << n << " pattern " << pattern;
      }
      for (double v : pf.weights()) ASSERT_EQ(v, 1.0 / n);
      EXPECT_DOUBLE_EQ(pf.n_eff(), n);
    }
  }
}

TEST(ParticleFilter, process_noise_has_the_displacement_covariance) {
  PfConfig cfg;
  cfg.particles = 200001;  // odd: the last noise block is partial and odd
  ParticleFilter pf(cfg, 21);
  pf.init_disc({0.0, 0.0}, 1e-9);
  const std::vector<double> x0 = pf.xs(), y0 = pf.ys();
  Displacement d;
  d.d_m = {3.0, -2.0};
  d.cov_m2 << 4.0, 1.2, 1.2, 1.0;
  ASSERT_TRUE(pf.predict(d));
  double mx = 0, my = 0, sxx = 0, sxy = 0, syy = 0;
  const double n = pf.size();
  for (int i = 0; i < pf.size(); ++i) {
    const double ex = pf.xs()[i] - x0[i] - 3.0, ey = pf.ys()[i] - y0[i] + 2.0;
    mx += ex / n;
    my += ey / n;
    sxx += ex * ex / n;
    sxy += ex * ey / n;
    syy += ey * ey / n;
  }
  // Standard errors: sqrt(var / n) for the means, about sqrt(2 var^2 / n) for the variances.
  EXPECT_NEAR(mx, 0.0, 5.0 * std::sqrt(4.0 / n));
  EXPECT_NEAR(my, 0.0, 5.0 * std::sqrt(1.0 / n));
  EXPECT_NEAR(sxx, 4.0, 5.0 * std::sqrt(2.0 * 16.0 / n));
  EXPECT_NEAR(syy, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(sxy, 1.2, 5.0 * std::sqrt((4.0 + 1.44) / n));
}

TEST(ParticleFilter, same_seed_gives_the_same_cloud_bit_for_bit) {
  auto run = [](std::uint64_t seed) {
    PfConfig cfg;
    cfg.particles = 3001;
    ParticleFilter pf(cfg, seed);
    pf.init_disc({0.0, 0.0}, 30.0);
    Displacement d;
    d.d_m = {10.0, 1.0};
    d.cov_m2 << 0.3, 0.05, 0.05, 0.2;
    Eigen::Vector2d truth(0.0, 0.0);
    for (int k = 0; k < 20; ++k) {
      truth += d.d_m;
      RangeObs obs;
      obs.beacon_m = {truth.x() + 400.0 * std::cos(0.4 * k), truth.y() + 400.0 * std::sin(0.4 * k),
                      0.0};
      obs.range_m = expected_range(truth, 200.0, obs.beacon_m);
      obs.sigma_m = 1.0;
      pf.predict(d);
      pf.correct(obs, 200.0);
    }
    std::vector<double> out = pf.xs();
    out.insert(out.end(), pf.ys().begin(), pf.ys().end());
    out.insert(out.end(), pf.weights().begin(), pf.weights().end());
    return out;
  };
  const auto a = run(5), b = run(5), c = run(6);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
  EXPECT_NE(a, c);
}

TEST(ParticleFilter, set_particles_refuses_bad_clouds) {
  PfConfig cfg;
  cfg.particles = 2;
  ParticleFilter pf(cfg, 1);
  EXPECT_THROW(pf.set_particles({0, std::nan("")}, {0, 0}, {1, 1}), std::invalid_argument);
  EXPECT_THROW(pf.set_particles({0, 1}, {0, INFINITY}, {1, 1}), std::invalid_argument);
  EXPECT_THROW(pf.set_particles({0, 1}, {0, 0}, {1, -1}), std::invalid_argument);
  EXPECT_THROW(pf.set_particles({0, 1}, {0, 0}, {0, 0}), std::invalid_argument);
  EXPECT_THROW(pf.set_particles({0, 1}, {0, 0}, {1e308, 1e308}), std::invalid_argument);
  EXPECT_THROW(pf.set_particles({0, 1}, {0}, {1, 1}), std::invalid_argument);
  EXPECT_FALSE(pf.initialised());  // nothing was half set
}

TEST(ParticleFilter, max_weight_estimate_after_resampling_uses_the_first_particle) {
  PfConfig cfg;
  cfg.estimate = PfEstimate::kMaxWeight;
  cfg.max_weight_threshold = 0.3;
  auto pf = cloud({5, 7}, {1, 2}, {1, 1}, cfg);
  pf.resample();  // uniform weights, 0.5 each: the first particle (as std::max_element)
  EXPECT_EQ(pf.estimate(), Eigen::Vector2d(pf.xs()[0], pf.ys()[0]));
}

}  // namespace
