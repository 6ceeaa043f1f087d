#include "sbnav/beacon_planner/planner.hpp"

#include <cmath>

#include "sbnav/common/units.hpp"

namespace sbnav::beacon_planner {

Eigen::Vector2d BeaconPlanner::next_target(const Eigen::Vector2d& beacon_m,
                                           const Eigen::Vector2d& auv_m,
                                           const Eigen::Vector2d& auv_vel_mps, double cycle_s) {
  const Eigen::Vector2d ahead = auv_m + auv_vel_mps * cycle_s;
  if (cfg_.pattern == Pattern::kCircle) {
    if (!started_) {
      const Eigen::Vector2d rel = beacon_m - auv_m;
      phase_rad_ = rel.norm() > 1e-9 ? std::atan2(rel.y(), rel.x()) : 0.0;
      started_ = true;
    }
    phase_rad_ = std::remainder(phase_rad_ + cfg_.step_rad, 2.0 * sbnav::kPi);
    return ahead + cfg_.radius_m * Eigen::Vector2d(std::cos(phase_rad_), std::sin(phase_rad_));
  }
  // Zig-zag across the AUV's course.
  const double speed = auv_vel_mps.norm();
  const Eigen::Vector2d dir = speed > 1e-6 ? Eigen::Vector2d(auv_vel_mps / speed)
                                           : Eigen::Vector2d(1.0, 0.0);
  const Eigen::Vector2d perp(-dir.y(), dir.x());
  if (!started_) {
    side_ = (beacon_m - auv_m).dot(perp) >= 0.0 ? -1.0 : 1.0;
    started_ = true;
  } else {
    side_ = -side_;
  }
  return ahead + cfg_.lead_m * dir + side_ * cfg_.radius_m * perp;
}

}  // namespace sbnav::beacon_planner
