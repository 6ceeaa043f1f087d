#pragma once
/// @file
/// Models of the simulation system: AUV motion (waypoint guidance with limited turn rate),
/// DR sensor errors, beacon motion, and the acoustic channel.

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "sbnav/beacon_planner/planner.hpp"
#include "sbnav/common/rng.hpp"
#include "sbnav/estimator/dead_reckoning.hpp"
#include "sbnav/estimator/range_model.hpp"
#include "sbnav/sim/mission.hpp"

namespace sbnav::sim {

/// True AUV state.
struct AuvState {
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  double speed_mps = 0.0;
  double depth_m = 0.0;
  std::size_t waypoint = 0;
  Eigen::Vector2d velocity_mps() const {
    return speed_mps * Eigen::Vector2d(std::cos(heading_rad), std::sin(heading_rad));
  }
};

/// Follows the waypoints: steers towards the next one at most at the turn rate, and integrates
/// the constant-turn-rate arc exactly over each step.
class AuvMotion {
 public:
  explicit AuvMotion(const AuvSpec& spec);
  void step(double dt_s);
  const AuvState& state() const { return s_; }

 private:
  const AuvSpec& spec_;
  AuvState s_;
};

/// Speed and heading with fixed bias + white noise, depth with white noise; one stream each.
class DrSensorModel {
 public:
  DrSensorModel(const AuvSensors& sensors, std::uint64_t seed, const std::string& name);
  est::DrSample sample(std::int64_t t_ns, const AuvState& truth);

 private:
  AuvSensors sensors_;
  Rng speed_rng_, heading_rng_, depth_rng_;
};

/// A beacon: rigid (positions versus time) or adaptive (moves towards a target point, at most
/// at its max speed, pacing itself to arrive by the next plan).
class BeaconMotion {
 public:
  explicit BeaconMotion(const BeaconSpec& spec);
  /// Adaptive only: new target, to be reached by `arrive_by_ns`.
  void set_target(const Eigen::Vector2d& target_m, std::int64_t arrive_by_ns);
  void step(std::int64_t t_ns, double dt_s);
  const Eigen::Vector2d& xy_m() const { return xy_; }
  const Eigen::Vector2d& target_m() const { return target_; }

 private:
  Eigen::Vector2d rigid_at(double t_s) const;
  const BeaconSpec& spec_;
  Eigen::Vector2d xy_;
  Eigen::Vector2d target_;
  std::int64_t arrive_by_ns_ = 0;
};

/// One ping through the acoustic channel.
struct PingOutcome {
  enum class Kind { kDelivered, kLost, kFalse, kMultipath, kBlackout, kOutOfRange };
  Kind kind = Kind::kLost;
  std::optional<est::RangeObs> obs;  ///< what the AUV receives, if anything
  double true_slant_m = 0.0;
  double travel_time_s = 0.0;
};

/// One-way travel time between a beacon transmitting at t_k and the AUV receiving at t_k + tau
/// (synchronised clocks): tau solves |p_auv(t_k + tau) - p_beacon(t_k)| = c_true tau, the AUV
/// moving at its velocity of t_k over tau. The AUV converts tau with the assumed sound speed
/// and adds range noise; faults replace or shift the range. Each ping draws the same number of
/// variates whatever its outcome, so worlds with identical seeds stay aligned.
class AcousticChannel {
 public:
  AcousticChannel(const AcousticSpec& spec, std::uint64_t seed, const std::string& name);
  PingOutcome ping(std::int64_t t_ns, const Eigen::Vector3d& beacon_true_m,
                   const Eigen::Vector3d& beacon_reported_m, const AuvState& auv, int beacon_id);

 private:
  const AcousticSpec& spec_;
  Rng rng_;
};

}  // namespace sbnav::sim
