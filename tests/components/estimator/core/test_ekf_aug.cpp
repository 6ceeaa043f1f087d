// The augmented state model (aug_model.hpp) and the `ekf_aug` filter on it (ekf_aug.hpp): the
// exactness the filter rests on (Jacobians, the corrected dead reckoning), the numerics of the
// update, and what it does with states the geometry cannot see.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "sbnav/common/rng.hpp"
#include "sbnav/estimator/aug_model.hpp"
#include "sbnav/estimator/bank.hpp"
#include "sbnav/estimator/ekf_aug.hpp"
#include "sbnav/estimator/registry.hpp"

namespace {
using namespace sbnav;
using namespace sbnav::estimator;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr std::int64_t kStepNs = 100'000'000;  // 10 Hz DR

/// Measured samples of a curving, accelerating track (so that every column of the Jacobian is
/// exercised: the heading changes, the speed changes), the DVL tracking the water for 15 s,
/// then the bottom for 15 s, and so on (so that the current acts over part of an interval).
std::vector<DrSample> curving_samples(int n, double heading0_rad = 0.3) {
  std::vector<DrSample> out;
  for (int i = 0; i < n; ++i) {
    DrSample s;
    s.stamp_ns = i * kStepNs;
    s.speed_mps = 1.2 + 0.3 * std::sin(0.05 * i);
    s.heading_rad = heading0_rad + 0.02 * i + 0.2 * std::sin(0.03 * i);
    s.depth_m = 100.0;
    s.water_track = (i / 150) % 2 == 0;
    out.push_back(s);
  }
  return out;
}

/// The time the samples' speed was through the water between samples a and b: the trapezoidal
/// rule on the track flag, as the speeds.
double water_time_s(const std::vector<DrSample>& s, int a, int b) {
  double t = 0.0;
  for (int i = a + 1; i <= b; ++i) t += 0.05 * ((s[i - 1].water_track ? 1 : 0) + (s[i].water_track ? 1 : 0));
  return t;
}

DeadReckoner reckon(const std::vector<DrSample>& samples, DrErrorModel m = {}) {
  DeadReckoner dr(m);
  for (const auto& s : samples) EXPECT_TRUE(dr.add(s));
  return dr;
}

AugStateSpec on(double initial, double sigma, double rw = 0.0) { return {true, initial, sigma, rw}; }

AugModelConfig all_states() {
  AugModelConfig c;
  c.speed_bias = on(0.0, 0.01, 1e-5);
  c.speed_scale = on(0.0, 0.005, 1e-6);
  c.heading_bias = on(0.0, 0.1 * kDeg, 1e-5);
  c.current = on(0.0, 0.2, 1e-4);
  c.range_scale = on(1.0, 0.01, 1e-6);
  return c;
}

/// Non-zero values for every extra state of `m` (a zero heading bias would hide a sign error
/// of the rotation's derivative).
AugVector busy_state(const AugModel& m) {
  AugVector x = m.initial({120.0, -80.0});
  const auto set = [&](AugState s, double v) {
    if (m.has(s)) x(m.index(s)) = v;
  };
  set(AugState::kSpeedBias, 0.03);
  set(AugState::kSpeedScale, 0.012);
  set(AugState::kHeadingBias, 2.0 * kDeg);
  set(AugState::kCurrentN, 0.15);
  set(AugState::kCurrentE, -0.1);
  set(AugState::kRangeScale, 0.985);
  return x;
}

/// The subsets under test: every state, none, and mixes that shift the indices around.
std::vector<AugModelConfig> subsets() {
  const AugModelConfig a = all_states();
  std::vector<AugModelConfig> out{a, AugModelConfig{}};
  AugModelConfig c;
  c.speed_bias = a.speed_bias;
  c.heading_bias = a.heading_bias;
  out.push_back(c);
  c = {};
  c.heading_bias = a.heading_bias;
  c.range_scale = a.range_scale;
  out.push_back(c);
  c = {};
  c.speed_scale = a.speed_scale;
  c.current = a.current;
  out.push_back(c);
  c = {};
  c.current = a.current;
  c.range_scale = a.range_scale;
  out.push_back(c);
  return out;
}

TEST(AugModel, transition_jacobian_matches_central_differences_for_every_subset_of_states) {
  const DeadReckoner dr = reckon(curving_samples(600));
  const Displacement d = dr.between(7 * kStepNs, 513 * kStepNs);
  ASSERT_GT(d.water_dt_s, 0.0);
  ASSERT_LT(d.water_dt_s, d.dt_s);
  for (const auto& cfg : subsets()) {
    const AugModel m(cfg);
    const AugVector x = busy_state(m);
    const AugMatrix f = m.transition_jacobian(x, d);
    ASSERT_EQ(f.rows(), m.dim());
    for (int j = 0; j < m.dim(); ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(x(j)));
      AugVector xp = x, xm = x;
      xp(j) += h;
      xm(j) -= h;
      const AugVector fd = (m.predict(xp, d) - m.predict(xm, d)) / (2.0 * h);
      for (int i = 0; i < m.dim(); ++i)
        EXPECT_NEAR(f(i, j), fd(i), 1e-6 * std::max(1.0, std::abs(fd(i))))
            << "dim " << m.dim() << " row " << i << " col " << j;
    }
  }
}

TEST(AugModel, range_jacobian_matches_central_differences_for_every_subset_of_states) {
  const Eigen::Vector3d beacon(-300.0, 450.0, 1.0);
  for (const auto& cfg : subsets()) {
    const AugModel m(cfg);
    const AugVector x = busy_state(m);
    const AugRow h = m.range_jacobian(x, 500.0, beacon);
    for (int j = 0; j < m.dim(); ++j) {
      const double step = 1e-6 * std::max(1.0, std::abs(x(j)));
      AugVector xp = x, xm = x;
      xp(j) += step;
      xm(j) -= step;
      const double fd =
          (m.expected_range(xp, 500.0, beacon) - m.expected_range(xm, 500.0, beacon)) / (2.0 * step);
      EXPECT_NEAR(h(j), fd, 1e-6 * std::max(1.0, std::abs(fd))) << "dim " << m.dim() << " col " << j;
    }
  }
}

// The exactness claim of aug_model.hpp: the prediction with the measured displacement equals
// dead reckoning of the samples corrected by the states, plus the current's drift.
TEST(AugModel, predict_equals_dead_reckoning_of_the_bias_corrected_samples) {
  const auto measured = curving_samples(3000);
  const DeadReckoner dr = reckon(measured);
  const AugModel m(all_states());
  const AugVector x = busy_state(m);
  const double bv = x(m.index(AugState::kSpeedBias)), sc = x(m.index(AugState::kSpeedScale));
  const double bh = x(m.index(AugState::kHeadingBias));
  const Eigen::Vector2d c(x(m.index(AugState::kCurrentN)), x(m.index(AugState::kCurrentE)));
  std::vector<DrSample> corrected = measured;
  for (auto& s : corrected) {
    s.speed_mps = (s.speed_mps - bv) / (1.0 + sc);  // measured = (1 + s) v + b_v
    s.heading_rad -= bh;                            // measured = true + b_phi
  }
  const DeadReckoner truth = reckon(corrected);
  for (auto [a, b] : {std::pair<int, int>{0, 2999}, {40, 41}, {1234, 2500}}) {
    const Displacement d = dr.between(a * kStepNs, b * kStepNs);
    const AugVector p = m.predict(x, d);
    EXPECT_NEAR(d.water_dt_s, water_time_s(measured, a, b), 1e-9) << a << ".." << b;
    const Eigen::Vector2d want =
        x.head<2>() + truth.between(a * kStepNs, b * kStepNs).d_m + c * water_time_s(measured, a, b);
    EXPECT_NEAR((p.head<2>() - want).norm(), 0.0, 1e-9) << a << ".." << b;
    EXPECT_EQ(p.tail(m.dim() - 2), x.tail(m.dim() - 2));  // the extras are constants
  }
}

TEST(AugModel, without_extra_states_its_process_noise_is_the_papers_n_k) {
  DrErrorModel dm;
  dm.random_walk_m2ps = 0.01;
  const DeadReckoner dr = reckon(curving_samples(800), dm);
  const Displacement d = dr.between(100 * kStepNs, 600 * kStepNs);
  const AugModel m{AugModelConfig{}};
  const AugMatrix q = m.process_noise(m.initial({0.0, 0.0}), d, dm);
  EXPECT_NEAR((q - d.cov_m2).norm(), 0.0, 1e-12 * d.cov_m2.norm());
}

/// A range to `beacon` from the true position, with noise of `sigma_m`.
RangeObs range_from(const Eigen::Vector2d& truth, double z_m, const Eigen::Vector3d& beacon,
                    double sigma_m, double k, Rng& rng, std::int64_t stamp_ns) {
  RangeObs o;
  o.stamp_ns = stamp_ns;
  o.beacon_m = beacon;
  // true slant range = k * measured range
  o.range_m = (expected_range(truth, z_m, beacon) + sigma_m * rng.normal()) / k;
  o.sigma_m = sigma_m;
  return o;
}

bool positive_definite(const AugMatrix& p) {
  if (!(p - p.transpose()).isZero(0.0)) return false;
  const Eigen::SelfAdjointEigenSolver<AugMatrix> eig(p);
  return eig.info() == Eigen::Success && eig.eigenvalues().minCoeff() > 0.0;
}

// Millimetre ranges against metre-sized uncertainty are where the short covariance update loses
// positive definiteness; with every state on and two thousand updates the Joseph form must not.
TEST(EkfAug, joseph_form_keeps_the_covariance_symmetric_positive_definite_over_precise_updates) {
  DrErrorModel dm;
  dm.speed_sigma_mps = 0.05;
  dm.heading_sigma_rad = 0.5 * kDeg;
  EkfAug f(all_states(), dm, 0.0);
  f.init({0.0, 0.0}, 5.0);
  const auto samples = curving_samples(2001 * 10);
  const DeadReckoner dr = reckon(samples, dm);
  Rng rng(7);
  std::int64_t last = 0;
  for (int k = 1; k <= 2000; ++k) {
    const std::int64_t t = k * 10 * kStepNs;
    f.predict(dr.between(last, t));
    last = t;
    const double a = 0.4 * k;
    const Eigen::Vector3d beacon(f.x()(0) + 500.0 * std::cos(a), f.x()(1) + 500.0 * std::sin(a), 1.0);
    // A range consistent with the filter's own estimate: what is tested is the numerics.
    const Eigen::Vector2d at = f.x().head<2>();
    RangeObs o = range_from(at, 100.0, beacon, 1e-3, f.model().value(f.x(), AugState::kRangeScale),
                            rng, t);
    ASSERT_TRUE(f.correct(o, 100.0).accepted);
    ASSERT_TRUE(positive_definite(f.p())) << "after update " << k << "\n" << f.p();
  }
}

std::shared_ptr<const EstimatorSettings> read_settings(const std::string& yaml_text) {
  static const std::string kSource = "test";
  yaml::Section s(YAML::Load(yaml_text), "", &kSource);
  auto out = find_estimator_type("ekf_aug")->read(s);
  s.done();
  return out;
}

// Through the bank, as the missions run it: a 50-sigma range is rejected with reason "gate" and
// counted, and the ranges around it are used.
TEST(EkfAug, the_gate_rejects_a_50_sigma_outlier_and_the_bank_counts_it) {
  DrErrorModel dm;
  BankConfig bc;
  bc.initial_m = {0.0, 0.0};
  bc.initial_sigma_m = 1.0;
  bc.estimators.push_back(
      {"aug", "ekf_aug", dm, RangeErrorModel{0.5, 0.0}, read_settings("gate_nis: 25"), 1});
  EstimatorBank bank(bc);
  Rng rng(3);
  const double sigma = 0.5;
  int sent = 0;
  for (int i = 0; i <= 3000; ++i) {
    DrSample s;
    s.stamp_ns = i * kStepNs;
    s.speed_mps = 1.0;
    s.depth_m = 100.0;
    bank.add_dr(s);
    if (i > 0 && i % 500 == 0) {
      const Eigen::Vector2d truth(0.1 * i, 0.0);
      const Eigen::Vector3d beacon(truth.x() + 300.0 * std::cos(i), 300.0 * std::sin(i), 1.0);
      RangeObs o = range_from(truth, 100.0, beacon, sigma, 1.0, rng, s.stamp_ns);
      if (i == 2000) o.range_m += 50.0 * sigma;
      bank.add_range(o);
      ++sent;
    }
  }
  const auto& c = bank.counters();
  ASSERT_EQ(c.rejected.count("aug"), 1u);
  EXPECT_EQ(c.rejected.at("aug").at("gate"), 1u);
  EXPECT_EQ(c.accepted.at("aug"), static_cast<std::uint64_t>(sent - 1));
  const auto e = bank.estimate_at("aug", 3000 * kStepNs);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->last_range_reason, "");
  ASSERT_EQ(e->extra.size(), 2u);  // the default: speed and heading bias
  EXPECT_EQ(e->extra[0].name, "speed_bias_mps");
  EXPECT_EQ(e->extra[1].name, "heading_bias_rad");
  EXPECT_DOUBLE_EQ(find_estimator_type("ekf_aug")->model(bc.estimators[0]).speed_bias.sigma,
                   dm.speed_bias_sigma_mps);  // its prior: the resolved DR model's bias sigma
}

TEST(EkfAug, invalid_ranges_are_rejected_as_invalid_and_leave_the_state_alone) {
  EkfAug f(all_states(), DrErrorModel{}, 25.0);
  f.init({0.0, 0.0}, 1.0);
  const AugVector x = f.x();
  RangeObs o;
  o.beacon_m = {100.0, 0.0, 1.0};
  o.range_m = std::nan("");
  EXPECT_EQ(f.correct(o, 10.0).reason, "invalid");
  o.range_m = 100.0;
  o.sigma_m = 0.0;
  EXPECT_EQ(f.correct(o, 10.0).reason, "invalid");
  o.sigma_m = 1.0;
  EXPECT_EQ(f.correct(o, std::nan("")).reason, "invalid");
  EXPECT_EQ(f.x(), x);
}

TEST(EkfAug, resume_takes_the_extras_it_finds_by_name_and_the_prior_for_the_rest) {
  EstimatorConfig c{"aug", "ekf_aug", DrErrorModel{}, RangeErrorModel{},
                    read_settings("states: {speed_bias: {sigma_mps: 0.01}, heading_bias: {sigma_deg: 0.1}}"),
                    1};
  auto e = make_estimator(c, Prior{{0.0, 0.0}, 1.0});
  Checkpoint cp;
  cp.x_m = {10.0, 20.0};
  cp.p_m2 = 4.0 * Eigen::Matrix2d::Identity();
  cp.extra = {{"speed_bias_mps", 0.012, 0.001}, {"something_else", 5.0, 1.0}};
  e->resume(cp);
  DeadReckoner dr;
  dr.add({0, 0.0, 0.0, 0.0});
  const EstimatorState s = e->estimate(dr, 0, 0);
  EXPECT_EQ(s.x_m, cp.x_m);
  EXPECT_EQ(s.p_m2, cp.p_m2);
  ASSERT_EQ(s.extra.size(), 2u);
  EXPECT_EQ(s.extra[0].value, 0.012);
  EXPECT_DOUBLE_EQ(s.extra[0].sigma, 0.001);
  EXPECT_EQ(s.extra[1].value, 0.0);
  EXPECT_DOUBLE_EQ(s.extra[1].sigma, 0.1 * kDeg);
}

// Unobservable case 1 (the issue's): a current with a water-track DVL and no ranges. Nothing
// but the prior speaks of the current, so its sigma must stay at the prior (grown by its random
// walk only), the position sigma must grow with it, and over seeds whose true current is drawn
// from that prior the position errors must stay consistent with the reported covariance.
TEST(EkfAug, current_without_ranges_stays_at_its_prior_and_the_filter_stays_consistent) {
  AugModelConfig cfg;
  cfg.current = on(0.0, 0.2, 1e-4);
  DrErrorModel dm;
  dm.speed_sigma_mps = 0.05;
  dm.heading_sigma_rad = 0.5 * kDeg;
  dm.speed_bias_sigma_mps = 0.0;
  dm.heading_bias_sigma_rad = 0.0;
  const int seeds = 400, cycles = 36;  // 30 min of water track, one predict per 50 s
  double nees_sum = 0.0;
  int inside = 0;
  double sigma_c_end = 0.0, sigma_p_end = 0.0;
  for (int seed = 1; seed <= seeds; ++seed) {
    Rng rng(static_cast<std::uint64_t>(seed));
    const Eigen::Vector2d c_true(0.2 * rng.normal(), 0.2 * rng.normal());
    EkfAug f(cfg, dm, 25.0);
    f.init({0.0, 0.0}, 1.0);
    Eigen::Vector2d truth(rng.normal(), rng.normal());  // the prior's error
    DeadReckoner dr(dm);
    std::int64_t last = 0;
    for (int i = 0; i <= cycles * 500; ++i) {
      const double heading = 0.5;
      const Eigen::Vector2d v(std::cos(heading), std::sin(heading));
      if (i > 0) truth += 0.1 * (v + c_true);  // constant heading and speed: exact steps
      DrSample s;
      s.stamp_ns = i * kStepNs;
      s.speed_mps = 1.0 + dm.speed_sigma_mps * rng.normal();
      s.heading_rad = heading + dm.heading_sigma_rad * rng.normal();
      s.water_track = true;
      dr.add(s);
      if (i > 0 && i % 500 == 0) {
        f.predict(dr.between(last, s.stamp_ns));
        last = s.stamp_ns;
        const double sc = std::sqrt(f.p()(f.model().index(AugState::kCurrentN),
                                          f.model().index(AugState::kCurrentN)));
        // Only the random walk: the prior 0.2 grown to sqrt(0.2^2 + rw^2 t).
        EXPECT_NEAR(sc, std::sqrt(0.04 + 1e-8 * 1e-9 * static_cast<double>(s.stamp_ns)), 1e-12);
      }
    }
    const Eigen::Vector2d e = truth - f.x().head<2>();
    const Eigen::Matrix2d p = f.p().topLeftCorner<2, 2>();
    const double nees = e.dot(p.ldlt().solve(e));
    nees_sum += nees;
    inside += nees <= 5.991;  // chi-square 2 dof, 95 %
    sigma_c_end = std::sqrt(f.p()(2, 2));
    sigma_p_end = std::sqrt(p.trace());
  }
  EXPECT_GT(sigma_c_end, 0.2);            // never below its prior: no information came
  EXPECT_GT(sigma_p_end, 0.2 * 1800.0);   // the position carries it: ~0.28 * 1800 m
  const double mean_nees = nees_sum / seeds;
  // Mean of chi-square(2) over 400 seeds: 2 +- 0.2 (2 sigma of the mean).
  EXPECT_NEAR(mean_nees, 2.0, 0.3);
  EXPECT_NEAR(static_cast<double>(inside) / seeds, 0.95, 0.03);
}

// Over ground the DVL measures the current's push too, so a current state must stop moving the
// AUV (and stop growing its position sigma) the moment the DVL switches to bottom track, while
// the current's own sigma stays where the water track left it: nothing observes it any more.
TEST(EkfAug, a_switch_to_bottom_track_stops_the_current_from_moving_the_estimate) {
  AugModelConfig cfg;
  cfg.current = on(0.0, 0.2, 0.0);
  DrErrorModel dm;
  dm.speed_sigma_mps = 0.05;
  dm.heading_sigma_rad = 0.5 * kDeg;
  EkfAug f(cfg, dm, 25.0);
  f.init({0.0, 0.0}, 1.0);
  DeadReckoner dr(dm);
  std::int64_t last = 0;
  double sigma_at_switch = 0.0, sigma_c_at_switch = 0.0;
  for (int i = 0; i <= 2000; ++i) {
    DrSample s;
    s.stamp_ns = i * kStepNs;
    s.speed_mps = 1.0;
    s.water_track = i < 1000;  // 100 s through the water, then 100 s over ground
    dr.add(s);
    if (i > 0 && i % 100 == 0) {
      const Displacement d = dr.between(last, s.stamp_ns);
      // The step across the switch counts half (trapezoidal, as the speeds).
      EXPECT_NEAR(d.water_dt_s, i < 1000 ? 10.0 : (i == 1000 ? 9.95 : 0.0), 1e-9) << i;
      f.predict(d);
      last = s.stamp_ns;
    }
    if (i == 1000) {
      sigma_at_switch = std::sqrt(f.p()(0, 0));
      sigma_c_at_switch = std::sqrt(f.p()(2, 2));
      // 100 s of an unknown 0.2 m/s current: about 20 m of north sigma.
      EXPECT_NEAR(sigma_at_switch, std::hypot(1.0, 20.0), 0.5);
    }
  }
  EXPECT_LT(std::sqrt(f.p()(0, 0)) - sigma_at_switch, 0.05);  // only the samples' white noise
  EXPECT_DOUBLE_EQ(std::sqrt(f.p()(2, 2)), sigma_c_at_switch);
  // A current estimate of 0.3 m/s, planted, changes nothing over ground.
  AugVector x = f.x();
  x(2) = 0.3;
  const Displacement ground = dr.between(1500 * kStepNs, 2000 * kStepNs);
  EXPECT_EQ(f.model().predict(x, ground).head<2>(), x.head<2>() + ground.d_m);
}

}  // namespace
