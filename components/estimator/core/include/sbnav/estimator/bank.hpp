#pragma once
/// @file
/// The estimator bank: any number of estimators (estimator.hpp, built by type through
/// registry.hpp) side by side on the same inputs, with the fusion rule of the design card:
/// inputs are applied in stamp order, and a range only once DR is known up to its stamp. This
/// is the pure core the estimator component wraps; the simulator drives it directly.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sbnav/estimator/dead_reckoning.hpp"
#include "sbnav/estimator/estimator.hpp"
#include "sbnav/estimator/range_model.hpp"
#include "sbnav/estimator/sound_speed_correction.hpp"

namespace sbnav::estimator {

/// The estimators of one vehicle, in the order they are reported (names unique), and the prior
/// they share.
struct BankConfig {
  std::vector<EstimatorConfig> estimators;
  Eigen::Vector2d initial_m = Eigen::Vector2d::Zero();  ///< prior position (dive point)
  double initial_sigma_m = 5.0;                         ///< 1-sigma of the prior, per axis
};

/// An estimate at an instant.
struct Estimate {
  std::string estimator;
  std::int64_t stamp_ns = 0;
  Eigen::Vector2d x_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d p_m2 = Eigen::Matrix2d::Zero();
  double n_eff = 0.0;  ///< particle filters only
  bool initialised = true;
  std::vector<ExtraState> extra;       ///< states beyond the position (none for the paper's)
  double depth_m = 0.0;                ///< measured depth at the instant
  std::uint64_t ranges_accepted = 0;   ///< by this estimator, up to the instant
  std::uint64_t ranges_rejected = 0;
  /// The last range this estimator processed up to the instant (ranges the bank dropped as
  /// invalid or late never reach a filter and are not counted here). Without one (always for
  /// an estimator that uses no range, such as "dr"): stamp 0, not accepted, empty reason, NaNs;
  /// a rejection always has a reason.
  std::int64_t last_range_stamp_ns = 0;
  bool last_range_accepted = false;
  std::string last_range_reason;  ///< empty when accepted, else UpdateResult::reason
  double last_range_innovation_m = std::numeric_limits<double>::quiet_NaN();
  double last_range_nis = std::numeric_limits<double>::quiet_NaN();  ///< EKF-like filters only
};

struct RangeOutcome {
  std::string estimator;
  std::int64_t stamp_ns = 0;
  UpdateResult result;
};

/// Counters per estimator.
struct BankCounters {
  std::uint64_t ranges_in = 0;
  std::uint64_t ranges_late = 0;     ///< older than the last applied range: dropped, counted
  std::uint64_t ranges_invalid = 0;  ///< NaN, negative, zero
  std::uint64_t dr_rejected = 0;     ///< non-finite or out-of-order DR samples
  std::map<std::string, std::uint64_t> accepted;
  std::map<std::string, std::map<std::string, std::uint64_t>> rejected;  ///< by reason
  std::uint64_t pf_resamples = 0;  ///< resamplings, summed over the estimators that resample
  std::uint64_t sound_speed_profiles = 0;  ///< taken from the topic (add_sound_speed)
  std::uint64_t sound_speed_rejected = 0;  ///< invalid: not taken
  /// Stamped before a range already applied: those ranges kept the old profile (a replay,
  /// which has the profile from the start, differs there).
  std::uint64_t sound_speed_late = 0;
};

/// Where each estimator stood at a checkpoint, for a restarted estimator process to carry on.
struct ResumeState {
  using Entry = Checkpoint;
  std::int64_t stamp_ns = 0;   ///< the instant of the entries
  double speed_mps = 0.0;      ///< DR velocity at it: carries the positions over the gap
  double heading_rad = 0.0;
  /// Extra 1-sigma speed error over the gap (the AUV may have turned or changed speed while
  /// nobody was dead reckoning): adds (gap_speed_sigma_mps * gap)^2 per axis.
  double gap_speed_sigma_mps = 0.3;
  std::map<std::string, Entry> estimators;  ///< by estimator name
};

class EstimatorBank {
 public:
  /// Builds every estimator by its type; throws UnknownEstimatorType (registry.hpp) for an
  /// unknown type and std::invalid_argument for a repeated name.
  explicit EstimatorBank(BankConfig cfg);

  /// Before the first DR sample: start from `r` instead of the prior. At the first sample
  /// (stamp t) every estimator's position in `r` is carried from r.stamp_ns to t with r's
  /// velocity and its covariance grown by the gap's uncertainty, and the estimator resumes from
  /// it (Estimator::resume: the EKF and DR start from it, the PF from a disc of 2.5 sigma around
  /// it; a PF not yet initialised stays so, to ring-initialise on the next range). Estimators
  /// not in `r` start from the prior. Throws std::logic_error after the first sample.
  void resume(const ResumeState& r);

  /// Adds a DR sample, then applies every queued range that DR now covers.
  /// Returns the outcomes of the ranges applied.
  std::vector<RangeOutcome> add_dr(const DrSample& s);
  /// Queues a range; it is applied once DR covers its stamp.
  std::vector<RangeOutcome> add_range(const RangeObs& obs);

  /// A sound speed profile (from a CTD) for every estimator with a sound_speed config, from
  /// `stamp_ns` on (sound_speed_correction.hpp). Returns why it was rejected (counted), or "".
  std::string add_sound_speed(std::int64_t stamp_ns, const std::vector<double>& depth_m,
                              const std::vector<double>& c_mps);

  /// Names of the estimators, in the order of the config.
  const std::vector<std::string>& names() const { return names_; }
  /// Estimate of each estimator at `t_ns` (must be covered by DR).
  std::vector<Estimate> estimates_at(std::int64_t t_ns) const;
  std::optional<Estimate> estimate_at(const std::string& estimator, std::int64_t t_ns) const;

  const BankCounters& counters() const { return counters_; }
  /// Dead reckoning with the first estimator's DR model (positions and coverage are the same
  /// for every model).
  const DeadReckoner& dead_reckoner() const { return drs_.front(); }
  /// The estimator called `name`, or nullptr.
  const Estimator* estimator(const std::string& name) const;

 private:
  std::vector<RangeOutcome> drain();
  void apply(const RangeObs& obs, std::vector<RangeOutcome>& out);
  void record(const std::string& name, std::int64_t stamp_ns, const UpdateResult& r,
              std::vector<RangeOutcome>& out);

  struct Slot {
    EstimatorConfig config;
    std::unique_ptr<Estimator> estimator;
    std::size_t dr = 0;  ///< index into drs_ of the dead reckoner with its DR model
  };
  std::vector<Slot> slots_;
  std::vector<DeadReckoner> drs_;  ///< one per distinct DR model, never empty
  std::vector<std::string> names_;
  std::vector<RangeObs> pending_;  // sorted by stamp
  std::int64_t last_update_ns_ = 0;
  bool started_ = false;
  std::optional<ResumeState> resume_;
  void apply_resume(std::int64_t t_ns);
  BankCounters counters_;
  ProfileTimeline sound_speed_;  // from the topic
  bool ranges_applied_ = false;  // last_update_ns_ is then the last applied range's stamp
  std::map<std::string, RangeOutcome> last_outcome_;  // per estimator; all at or before any
                                                      // instant estimate_at() accepts
};

}  // namespace sbnav::estimator
