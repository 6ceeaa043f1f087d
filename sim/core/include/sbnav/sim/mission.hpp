#pragma once
/// @file
/// A simulated mission: vehicles, beacons, sensors, acoustic channel and estimator settings.
/// Loaded from YAML by mission_loader.hpp; SI units and radians here, degrees only in YAML.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sbnav/beacon_planner/planner.hpp"
#include "sbnav/estimator/bank.hpp"
#include "sbnav/estimator/estimator_set.hpp"
#include "sbnav/sim/sound_speed.hpp"

namespace sbnav::sim {

struct Waypoint {
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
  double depth_m = 0.0;
  double speed_mps = 1.0;
};

/// What the DVL measures: velocity over ground (bottom) or through the water (water).
enum class DvlTrack { kBottom, kWater };

struct DvlTrackChange {
  std::int64_t t_ns = 0;
  DvlTrack track = DvlTrack::kBottom;
};

struct DvlSpec {
  /// How the track is chosen: fixed `track`, by altitude (bottom lock below
  /// `bottom_lock_range_m` above `seabed_depth_m`), or by the time table `schedule`.
  enum class Switching { kFixed, kAltitude, kSchedule };
  Switching switching = Switching::kFixed;
  DvlTrack track = DvlTrack::kBottom;
  double bottom_lock_range_m = 200.0;
  double seabed_depth_m = 0.0;           ///< the mission's `seabed_depth_m`, for kAltitude
  std::vector<DvlTrackChange> schedule;  ///< from each t_ns on; the first at 0
  double scale_factor = 1.0;             ///< measured velocity = scale_factor * true velocity
};

/// A first-order Gauss-Markov process: stationary sigma, correlation time tau; off at sigma 0.
struct GaussMarkovSpec {
  double sigma = 0.0;
  double tau_s = 3600.0;
};

struct AuvSensors {
  double speed_bias_mps = 0.0;
  double speed_sigma_mps = 0.0;
  double heading_bias_rad = 0.0;
  double heading_sigma_rad = 0.0;
  double depth_sigma_m = 0.0;
  GaussMarkovSpec heading_bias_drift;  ///< sigma in rad, on top of heading_bias_rad
  DvlSpec dvl;
};

/// How an AUV steers to its waypoints: by its true position and heading (the paper's
/// simulation), or by what it believes: its own DR position and the course its compass and
/// DVL show (biases included, white noise filtered out by the autopilot).
enum class Guidance { kTruth, kDr };

struct AuvSpec {
  std::string name;
  Eigen::Vector2d start_m = Eigen::Vector2d::Zero();
  double start_heading_rad = 0.0;
  double start_depth_m = 0.0;
  double start_speed_mps = 1.0;
  std::vector<Waypoint> waypoints;  ///< followed in order; then straight on
  double turn_rate_rad_s = 3.0 * 3.14159265358979323846 / 180.0;
  double depth_rate_mps = 0.5;
  double accept_radius_m = 5.0;
  AuvSensors sensors;
  Guidance guidance = Guidance::kTruth;
  /// Prior given to the estimators: truth at the start + offset + N(0, prior_error_sigma_m).
  Eigen::Vector2d prior_offset_m = Eigen::Vector2d::Zero();
  double prior_error_sigma_m = 0.0;
  double prior_sigma_m = 5.0;  ///< what the estimators assume about the prior (1 sigma)
};

struct RigidPoint {
  double t_s = 0.0;
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
};

/// A rigid orbit: the circle sampled once a second from t = 0 to `last_t_s`, linear in
/// between, like a time table of RigidPoints; the samples are computed when asked for (the
/// table of a 30-day mission would hold 2.6 million points).
struct RigidOrbit {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
  double period_s = 1.0;
  double phase_rad = 0.0;
  double last_t_s = 0.0;  ///< time of the last sample, a whole number of seconds
  /// The sample at `t_s` (a whole number of seconds).
  Eigen::Vector2d sample(double t_s) const {
    const double a = phase_rad + 2.0 * 3.14159265358979323846 * t_s / period_s;
    return center_m + radius_m * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
};

struct BeaconSpec {
  std::string name;
  double depth_m = 1.0;
  double max_speed_mps = 4.0;
  Eigen::Vector2d start_m = Eigen::Vector2d::Zero();
  double gnss_sigma_m = 0.0;
  bool adaptive = true;
  beacon_planner::PlannerConfig planner;
  std::vector<RigidPoint> rigid;    ///< positions versus time (rigid mode), linear in between
  std::optional<RigidOrbit> orbit;  ///< rigid mode: an orbit instead of `rigid`
  std::vector<std::string> serves;  ///< AUVs this beacon ranges to; empty = all
};

struct AcousticSpec {
  std::int64_t cycle_ns = 50 * 1'000'000'000LL;
  std::int64_t slot_ns = 0;  ///< offset between successive (beacon, AUV) pings; 0 = cycle / n
  double sound_speed_true_mps = 1500.0;
  /// When set, travel times follow it (mean slowness of the straight path) instead of
  /// sound_speed_true_mps.
  std::optional<SoundSpeedProfile> sound_speed_profile;
  double sound_speed_assumed_mps = 1500.0;
  estimator::RangeErrorModel noise;  ///< true range noise
  double lost_fraction = 0.0;
  double false_fraction = 0.0;      ///< false response: uniform in (0, max_range_m)
  double multipath_fraction = 0.0;  ///< outlier: + uniform(multipath_min_m, multipath_max_m)
  double multipath_min_m = 5.0;
  double multipath_max_m = 100.0;
  double max_range_m = 5000.0;  ///< beyond it a ping is lost
  /// Acoustic blackouts: no ping is received inside [start, end).
  std::vector<std::pair<std::int64_t, std::int64_t>> blackouts_ns;
};

/// Water current, uniform in space: a mean plus, per component, a Gauss-Markov deviation.
struct CurrentSpec {
  bool enabled = false;
  Eigen::Vector2d mean_mps = Eigen::Vector2d::Zero();  ///< north, east
  GaussMarkovSpec drift;                               ///< sigma in m/s, per component
};

enum class WorldMode { kPerEstimator, kShared };

/// The geodetic origin of the local NED frame (`datum:` in a mission). The default is the one
/// of launch/params (the Novik Bay area), so that a mission without one still has latitudes.
struct Datum {
  double lat_deg = 43.0;
  double lon_deg = 131.9;
  double alt_m = 0.0;  ///< height above the WGS-84 ellipsoid
};

struct Mission {
  std::string name;
  std::string source;  ///< file it was loaded from
  std::uint64_t seed = 1;
  std::int64_t duration_ns = 0;
  std::int64_t dr_period_ns = 100'000'000;
  WorldMode world_mode = WorldMode::kPerEstimator;
  std::string guide = "ekf";  ///< shared world: the estimator whose estimate guides adaptive beacons
  std::vector<AuvSpec> auvs;
  std::vector<BeaconSpec> beacons;
  AcousticSpec acoustic;
  CurrentSpec current;
  double seabed_depth_m = 0.0;  ///< 0: not given
  Datum datum;
  /// In the order they are reported. An entry without a DR model of its own assumes each AUV's
  /// sensor errors, one without a range model the acoustic noise (see estimator::bank_config).
  std::vector<estimator::EstimatorEntry> estimators;
  std::string estimators_yaml;  ///< `estimators:` as written (empty when absent), for vehicle files
};

}  // namespace sbnav::sim
