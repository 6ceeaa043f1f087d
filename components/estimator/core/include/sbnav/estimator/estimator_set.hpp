#pragma once
/// @file
/// An estimator set as configuration files write it: the `estimators:` list of named entries,
/// each with its type, its own DR and range error models and its type's settings. Read by the
/// mission loader; turned into the bank of one vehicle by bank_config().
///
///     estimators:
///       - {name: dr, type: dr}
///       - {name: ekf, type: ekf, gate_nis: 25, dr_model: {...}, range_model: {...}}
///       - {name: pf10k, type: pf, particles: 10000}
///
/// The map form of earlier missions (`dr: true`, `ekf: {enabled, gate_nis}`, `pf: {enabled,
/// ...}`, one `dr_model` and `range_model` for all) is still read, as the list dr, ekf, pf of
/// the enabled ones with the shared models: bags carry it in their mission metadata.

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "sbnav/common/yaml_schema.hpp"
#include "sbnav/estimator/bank.hpp"
#include "sbnav/estimator/estimator.hpp"

namespace sbnav::estimator {

/// One entry of `estimators:`, as written.
struct EstimatorEntry {
  std::string name;
  std::string type;
  std::optional<DrErrorModel> dr_model;        ///< absent: the vehicle's own sensor errors
  std::optional<RangeErrorModel> range_model;  ///< absent: the acoustic channel's noise
  std::shared_ptr<const EstimatorSettings> settings;  ///< read by the type
  /// From the entry's range_model (sound_speed_assumed_mps, sound_speed_profile); none: the
  /// ranges as measured.
  std::optional<SoundSpeedConfig> sound_speed;
};

/// Reads `key` of `parent`: a list of entries, or the map form (see the file comment). Absent:
/// the map form's defaults (dr, ekf, pf). Errors (unknown type or key, a repeated or invalid
/// name, an empty list) throw yaml::SchemaError with file:line:column.
std::vector<EstimatorEntry> read_estimators(yaml::Section& parent, const std::string& key);

/// Name of the random stream of `set[i]` on `vehicle`: "<type>/<vehicle>" for the first entry
/// of its type (so "pf/auv1" stays the stream of a mission's first PF, as it was before the
/// list), "estimator/<name>/<vehicle>" for the others.
std::string random_stream(const std::vector<EstimatorEntry>& set, std::size_t i,
                          const std::string& vehicle);

/// The bank of `vehicle`: the entries whose names are in `enabled`, in the set's order. An
/// entry without models of its own assumes `vehicle_dr` and `channel_range`; each one's seed is
/// stream_seed(mission_seed, random_stream()).
BankConfig bank_config(const std::vector<EstimatorEntry>& set, const std::set<std::string>& enabled,
                       const std::string& vehicle, std::uint64_t mission_seed,
                       const DrErrorModel& vehicle_dr, const RangeErrorModel& channel_range,
                       const Prior& prior);

/// A vehicle's estimators from a file of their own: everything its estimator component needs,
/// without a mission (the `estimators` parameter of the estimator component).
///
///     vehicle: auv1             # names its random streams ("pf/auv1"); default: the component's
///     seed: 1                   # of the random streams
///     output_period_s: 5        # an estimate of every estimator at every multiple of it
///     prior: {x_m: 0, y_m: 0, sigma_m: 5}   # the dive point, local frame
///     dr_model: {...}           # assumed by the entries without a dr_model of their own
///     range_model: {...}        # the same for range_model
///     run: [dr, ekf]            # the entries this process runs (default: all)
///     estimators: [...]         # as in a mission (a list, or the map form)
struct VehicleEstimators {
  std::string vehicle;
  std::uint64_t seed = 1;
  std::int64_t output_period_ns = 0;
  Prior prior;
  DrErrorModel dr_model;
  RangeErrorModel range_model;
  std::set<std::string> run;  ///< names, all of `estimators` unless the file says otherwise
  std::vector<EstimatorEntry> estimators;

  /// The bank: bank_config() of the entries in `run`.
  BankConfig bank() const;
};

class VehicleConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads a vehicle's estimators file; errors name file, line, column and key.
VehicleEstimators parse_vehicle_estimators(const std::string& yaml_text, const std::string& source);
VehicleEstimators load_vehicle_estimators(const std::string& path);

}  // namespace sbnav::estimator
