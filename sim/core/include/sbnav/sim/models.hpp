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
  Eigen::Vector2d current_mps = Eigen::Vector2d::Zero();  ///< of the water around it
  /// Velocity through the water.
  Eigen::Vector2d velocity_mps() const {
    return speed_mps * Eigen::Vector2d(std::cos(heading_rad), std::sin(heading_rad));
  }
  Eigen::Vector2d ground_velocity_mps() const { return velocity_mps() + current_mps; }
};

/// What the AUV believes when it steers by DR (Guidance::kDr).
struct NavBelief {
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
  double course_rad = 0.0;  ///< direction of its velocity over ground as its sensors show it
};

/// First-order Gauss-Markov process x' = -x / tau + w, stepped exactly; starts from its
/// stationary distribution N(0, sigma^2).
class GaussMarkov {
 public:
  GaussMarkov(const GaussMarkovSpec& spec, std::uint64_t seed);
  /// Advances by `dt_s` and returns the new value.
  double step(double dt_s);
  double value() const { return x_; }

 private:
  GaussMarkovSpec spec_;
  Rng rng_;
  double x_ = 0.0;
  double cached_dt_s_ = -1.0, a_ = 0.0, b_ = 0.0;
};

/// The water current of a world: one per world, uniform in space (streams `current/north`,
/// `current/east`).
class WaterCurrent {
 public:
  WaterCurrent(const CurrentSpec& spec, std::uint64_t seed);
  void step(double dt_s);
  Eigen::Vector2d velocity_mps() const;
  bool enabled() const { return spec_.enabled; }

 private:
  CurrentSpec spec_;
  GaussMarkov north_, east_;
};

/// Follows the waypoints: steers towards the next one at most at the turn rate, and integrates
/// the constant-turn-rate arc exactly over each step.
class AuvMotion {
 public:
  explicit AuvMotion(const AuvSpec& spec);
  void step(double dt_s) { step(dt_s, Eigen::Vector2d::Zero(), nullptr); }
  /// One step in water moving at `current_mps`; with `belief` the guidance uses it instead of
  /// the true position and heading.
  void step(double dt_s, const Eigen::Vector2d& current_mps, const NavBelief* belief);
  const AuvState& state() const { return s_; }

 private:
  const AuvSpec& spec_;
  AuvState s_;
};

/// Speed and heading with fixed bias + white noise, depth with white noise; one stream each.
/// The speed comes from the DVL: bottom-track measures the velocity over ground, water-track
/// the velocity through the water; both times the scale factor. The heading bias may drift
/// (Gauss-Markov, stream `auv/<name>/heading_bias`). A DR sample is the measured horizontal
/// velocity in polar form: `speed_mps` its magnitude, `heading_rad` its direction, i.e. the
/// compass heading plus the drift angle the DVL sees (zero unless a current pushes the AUV
/// sideways under bottom-track).
class DrSensorModel {
 public:
  DrSensorModel(const AuvSensors& sensors, std::uint64_t seed, const std::string& name);
  estimator::DrSample sample(std::int64_t t_ns, const AuvState& truth);
  /// Track the DVL used for the last sample.
  DvlTrack last_track() const { return last_track_; }
  /// Direction of the last sample without its white noise (what the autopilot steers by).
  double last_course_rad() const { return last_course_rad_; }
  /// Speed of the last sample without its white noise (scale factor and bias in): with
  /// last_course_rad(), what a noise-free DR integrates (the posterior bound's prediction).
  double last_clean_speed_mps() const { return last_clean_speed_mps_; }
  const AuvSensors& spec() const { return sensors_; }
  /// Current value of the drifting part of the heading bias (rad).
  double heading_bias_drift_rad() const { return heading_drift_.value(); }

 private:
  DvlTrack track_at(std::int64_t t_ns, double depth_m) const;

  AuvSensors sensors_;
  Rng speed_rng_, heading_rng_, depth_rng_;
  GaussMarkov heading_drift_;
  bool drift_on_;
  std::int64_t last_t_ns_ = 0;
  bool sampled_ = false;
  DvlTrack last_track_ = DvlTrack::kBottom;
  double last_course_rad_ = 0.0;
  double last_clean_speed_mps_ = 0.0;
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
  std::optional<estimator::RangeObs> obs;  ///< what the AUV receives, if anything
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
