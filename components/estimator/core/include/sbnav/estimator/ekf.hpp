#pragma once
/// @file
/// Extended Kalman filter of the horizontal AUV position, eqs. (2)-(8).

#include <Eigen/Core>

#include "sbnav/estimator/dead_reckoning.hpp"
#include "sbnav/estimator/range_model.hpp"

namespace sbnav::estimator {

struct EkfConfig {
  /// Innovation gate on the normalised innovation squared (chi-square, 1 dof); 0 disables it.
  /// The default 25 is a 5-sigma gate: it only removes gross outliers.
  double gate_nis = 25.0;
};

class Ekf {
 public:
  explicit Ekf(EkfConfig cfg = {}) : cfg_(cfg) {}

  void init(const Eigen::Vector2d& x0_m, const Eigen::Matrix2d& p0_m2);

  /// eqs. (2), (3): X~ = X^ + dX, P~ = P^ + N.
  void predict(const Displacement& d);

  /// eqs. (4)-(8) with the AUV depth `z_m` at the range instant.
  UpdateResult correct(const RangeObs& obs, double z_m);

  const Eigen::Vector2d& x() const { return x_; }
  const Eigen::Matrix2d& p() const { return p_; }
  const EkfConfig& config() const { return cfg_; }

 private:
  EkfConfig cfg_;
  Eigen::Vector2d x_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d p_ = Eigen::Matrix2d::Identity();
};

}  // namespace sbnav::estimator
