#pragma once
/// @file
/// The estimator bank: DR, EKF and PF side by side on the same inputs, with the fusion rule of
/// the design card: inputs are applied in stamp order, and a range only once DR is known up to
/// its stamp. This is the pure core the estimator component wraps; the simulator drives it
/// directly.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sbnav/estimator/dead_reckoning.hpp"
#include "sbnav/estimator/ekf.hpp"
#include "sbnav/estimator/particle_filter.hpp"
#include "sbnav/estimator/range_model.hpp"

namespace sbnav::est {

struct BankConfig {
  bool dr = true;
  bool ekf = true;
  bool pf = true;
  DrErrorModel dr_model;
  RangeErrorModel range_model;  ///< R_k the filters assume
  EkfConfig ekf_config;
  PfConfig pf_config;
  Eigen::Vector2d initial_m = Eigen::Vector2d::Zero();  ///< prior position (dive point)
  double initial_sigma_m = 5.0;                         ///< 1-sigma of the prior, per axis
  std::uint64_t pf_seed = 1;
};

/// An estimate at an instant.
struct Estimate {
  std::string estimator;
  std::int64_t stamp_ns = 0;
  Eigen::Vector2d x_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d p_m2 = Eigen::Matrix2d::Zero();
  double n_eff = 0.0;  ///< PF only
  bool initialised = true;
  double depth_m = 0.0;                ///< measured depth at the instant
  std::uint64_t ranges_accepted = 0;   ///< by this estimator, up to the instant
  std::uint64_t ranges_rejected = 0;
  /// The last range this estimator processed up to the instant (ranges the bank dropped as
  /// invalid or late never reach a filter and are not counted here). Without one (always for
  /// "dr"): stamp 0, not accepted, empty reason, NaNs; a rejection always has a reason.
  std::int64_t last_range_stamp_ns = 0;
  bool last_range_accepted = false;
  std::string last_range_reason;  ///< empty when accepted, else UpdateResult::reason
  double last_range_innovation_m = std::numeric_limits<double>::quiet_NaN();
  double last_range_nis = std::numeric_limits<double>::quiet_NaN();  ///< EKF only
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
  std::uint64_t pf_resamples = 0;
};

/// Where each estimator stood at a checkpoint, for a restarted estimator process to carry on.
struct ResumeState {
  struct Entry {
    Eigen::Vector2d x_m = Eigen::Vector2d::Zero();
    Eigen::Matrix2d p_m2 = Eigen::Matrix2d::Identity();
    bool initialised = true;
  };
  std::int64_t stamp_ns = 0;   ///< the instant of the entries
  double speed_mps = 0.0;      ///< DR velocity at it: carries the positions over the gap
  double heading_rad = 0.0;
  /// Extra 1-sigma speed error over the gap (the AUV may have turned or changed speed while
  /// nobody was dead reckoning): adds (gap_speed_sigma_mps * gap)^2 per axis.
  double gap_speed_sigma_mps = 0.3;
  std::map<std::string, Entry> estimators;  ///< by name: dr, ekf, pf
};

class EstimatorBank {
 public:
  explicit EstimatorBank(BankConfig cfg);

  /// Before the first DR sample: start from `r` instead of the prior. At the first sample
  /// (stamp t) every estimator's position is carried from r.stamp_ns to t with r's velocity
  /// and its covariance grown by the gap's uncertainty; the EKF starts from it, the PF from a
  /// disc of 2.5 sigma around it (a PF not yet initialised stays so, to ring-initialise on the
  /// next range), DR from it. Throws std::logic_error after the first sample.
  void resume(const ResumeState& r);

  /// Adds a DR sample, then applies every queued range that DR now covers.
  /// Returns the outcomes of the ranges applied.
  std::vector<RangeOutcome> add_dr(const DrSample& s);
  /// Queues a range; it is applied once DR covers its stamp.
  std::vector<RangeOutcome> add_range(const RangeObs& obs);

  /// Names of the enabled estimators, in a fixed order (dr, ekf, pf).
  const std::vector<std::string>& names() const { return names_; }
  /// Estimate of each enabled estimator at `t_ns` (must be covered by DR).
  std::vector<Estimate> estimates_at(std::int64_t t_ns) const;
  std::optional<Estimate> estimate_at(const std::string& estimator, std::int64_t t_ns) const;

  const BankCounters& counters() const { return counters_; }
  const DeadReckoner& dead_reckoner() const { return dr_; }
  const ParticleFilter* particle_filter() const { return pf_.get(); }
  const Ekf* ekf() const { return ekf_.get(); }

 private:
  std::vector<RangeOutcome> drain();
  void apply(const RangeObs& obs, std::vector<RangeOutcome>& out);
  void record(const std::string& name, std::int64_t stamp_ns, const UpdateResult& r,
              std::vector<RangeOutcome>& out);

  BankConfig cfg_;
  DeadReckoner dr_;
  std::unique_ptr<Ekf> ekf_;
  std::unique_ptr<ParticleFilter> pf_;
  std::vector<std::string> names_;
  std::vector<RangeObs> pending_;  // sorted by stamp
  std::int64_t last_update_ns_ = 0;
  bool started_ = false;
  Eigen::Matrix2d p0_ = Eigen::Matrix2d::Identity();
  Eigen::Vector2d dr_origin_m_ = Eigen::Vector2d::Zero();  ///< where the "dr" estimate starts
  std::optional<ResumeState> resume_;
  void apply_resume(std::int64_t t_ns);
  BankCounters counters_;
  std::map<std::string, RangeOutcome> last_outcome_;  // per estimator; all at or before any
                                                      // instant estimate_at() accepts
};

}  // namespace sbnav::est
