#include "sbnav/estimator/ekf.hpp"

#include <cmath>

namespace sbnav::estimator {

void Ekf::init(const Eigen::Vector2d& x0_m, const Eigen::Matrix2d& p0_m2) {
  x_ = x0_m;
  p_ = p0_m2;
}

void Ekf::predict(const Displacement& d) {
  x_ += d.d_m;     // eq. (2)
  p_ += d.cov_m2;  // eq. (3)
}

UpdateResult Ekf::correct(const RangeObs& obs, double z_m) {
  UpdateResult r;
  if (!std::isfinite(obs.range_m) || !(obs.sigma_m > 0.0) || !std::isfinite(z_m)) {
    r.reason = "invalid";
    return r;
  }
  const double d = expected_range(x_, z_m, obs.beacon_m);              // eq. (6)
  const Eigen::RowVector2d h = range_jacobian(x_, z_m, obs.beacon_m);  // eq. (8)
  const double rk = obs.sigma_m * obs.sigma_m;                          // R_k
  const double s = (h * p_ * h.transpose())(0, 0) + rk;
  r.innovation_m = obs.range_m - d;
  r.nis = r.innovation_m * r.innovation_m / s;
  if (cfg_.gate_nis > 0.0 && r.nis > cfg_.gate_nis) {
    r.reason = "gate";
    return r;
  }
  const Eigen::Vector2d k = p_ * h.transpose() / s;  // eq. (7)
  x_ += k * r.innovation_m;                          // eq. (4)
  // eq. (5), Joseph form: stays symmetric and positive definite.
  const Eigen::Matrix2d ikh = Eigen::Matrix2d::Identity() - k * h;
  p_ = ikh * p_ * ikh.transpose() + k * rk * k.transpose();
  r.accepted = true;
  return r;
}

}  // namespace sbnav::estimator
