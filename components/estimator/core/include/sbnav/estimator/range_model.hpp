#pragma once
/// @file
/// The slant-range measurement to a beacon, eqs. (6) and (8), and its error model.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace sbnav::estimator {

/// One range from the AUV to a beacon, with everything eq. (6) needs.
struct RangeObs {
  std::int64_t stamp_ns = 0;  ///< time the AUV position refers to (reception)
  Eigen::Vector3d beacon_m = Eigen::Vector3d::Zero();  ///< NED, z = beacon depth (down)
  double range_m = 0.0;  ///< D_k, measured slant range
  double sigma_m = 1.0;  ///< standard deviation of D_k (sqrt of R_k)
  int beacon_id = 0;
};

/// Range error model: sigma^2 = abs^2 + (fraction * D)^2 (R_k of eq. 7).
struct RangeErrorModel {
  double abs_sigma_m = 0.0;
  double fraction = 0.001;
  double sigma_at(double range_m) const {
    const double rel = fraction * range_m;
    return std::sqrt(abs_sigma_m * abs_sigma_m + rel * rel);
  }
};

/// eq. (6): expected slant range from horizontal position `x` at depth `z_m`.
inline double expected_range(const Eigen::Vector2d& x, double z_m, const Eigen::Vector3d& b) {
  const double dx = x.x() - b.x(), dy = x.y() - b.y(), dz = z_m - b.z();
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

/// eq. (8): H_k, the gradient of eq. (6) with respect to the horizontal position.
inline Eigen::RowVector2d range_jacobian(const Eigen::Vector2d& x, double z_m,
                                         const Eigen::Vector3d& b) {
  const double d = expected_range(x, z_m, b);
  if (d <= 0.0) return Eigen::RowVector2d::Zero();
  return Eigen::RowVector2d((x.x() - b.x()) / d, (x.y() - b.y()) / d);
}

/// What a filter did with one range.
struct UpdateResult {
  bool accepted = false;
  std::string reason;  ///< empty when accepted, else why it was rejected ("gate", "invalid", ...)
  /// Measured minus expected range before the correction (EKF: at the predicted state; PF: at
  /// the prior weighted mean); NaN when not computed.
  double innovation_m = std::numeric_limits<double>::quiet_NaN();
  /// Normalised innovation squared (EKF; what its gate tests); NaN when not computed.
  double nis = std::numeric_limits<double>::quiet_NaN();
  double n_eff = 0.0;      ///< after the update (PF)
  bool resampled = false;  ///< (PF)
};

}  // namespace sbnav::estimator
