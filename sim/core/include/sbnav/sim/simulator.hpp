#pragma once
/// @file
/// The in-process simulation of a mission (`sbnav sim`): truth, sensors, acoustic channel,
/// beacons and the estimator banks, stepped at the DR rate.
///
/// World modes. Per-estimator (the paper's section 2): one world per filter, each with its own
/// AUVs and beacons whose initial positions, parameters and noise seeds are identical; a world's
/// adaptive beacons follow that world's filter. Plain DR does not depend on the beacons, so it is
/// the same in every world and is reported from the first. Shared: one world, every estimator
/// sees the same ranges, adaptive beacons follow `guide`.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sbnav/estimator/aug_model.hpp"
#include "sbnav/estimator/bank.hpp"
#include "sbnav/sim/mission.hpp"

namespace sbnav::sim {

/// An estimate compared with the truth at one evaluation instant.
struct Sample {
  std::int64_t t_ns = 0;
  Eigen::Vector2d est_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d truth_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d p_m2 = Eigen::Matrix2d::Zero();
  double n_eff = 0.0;
  /// The estimator's states beyond the position (none for the paper's filters), and the truth
  /// of each, in the same order: NaN for a state the simulator does not know by that name.
  std::vector<estimator::ExtraState> extra;
  std::vector<double> extra_truth;
};

/// The true values of the states the augmented estimators carry, for one AUV at one instant,
/// in estimator::AugState order (names by estimator::aug_state_name).
struct ExtraTruth {
  double speed_bias_mps = 0.0;    ///< the speed sensor's bias
  double speed_scale = 0.0;       ///< the DVL's scale factor - 1
  double heading_bias_rad = 0.0;  ///< fixed bias + its Gauss-Markov drift
  /// The water's, whether or not DR feels it: the current states move the AUV only while the
  /// DVL tracks the water (aug_model.hpp), so the water's current is their truth throughout.
  double current_n_mps = 0.0;
  double current_e_mps = 0.0;
  double range_scale = 1.0;       ///< true / assumed effective sound speed, last ping
  /// The last ping's path (before the first: the AUV's start depth and its first beacon's), for
  /// the range scale of an estimator that corrects with a profile of its own.
  double ping_beacon_depth_m = 0.0;
  double ping_auv_depth_m = 0.0;
  /// The value of the state called `name`, NaN for a name it does not know, for an estimator
  /// with the sound speed settings `ss` (none: it uses the ranges as measured).
  double value(const std::string& name, const std::optional<estimator::SoundSpeedConfig>& ss = std::nullopt) const;
  /// The range scale an estimator sees: for one that corrects each range with its profile
  /// (sound_speed_correction.hpp), true over its profile's effective speed; else range_scale.
  double range_scale_for(const std::optional<estimator::SoundSpeedConfig>& ss) const;
};

struct Series {
  std::string vehicle;
  std::string estimator;
  std::string world;  ///< which world produced it ("shared" or the guiding filter's name)
  std::vector<Sample> samples;
  /// The posterior bound of the estimator's model along this world's truth (bound_tracker.hpp):
  /// the trace of its position block at each instant of `samples`; empty without a model.
  std::vector<double> bound_trace_m2;
  std::vector<std::string> bound_states;  ///< the bounded model's states, with units
};

/// What the acoustic channel did, per world and AUV.
struct AcousticCounters {
  std::uint64_t pings = 0;
  std::uint64_t delivered = 0;
  std::uint64_t lost = 0;
  std::uint64_t false_responses = 0;
  std::uint64_t multipath = 0;
  std::uint64_t blackout = 0;
  std::uint64_t out_of_range = 0;
};

struct WorldReport {
  std::string world;
  std::string vehicle;
  AcousticCounters acoustic;
  estimator::BankCounters bank;
};

struct MissionResult {
  std::string mission;
  std::uint64_t seed = 0;
  std::int64_t duration_ns = 0;
  double wall_s = 0.0;
  std::vector<Series> series;
  std::vector<WorldReport> reports;
};

/// Evaluation instants: every ranging cycle, plus every full hour.
std::vector<std::int64_t> evaluation_times(const Mission& m);

/// Runs the mission with `seed` (the mission's own seed is ignored). `progress` gets the
/// fraction done, about a hundred times per run.
MissionResult run_mission(const Mission& m, std::uint64_t seed,
                          const std::function<void(double)>& progress = {});
/// The same, with the bounds of the models `models` gives (bound_tracker.hpp) instead of the
/// estimator types' own: what-if bounds along the same truth (the estimates do not change).
MissionResult run_mission(const Mission& m, std::uint64_t seed,
                          const std::function<std::optional<estimator::AugModelConfig>(const estimator::EstimatorConfig&)>& models);

}  // namespace sbnav::sim
