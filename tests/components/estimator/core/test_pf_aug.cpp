// pf_aug: the particle filter over the augmented state (src/pf_aug.cpp,
// src/estimators/pf_aug_estimator.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

#include "support/pf_aug_world.hpp"
#include "sbnav/estimator/pf_aug.hpp"

namespace {
using namespace sbnav;
using sbnav::test::AugWorld;
using sbnav::test::pf_aug_config;
using sbnav::test::run_aug_world;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

const estimator::ExtraState* extra(const estimator::EstimatorState& s, const std::string& name) {
  for (const auto& e : s.extra)
    if (e.name == name) return &e;
  return nullptr;
}

TEST(PfAug, small_angle_sin_cos_is_within_1e_11_up_to_45_degrees) {
  for (double b = -0.7854; b <= 0.7854; b += 1e-3) {
    double s = 0.0, c = 0.0;
    estimator::small_angle_sin_cos(b, s, c);
    EXPECT_NEAR(s, std::sin(b), 1e-11) << b;
    EXPECT_NEAR(c, std::cos(b), 1e-11) << b;
  }
}

TEST(PfAug, registered_with_speed_and_heading_bias_from_the_dr_model_by_default) {
  const auto* t = estimator::find_estimator_type("pf_aug");
  ASSERT_NE(t, nullptr);
  const auto c = pf_aug_config("{particles: 100}", 1);
  const estimator::AugModel m(t->model(c));
  ASSERT_EQ(m.dim(), 4);
  EXPECT_TRUE(m.has(estimator::AugState::kSpeedBias));
  EXPECT_TRUE(m.has(estimator::AugState::kHeadingBias));
  EXPECT_DOUBLE_EQ(m.config().speed_bias.sigma, 0.01);
  EXPECT_DOUBLE_EQ(m.config().heading_bias.sigma, 0.1 * kDeg);
  const auto r = pf_aug_config(
      "{particles: 100, states: {range_scale: {sigma: 0.02}, current: {sigma_mps: 0.3}}}", 1);
  const estimator::AugModel mr(t->model(r));
  EXPECT_EQ(mr.dim(), 5);
  EXPECT_TRUE(mr.has(estimator::AugState::kRangeScale));
  EXPECT_FALSE(mr.has(estimator::AugState::kSpeedBias));
}

TEST(PfAug, same_seed_same_bits_other_seed_other_bits) {
  AugWorld w;
  w.hours = 1.0;
  const auto a = run_aug_world(pf_aug_config("{particles: 2000}", 7), w);
  const auto b = run_aug_world(pf_aug_config("{particles: 2000}", 7), w);
  const auto c = run_aug_world(pf_aug_config("{particles: 2000}", 8), w);
  ASSERT_EQ(a.last.extra.size(), 2u);
  EXPECT_TRUE(same_bits(a.last.x_m.x(), b.last.x_m.x()));
  EXPECT_TRUE(same_bits(a.last.x_m.y(), b.last.x_m.y()));
  EXPECT_TRUE(same_bits(a.last.p_m2(0, 1), b.last.p_m2(0, 1)));
  for (std::size_t i = 0; i < a.last.extra.size(); ++i) {
    EXPECT_TRUE(same_bits(a.last.extra[i].value, b.last.extra[i].value));
    EXPECT_TRUE(same_bits(a.last.extra[i].sigma, b.last.extra[i].sigma));
  }
  EXPECT_FALSE(same_bits(a.last.x_m.x(), c.last.x_m.x()));
  EXPECT_FALSE(same_bits(a.last.extra[0].value, c.last.extra[0].value));
}

TEST(PfAug, disc_places_positions_in_the_disc_and_the_states_at_their_priors) {
  estimator::AugModelConfig mc;
  mc.speed_bias = {true, 0.0, 0.01, 0.0};
  mc.heading_bias = {true, 0.05, 0.1, 0.0};
  estimator::PfConfig cfg;
  cfg.particles = 20000;
  estimator::AugParticleFilter pf(cfg, estimator::AugModel(mc), {}, 3);
  pf.init_disc({100.0, -50.0}, 4.0);
  for (int i = 0; i < pf.size(); ++i)
    ASSERT_LT(std::hypot(pf.at(0, i) - 100.0, pf.at(1, i) + 50.0), 4.0);
  const auto& m = pf.moments();
  EXPECT_NEAR(m.mean(0), 100.0, 0.05);
  EXPECT_NEAR(m.mean(1), -50.0, 0.05);
  EXPECT_NEAR(m.cov(0, 0), 4.0, 0.15);  // uniform disc: R^2 / 4 per axis
  EXPECT_NEAR(m.mean(2), 0.0, 3e-4);
  EXPECT_NEAR(std::sqrt(m.cov(2, 2)), 0.01, 3e-4);
  EXPECT_NEAR(m.mean(3), 0.05, 3e-3);
  EXPECT_NEAR(std::sqrt(m.cov(3, 3)), 0.1, 3e-3);
  EXPECT_NEAR(m.n_eff, 20000.0, 1e-6);
}

TEST(PfAug, ring_places_positions_around_the_beacon_at_the_range_scaled_by_its_prior) {
  estimator::AugModelConfig mc;
  mc.range_scale = {true, 0.99, 0.001, 0.0};
  estimator::PfConfig cfg;
  cfg.particles = 20000;
  estimator::AugParticleFilter pf(cfg, estimator::AugModel(mc), {}, 4);
  estimator::RangeObs obs;
  obs.beacon_m = {300.0, 200.0, 1.0};
  obs.range_m = 800.0;
  obs.sigma_m = 0.8;
  pf.init_ring(obs, 500.0);
  const double horizontal = std::sqrt(std::pow(0.99 * 800.0, 2) - 499.0 * 499.0);
  double sum = 0.0;
  for (int i = 0; i < pf.size(); ++i) {
    const double r = std::hypot(pf.at(0, i) - 300.0, pf.at(1, i) - 200.0);
    ASSERT_LT(std::fabs(r - horizontal), 10.0);
    sum += r;
  }
  EXPECT_NEAR(sum / pf.size(), horizontal, 0.1);
  const auto& m = pf.moments();  // all around: the mean is the beacon
  EXPECT_NEAR(m.mean(0), 300.0, 0.03 * horizontal);
  EXPECT_NEAR(m.mean(1), 200.0, 0.03 * horizontal);
  EXPECT_NEAR(m.mean(2), 0.99, 3e-5);
  EXPECT_NEAR(std::sqrt(m.cov(2, 2)), 0.001, 3e-5);
}

TEST(PfAug, ring_estimator_dead_reckons_until_its_first_range_then_converges) {
  AugWorld w;
  w.hours = 1.0;
  const auto r = run_aug_world(pf_aug_config("{particles: 5000, init: ring}", 2), w);
  ASSERT_FALSE(r.updates.empty());
  EXPECT_TRUE(r.updates[0].accepted);
  EXPECT_TRUE(r.last.initialised);
  EXPECT_LT(r.final_m, 3.0);
}

TEST(PfAug, an_outlier_range_does_not_break_it_with_the_mixture) {
  AugWorld w;
  w.hours = 2.0;
  w.outlier_cycle = 72;  // after 1 h
  w.outlier_m = 150.0;
  const auto clean = run_aug_world(pf_aug_config("{particles: 3000, outlier_prob: 0.05}", 5), AugWorld{w.hours});
  const auto hit = run_aug_world(pf_aug_config("{particles: 3000, outlier_prob: 0.05}", 5), w);
  const auto plain = run_aug_world(pf_aug_config("{particles: 3000}", 5), w);
  ASSERT_GT(hit.err_m.size(), 80u);
  EXPECT_TRUE(hit.updates[71].accepted);
  EXPECT_LT(hit.err_m[71], clean.err_m[71] + 1.0);  // the outlier barely moves it
  EXPECT_LT(hit.final_m, 2.0);
  // Without the mixture the same range drags the estimate to the edge of the cloud (all of
  // the weight on the particles nearest to the outlier): 1.8 m off instead of 0.4 m.
  EXPECT_GT(plain.err_m[71], 3.0 * hit.err_m[71]);
}

TEST(PfAug, a_bad_range_is_a_counted_rejection_not_a_crash) {
  const auto c = pf_aug_config("{particles: 100}", 1);
  auto e = estimator::make_estimator(c, estimator::Prior{});
  estimator::RangeObs obs;
  obs.range_m = std::nan("");
  obs.sigma_m = 1.0;
  const auto r = e->update(obs, 10.0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, "invalid");
}

TEST(PfAug, reports_every_extra_state_by_name_with_a_shrinking_sigma) {
  AugWorld w;
  w.hours = 2.0;
  const auto r = run_aug_world(pf_aug_config("{particles: 3000}", 9), w);
  const auto* v = extra(r.last, "speed_bias_mps");
  const auto* h = extra(r.last, "heading_bias_rad");
  ASSERT_NE(v, nullptr);
  ASSERT_NE(h, nullptr);
  EXPECT_LT(v->sigma, 0.5 * 0.01);
  EXPECT_LT(h->sigma, 0.5 * 0.1 * kDeg);
  EXPECT_GT(r.last.n_eff, 0.0);
}

TEST(PfAug, the_kernel_keeps_a_static_state_from_collapsing_onto_few_values) {
  AugWorld w;
  w.hours = 2.0;
  // Resampling at every range (threshold 1), with the kernel and without.
  const estimator::EstimatorConfig c = pf_aug_config("{particles: 2000, resample_threshold: 1}", 11);
  const estimator::AugModel model(estimator::find_estimator_type("pf_aug")->model(c));
  const estimator::PfConfig cfg = c.settings_or_default<estimator::PfAugConfig>().pf;
  estimator::AugParticleFilter pf(cfg, model, c.dr_model, 11);
  estimator::AugParticleFilter bare(cfg, model, c.dr_model, 11, estimator::AugKernel::kNone);
  pf.init_disc({0.0, 0.0}, 2.0);
  bare.init_disc({0.0, 0.0}, 2.0);
  estimator::Displacement d;
  d.dt_s = 50.0;
  d.water_dt_s = 50.0;  // water track: the current moves the particles
  d.d_m = {50.0, 0.0};
  d.jac_bias << 50.0, 0.0, 0.0, 50.0;
  d.white_m2 << 0.0125, 0.0, 0.0, 0.0004;
  Eigen::Vector2d truth(0.0, 0.0);
  for (int k = 1; k <= 144; ++k) {
    truth += Eigen::Vector2d(50.0 - 0.5, -50.0 * 0.1 * kDeg);  // what the biased DR misses
    pf.predict(d);
    bare.predict(d);
    estimator::RangeObs obs;
    obs.beacon_m = {truth.x() + 500.0 * std::cos(0.35 * k), truth.y() + 500.0 * std::sin(0.35 * k), 1.0};
    obs.range_m = estimator::expected_range(truth, 500.0, obs.beacon_m);
    obs.sigma_m = 0.7;
    pf.correct(obs, 500.0);
    bare.correct(obs, 500.0);
  }
  EXPECT_EQ(pf.resample_count(), 144u);
  auto distinct = [](const estimator::AugParticleFilter& f, int k) {
    std::set<double> v;
    for (int i = 0; i < f.size(); ++i) v.insert(f.at(k, i));
    return v.size();
  };
  EXPECT_GT(distinct(pf, 2), 1000u);  // of 2000: regenerated, not copies of a few survivors
  EXPECT_GT(distinct(pf, 3), 1000u);
  EXPECT_LT(distinct(bare, 2), 100u);  // without the kernel: a few survivors of the prior
  EXPECT_LT(distinct(bare, 3), 100u);
}

TEST(PfAug, resume_makes_a_cloud_around_the_checkpoint_with_its_extra_states_by_name) {
  const auto c = pf_aug_config("{particles: 20000}", 3);
  auto e = estimator::make_estimator(c, estimator::Prior{});
  estimator::Checkpoint cp;
  cp.x_m = {1000.0, -200.0};
  cp.p_m2 << 4.0, 1.0, 1.0, 2.0;
  cp.extra = {{"heading_bias_rad", 0.002, 0.0005}, {"not_a_state", 5.0, 1.0}};
  e->resume(cp);
  estimator::DeadReckoner dr;
  dr.add({0, 1.0, 0.0, 0.0});
  const auto s = e->estimate(dr, 0, 0);
  EXPECT_NEAR(s.x_m.x(), 1000.0, 0.05);
  EXPECT_NEAR(s.x_m.y(), -200.0, 0.05);
  EXPECT_NEAR(s.p_m2(0, 0), 4.0, 0.15);
  EXPECT_NEAR(s.p_m2(0, 1), 1.0, 0.1);
  const auto* h = extra(s, "heading_bias_rad");
  const auto* v = extra(s, "speed_bias_mps");
  ASSERT_NE(h, nullptr);
  ASSERT_NE(v, nullptr);
  EXPECT_NEAR(h->value, 0.002, 2e-5);
  EXPECT_NEAR(h->sigma, 0.0005, 2e-5);
  EXPECT_NEAR(v->value, 0.0, 3e-4);  // not in the checkpoint: from its prior
  EXPECT_NEAR(v->sigma, 0.01, 3e-4);
}

}  // namespace

namespace {
// sbnav run asks for estimates at other instants than sbnav sim: reading the cloud must not
// change what the filter computes next.
TEST(PfAug, reading_the_moments_does_not_change_the_next_bits) {
  estimator::AugModelConfig mc;
  mc.speed_bias = {true, 0.0, 0.01, 0.0};
  mc.heading_bias = {true, 0.0, 0.002, 0.0};
  mc.current = {true, 0.0, 0.1, 1e-3};
  estimator::PfConfig cfg;
  cfg.particles = 1000;
  estimator::AugParticleFilter a(cfg, estimator::AugModel(mc), {}, 5), b(cfg, estimator::AugModel(mc), {}, 5);
  a.init_disc({0.0, 0.0}, 2.0);
  b.init_disc({0.0, 0.0}, 2.0);
  estimator::Displacement d;
  d.dt_s = 50.0;
  d.d_m = {50.0, 0.0};
  d.jac_bias << 50.0, 0.0, 0.0, 50.0;
  d.white_m2 << 0.0125, 0.0, 0.0, 0.0004;
  Eigen::Vector2d truth(0.0, 0.0);
  for (int k = 1; k <= 40; ++k) {
    truth += Eigen::Vector2d(49.5, 1.0);
    a.predict(d);
    b.predict(d);
    (void)b.moments();  // b is read after every step, a never
    estimator::RangeObs obs;
    obs.beacon_m = {truth.x() + 500.0 * std::cos(0.35 * k), truth.y() + 500.0 * std::sin(0.35 * k), 1.0};
    obs.range_m = estimator::expected_range(truth, 500.0, obs.beacon_m);
    obs.sigma_m = 0.5;
    a.correct(obs, 500.0);
    b.correct(obs, 500.0);
    (void)b.moments();
  }
  ASSERT_GT(a.resample_count(), 0u);
  for (int k = 0; k < a.dim(); ++k)
    for (int i = 0; i < a.size(); ++i) ASSERT_TRUE(same_bits(a.at(k, i), b.at(k, i))) << k << " " << i;
}
}  // namespace
