#pragma once
/// @file
/// Adaptive beacon planner (the paper's second beacon mode): at every ranging cycle the ASV
/// picks its next target point from the AUV's current estimate.
///
/// Rule (the paper defers to its ref. [18], which is not public): a single range constrains
/// the AUV along the beacon-AUV bearing only, so the bearing must keep turning. `kCircle` orbits
/// the estimate at `radius_m`, advancing the bearing by `step_rad` per cycle and leading the
/// AUV by its velocity over one cycle; the bearing covers 360 deg every 2 pi / step cycles, so
/// both horizontal directions are observed within a few cycles. `kZigzag` alternates between
/// points `radius_m` left and right of the AUV's course, `lead_m` ahead, which observes the
/// cross-track direction every cycle and the along-track one through the changing angle.
/// A horizontal radius comparable to the depth keeps the range sensitive to the horizontal
/// position (|H| = horizontal / slant, eq. 8).

#include <Eigen/Core>

namespace sbnav::beacon_planner {

enum class Pattern { kCircle, kZigzag };

struct PlannerConfig {
  Pattern pattern = Pattern::kCircle;
  double radius_m = 500.0;
  double step_rad = 20.0 * 3.14159265358979323846 / 180.0;
  double lead_m = 0.0;  ///< zig-zag: how far ahead of the AUV the turning points lie
};

class BeaconPlanner {
 public:
  explicit BeaconPlanner(PlannerConfig cfg = {}) : cfg_(cfg) {}

  /// Next target for the beacon now at `beacon_m`, given the AUV estimate `auv_m` and the
  /// AUV's velocity `auv_vel_mps`; `cycle_s` is the time until the next ranging cycle.
  Eigen::Vector2d next_target(const Eigen::Vector2d& beacon_m, const Eigen::Vector2d& auv_m,
                              const Eigen::Vector2d& auv_vel_mps, double cycle_s);

  const PlannerConfig& config() const { return cfg_; }

 private:
  PlannerConfig cfg_;
  bool started_ = false;
  double phase_rad_ = 0.0;
  double side_ = 1.0;
};

}  // namespace sbnav::beacon_planner
