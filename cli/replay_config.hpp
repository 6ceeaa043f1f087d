#pragma once
/// @file
/// What `sbnav replay` re-runs: one estimator process per (namespace, vehicle) of the bag, each
/// with a vehicle estimators file (estimator::VehicleEstimators), either derived from the mission the
/// bag carries or given with --estimators, then changed by --set overrides.

#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "sbnav/recorder/storage/storage.hpp"
#include "sbnav/sim/mission.hpp"

namespace sbnav::cli {

/// A bad --estimators file or --set override: a usage error (exit 2).
class ReplayConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One estimator process of the replay.
struct ReplayTarget {
  std::string ns, vehicle;
  std::string nav_topic, truth_topic;  ///< truth_topic empty when the bag has no truth
  std::string estimators_yaml;         ///< the vehicle estimators file it runs
  std::string origin;                  ///< "the bag's mission" or the --estimators file
};

/// The sbnav topics of a bag, by what they carry.
struct BagTopics {
  std::set<std::string> sensor_topics;  ///< dvl, attitude, depth, range
  std::set<std::pair<std::string, std::string>> sensor_vehicles;  ///< (ns, vehicle) with sensors
  std::map<recorder::storage::ChannelId, std::string> nav_channels;             ///< NavEstimate channels
  std::map<recorder::storage::ChannelId, std::string> truth_channels;           ///< GroundTruth channels
  std::set<std::string> truth_topics;
  /// SoundSpeedProfile topics: played before the sensors, so that each profile is in the
  /// estimators before any range it covers (they apply it by stamp: the run's result).
  std::set<std::string> sound_speed_topics;
};

BagTopics scan_bag_topics(const std::vector<recorder::storage::ChannelStats>& channels);

/// The targets: with a mission, one per world and AUV as `sbnav run` starts them (their files
/// from the mission, `seed` for the PF streams); without, one per vehicle with sensor topics
/// that an --estimators file names. Each file of `estimators_files` replaces the estimators of
/// the vehicle it names (every namespace of it); a file for a vehicle the bag does not have is
/// an error. Then every --set override ("KEY=VALUE", KEY a dotted path into the file: map keys,
/// list entries by `name` or index, e.g. estimators.pf.particles=3000) is applied to every
/// target's file, and each result is checked against the schema. Throws ReplayConfigError.
std::vector<ReplayTarget> replay_targets(const BagTopics& topics, const sim::Mission* mission,
                                         std::uint64_t seed,
                                         const std::vector<std::string>& estimators_files,
                                         const std::vector<std::string>& sets,
                                         std::vector<std::string>& notes);

/// Applies one "KEY=VALUE" override to a YAML document; throws ReplayConfigError naming it.
std::string apply_set(const std::string& yaml_text, const std::string& key_value);

}  // namespace sbnav::cli
