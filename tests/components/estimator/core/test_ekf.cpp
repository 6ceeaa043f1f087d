#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "sbnav/estimator/ekf.hpp"

namespace {
using namespace sbnav::estimator;

// With the AUV due north of the beacon, at the beacon's depth and exactly on its meridian, the
// range is d = x - x_b: linear in x, with H = [1 0]. The EKF must then be the linear Kalman
// filter, whose update is known in closed form.
TEST(Ekf, equals_the_closed_form_kalman_filter_in_a_linear_case) {
  Ekf ekf(EkfConfig{0.0});
  Eigen::Matrix2d p0;
  p0 << 4.0, 1.0, 1.0, 9.0;
  ekf.init({100.0, 0.0}, p0);
  Displacement d;
  d.d_m = {10.0, 0.0};
  d.cov_m2 << 1.0, 0.0, 0.0, 0.5;
  ekf.predict(d);
  const Eigen::Matrix2d pp = p0 + d.cov_m2;  // eq. (3)
  EXPECT_EQ(ekf.x(), Eigen::Vector2d(110.0, 0.0));
  RangeObs obs;
  obs.beacon_m = {0.0, 0.0, 20.0};
  obs.range_m = 112.0;
  obs.sigma_m = 2.0;
  const auto r = ekf.correct(obs, 20.0);
  ASSERT_TRUE(r.accepted);
  const double s = pp(0, 0) + 4.0;
  const Eigen::Vector2d k(pp(0, 0) / s, pp(1, 0) / s);
  const Eigen::Vector2d x = Eigen::Vector2d(110.0, 0.0) + k * (112.0 - 110.0);
  Eigen::Matrix2d p = pp;
  p(0, 0) = pp(0, 0) - pp(0, 0) * pp(0, 0) / s;
  p(0, 1) = p(1, 0) = pp(0, 1) - pp(0, 0) * pp(0, 1) / s;
  p(1, 1) = pp(1, 1) - pp(1, 0) * pp(0, 1) / s;
  EXPECT_NEAR((ekf.x() - x).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ekf.p() - p).norm(), 0.0, 1e-12);
  EXPECT_NEAR(r.innovation_m, 2.0, 1e-12);
  EXPECT_NEAR(r.nis, 4.0 / s, 1e-12);
}

TEST(Ekf, jacobian_eq8_matches_finite_differences) {
  const Eigen::Vector3d b(120.0, -40.0, 1.0);
  for (const Eigen::Vector2d& x : {Eigen::Vector2d(0, 0), Eigen::Vector2d(500, 300),
                                  Eigen::Vector2d(119, -41), Eigen::Vector2d(-800, 20)}) {
    for (double z : {1.0, 50.0, 500.0}) {
      const Eigen::RowVector2d h = range_jacobian(x, z, b);
      const double eps = 1e-6;
      for (int i = 0; i < 2; ++i) {
        Eigen::Vector2d dx = Eigen::Vector2d::Zero();
        dx[i] = eps;
        const double fd = (expected_range(x + dx, z, b) - expected_range(x - dx, z, b)) / (2 * eps);
        EXPECT_NEAR(h[i], fd, 1e-6) << x.transpose() << " z=" << z;
      }
    }
  }
}

TEST(Ekf, gate_rejects_a_gross_outlier_and_leaves_the_state_alone) {
  Ekf ekf(EkfConfig{25.0});
  ekf.init({0.0, 0.0}, Eigen::Matrix2d::Identity());
  RangeObs obs;
  obs.beacon_m = {300.0, 0.0, 1.0};
  obs.range_m = expected_range({0.0, 0.0}, 100.0, obs.beacon_m) + 80.0;
  obs.sigma_m = 0.5;
  const auto r = ekf.correct(obs, 100.0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, "gate");
  EXPECT_EQ(ekf.x(), Eigen::Vector2d::Zero());
  EXPECT_EQ(ekf.p(), Eigen::Matrix2d::Identity());
}

TEST(Ekf, invalid_ranges_are_rejected_without_touching_the_state) {
  Ekf ekf;
  ekf.init({1.0, 2.0}, Eigen::Matrix2d::Identity());
  for (double bad : {std::nan(""), static_cast<double>(INFINITY)}) {
    RangeObs obs;
    obs.beacon_m = {300.0, 0.0, 1.0};
    obs.range_m = bad;
    obs.sigma_m = 1.0;
    const auto r = ekf.correct(obs, 10.0);
    EXPECT_FALSE(r.accepted);
    EXPECT_EQ(r.reason, "invalid");
  }
  EXPECT_EQ(ekf.x(), Eigen::Vector2d(1.0, 2.0));
}

TEST(Ekf, covariance_stays_symmetric_positive_definite_over_many_updates) {
  Ekf ekf(EkfConfig{0.0});
  ekf.init({0.0, 0.0}, 100.0 * Eigen::Matrix2d::Identity());
  Displacement d;
  d.d_m = {50.0, 0.0};
  d.cov_m2 = 0.01 * Eigen::Matrix2d::Identity();
  Eigen::Vector2d truth(0.0, 0.0);
  for (int k = 0; k < 500; ++k) {
    ekf.predict(d);
    truth += d.d_m;
    RangeObs obs;
    const double a = 0.35 * k;
    obs.beacon_m = {truth.x() + 500.0 * std::cos(a), truth.y() + 500.0 * std::sin(a), 1.0};
    obs.range_m = expected_range(truth, 500.0, obs.beacon_m);
    obs.sigma_m = 1e-3;  // very precise ranges stress the update numerically
    ekf.correct(obs, 500.0);
    ASSERT_NEAR(ekf.p()(0, 1), ekf.p()(1, 0), 1e-15);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(ekf.p());
    ASSERT_GT(es.eigenvalues().minCoeff(), 0.0) << "k=" << k;
  }
  EXPECT_LT((ekf.x() - truth).norm(), 0.05);
}

}  // namespace
