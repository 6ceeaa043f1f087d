// The posterior Cramer-Rao bound (sbnav/estimator/bound.hpp): closed-form cases, the
// equivalence with the information recursion of Tichavsky et al., and its value along the
// paper's section 3 mission.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "sbnav/common/units.hpp"
#include "sbnav/estimator/bound.hpp"
#include "sbnav/sim/bound_report.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/report.hpp"
#include "sbnav/sim/simulator.hpp"

namespace {
using namespace sbnav;
using estimator::AugMatrix;
using estimator::AugModel;
using estimator::AugModelConfig;
using estimator::AugVector;
using estimator::Displacement;
using estimator::DrErrorModel;
using estimator::PosteriorBound;

DrErrorModel no_bias_noise() {
  DrErrorModel dr;
  dr.speed_bias_sigma_mps = 0.0;
  dr.heading_bias_sigma_rad = 0.0;
  dr.random_walk_m2ps = 0.0;
  return dr;
}

// A linear model: x, y only, a displacement with white noise qx, qy per interval and no bias
// terms, so that F = I and Q = diag(qx, qy); a beacon 10 000 km north at the AUV's depth, so the
// range Jacobian is the constant unit vector [-1, 0]: only x is observed. x then follows the
// scalar Riccati recursion, y the prior plus the process noise.
TEST(Bound, linear_model_with_one_observed_axis_is_the_scalar_riccati_recursion) {
  const double p0 = 4.0, qx = 0.3, qy = 0.7, r = 0.5 * 0.5;
  PosteriorBound b(AugModel{}, no_bias_noise(), AugModel{}.initial_covariance(std::sqrt(p0)));
  Displacement d;
  d.d_m = Eigen::Vector2d(10.0, 0.0);
  d.dt_s = 10.0;
  d.white_m2 = Eigen::Vector2d(qx, qy).asDiagonal();
  const Eigen::Vector3d beacon(1e10, 0.0, 0.0);
  AugVector truth = AugVector::Zero(2);
  double px = p0, py = p0;
  for (int k = 1; k <= 200; ++k) {
    b.predict(d, truth);
    truth.head<2>() += d.d_m;
    px += qx;
    py += qy;
    ASSERT_TRUE(b.update(truth, 0.0, beacon, std::sqrt(r)));
    px = px * r / (px + r);
    ASSERT_NEAR(b.covariance()(0, 0), px, 1e-9 * px) << "cycle " << k;
    ASSERT_NEAR(b.covariance()(1, 1), py, 1e-9 * py) << "cycle " << k;
    ASSERT_NEAR(b.covariance()(0, 1), 0.0, 1e-12);
  }
  // The fixed point of p = (p + q) r / (p + q + r).
  const double p_inf = 0.5 * (-qx + std::sqrt(qx * qx + 4.0 * qx * r));
  EXPECT_NEAR(b.covariance()(0, 0), p_inf, 1e-9);
  EXPECT_NEAR(b.covariance()(1, 1), p0 + 200 * qy, 1e-9);
  EXPECT_NEAR(b.position_trace_m2(), p_inf + p0 + 200 * qy, 1e-9);
}

AugModelConfig four_state() {
  AugModelConfig c;
  c.speed_bias = {true, 0.0, 0.01, 0.0};
  c.heading_bias = {true, 0.0, deg_to_rad(0.1), 0.0};
  return c;
}

// No process noise, one range: the bound is (J0 + H^T R^-1 H)^-1, J0 the prior information.
TEST(Bound, a_single_range_without_process_noise_gives_the_prior_information_plus_the_range) {
  AugModelConfig c = four_state();
  c.range_scale = {true, 1.0, 0.01, 0.0};
  const AugModel model(c);
  const AugMatrix p0 = model.initial_covariance(2.0);
  PosteriorBound b(model, no_bias_noise(), p0);
  AugVector truth = model.initial(Eigen::Vector2d(120.0, -40.0));
  truth(model.index(estimator::AugState::kRangeScale)) = 0.99;
  const Eigen::Vector3d beacon(-300.0, 250.0, 1.0);
  const double sigma = 0.7;
  ASSERT_TRUE(b.update(truth, 500.0, beacon, sigma));
  const estimator::AugRow h = model.range_jacobian(truth, 500.0, beacon);
  const Eigen::MatrixXd j = Eigen::MatrixXd(p0).inverse() + Eigen::MatrixXd(h.transpose() * h) / (sigma * sigma);
  const Eigen::MatrixXd want = j.inverse();
  EXPECT_LT((Eigen::MatrixXd(b.covariance()) - want).cwiseAbs().maxCoeff(), 1e-12 * want.cwiseAbs().maxCoeff());
  // A range with no usable sigma carries no information.
  EXPECT_FALSE(b.update(truth, 500.0, beacon, 0.0));
  EXPECT_FALSE(b.update(truth, 500.0, beacon, std::nan("")));
}

// Where Q is invertible (every state with a random walk), the covariance form is the
// information recursion J' = D22 - D21 (J + D11)^-1 D12 of Tichavsky et al. (1998) step by step.
TEST(Bound, equals_the_information_recursion_where_q_is_invertible) {
  AugModelConfig c = four_state();
  c.speed_bias.random_walk = 1e-4;
  c.heading_bias.random_walk = 1e-4;
  const AugModel model(c);
  DrErrorModel dr = no_bias_noise();
  const AugMatrix p0 = model.initial_covariance(3.0);
  PosteriorBound b(model, dr, p0);
  Eigen::MatrixXd j = Eigen::MatrixXd(p0).inverse();
  AugVector truth = model.initial(Eigen::Vector2d(0.0, 0.0));
  truth(model.index(estimator::AugState::kSpeedBias)) = 0.01;
  truth(model.index(estimator::AugState::kHeadingBias)) = deg_to_rad(0.1);
  for (int k = 0; k < 30; ++k) {
    const double heading = 0.3 * k;
    Displacement d;
    d.dt_s = 50.0;
    const Eigen::Vector2d u = d.dt_s * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    d.d_m = 1.0 * u;
    d.jac_bias.col(0) = u;
    d.jac_bias.col(1) = Eigen::Vector2d(-d.d_m.y(), d.d_m.x());
    d.white_m2 = Eigen::Vector2d(0.4, 0.2).asDiagonal();
    const Eigen::MatrixXd f = model.transition_jacobian(truth, d);
    const Eigen::MatrixXd qi = Eigen::MatrixXd(model.process_noise(truth, d, dr)).inverse();
    b.predict(d, truth);
    truth = model.predict(truth, d);
    const Eigen::Vector3d beacon(400.0 * std::cos(0.7 * k), 400.0 * std::sin(0.7 * k), 1.0);
    b.update(truth, 500.0, beacon, 0.6);
    const Eigen::MatrixXd h = model.range_jacobian(truth, 500.0, beacon);
    const Eigen::MatrixXd d11 = f.transpose() * qi * f, d12 = -f.transpose() * qi;
    const Eigen::MatrixXd d22 = qi + h.transpose() * h / (0.6 * 0.6);
    j = d22 - d12.transpose() * (j + d11).inverse() * d12;
    const Eigen::MatrixXd want = j.inverse();
    ASSERT_LT((Eigen::MatrixXd(b.covariance()) - want).cwiseAbs().maxCoeff(),
              1e-7 * want.cwiseAbs().maxCoeff())
        << "step " << k;
  }
}

// Constant biases: Q has zero rows and the information form cannot even start; the covariance
// form keeps the bias block at the prior between ranges, and ranges shrink it.
TEST(Bound, tolerates_the_singular_q_of_constant_biases) {
  const AugModel model(four_state());
  PosteriorBound b(model, no_bias_noise(), model.initial_covariance(1.0));
  Displacement d;
  d.dt_s = 50.0;
  d.d_m = Eigen::Vector2d(50.0, 0.0);
  d.jac_bias.col(0) = Eigen::Vector2d(50.0, 0.0);
  d.jac_bias.col(1) = Eigen::Vector2d(0.0, 50.0);
  d.white_m2 = Eigen::Vector2d(0.1, 0.1).asDiagonal();
  AugVector truth = model.initial(Eigen::Vector2d::Zero());
  const int iv = model.index(estimator::AugState::kSpeedBias);
  b.predict(d, truth);
  EXPECT_DOUBLE_EQ(b.covariance()(iv, iv), 0.01 * 0.01);
  for (int k = 0; k < 100; ++k) {
    b.predict(d, truth);
    truth = model.predict(truth, d);
    b.update(truth, 500.0, Eigen::Vector3d(truth.x() + 500.0 * std::cos(0.35 * k), truth.y() + 500.0 * std::sin(0.35 * k), 1.0), 0.7);
  }
  EXPECT_LT(b.covariance()(iv, iv), 0.1 * 0.01 * 0.01);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es{Eigen::MatrixXd(b.covariance())};
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
}

sim::Mission paper_sim_filter(const std::string& keep) {
  sim::Mission m = sim::load_mission(SBNAV_SOURCE_DIR "/missions/paper_sim.yaml");
  std::vector<estimator::EstimatorEntry> e;
  for (const auto& x : m.estimators)
    if (x.name == keep) e.push_back(x);
  m.estimators = e;
  return m;
}

// The reference: 0.64 m RMS and 0.42 m at the end for [x, y, speed bias, heading bias]
// with the true sensor sigmas along the paper's mission. Here along the world whose beacon
// follows the paper's EKF (the ekf_aug filter's own world will differ a little).
TEST(Bound, paper_sim_four_state_bound_is_near_0_6_m) {
  const sim::Mission m = paper_sim_filter("ekf");
  const auto four = [](const estimator::EstimatorConfig&) { return std::optional<AugModelConfig>(four_state()); };
  const sim::MissionResult r = sim::run_mission(m, 1, four);
  ASSERT_EQ(r.series.size(), 1u);
  const auto& s = r.series.front();
  EXPECT_EQ(s.bound_states, (std::vector<std::string>{"x_m", "y_m", "speed_bias_mps", "heading_bias_rad"}));
  const sim::BoundStats b = sim::bound_stats(s, m.acoustic.cycle_ns);
  std::printf("paper_sim 4-state bound, seed 1: rms %.3f m, final %.3f m, after 1 h %.3f m (%zu cycles)\n",
              b.rms_m, b.final_m, b.rms_after_1h_m, b.cycles);
  EXPECT_EQ(b.cycles, 432u);  // 6 h at 50 s
  EXPECT_GT(b.rms_m, 0.45);
  EXPECT_LT(b.rms_m, 0.80);
  EXPECT_GT(b.final_m, 0.2);
  EXPECT_LT(b.final_m, 0.6);
  EXPECT_LE(b.rms_after_1h_m, b.rms_m);
  // The estimates are those of the run with the type's own (2-state) bound: the bound only watches.
  const sim::MissionResult own = sim::run_mission(m, 1);
  ASSERT_EQ(own.series.front().samples.size(), s.samples.size());
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    ASSERT_EQ(own.series.front().samples[i].est_m, s.samples[i].est_m);
    ASSERT_EQ(own.series.front().samples[i].p_m2, s.samples[i].p_m2);
  }
  const sim::BoundStats two = sim::bound_stats(own.series.front(), m.acoustic.cycle_ns);
  std::printf("paper_sim 2-state bound of the paper's EKF settings, seed 1: rms %.3f m, final %.3f m, after 1 h %.3f m\n",
              two.rms_m, two.final_m, two.rms_after_1h_m);
  EXPECT_EQ(own.series.front().bound_states, (std::vector<std::string>{"x_m", "y_m"}));
  // Its model calls the biases 2.5 times their true size and fresh every cycle: a wider bound.
  EXPECT_GT(two.rms_m, b.rms_m);
}

// Plain DR has no model and no bound; every filter of a per-estimator mission has its own.
TEST(Bound, summary_has_the_bound_of_each_filter_and_none_for_dr) {
  sim::Mission m = sim::load_mission(SBNAV_SOURCE_DIR "/missions/paper_sim.yaml");
  m.duration_ns = 2 * kNsPerHour;
  const sim::MissionResult r = sim::run_mission(m, 2);
  const auto j = sim::summary_json(m, r, false);
  const auto& v = j["vehicles"]["auv1"];
  EXPECT_TRUE(v["dr"]["bound_rms_m"].is_null());
  EXPECT_TRUE(v["dr"]["rms_after_1h_m"].is_number());
  for (const std::string e : {"ekf", "pf"}) {
    for (const std::string k : {"bound_rms_m", "bound_final_m", "bound_rms_after_1h_m", "rms_after_1h_m"})
      EXPECT_TRUE(v[e][k].is_number()) << e << "." << k;
    EXPECT_GT(v[e]["bound_rms_m"].get<double>(), 0.0);
  }
  const auto bj = sim::bound_json(m, r);
  EXPECT_FALSE(bj["vehicles"]["auv1"].contains("dr"));
  EXPECT_EQ(bj["vehicles"]["auv1"]["pf"]["world"], "pf");
  EXPECT_EQ(bj["vehicles"]["auv1"]["ekf"]["series"]["t_s"].size(), 144u);
}

}  // namespace
