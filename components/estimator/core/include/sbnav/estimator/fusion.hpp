#pragma once
/// @file
/// The estimator component's input logic, free of middleware: joins the DR sensor streams into
/// DR samples, orders ranges and output instants by stamp, and decides when each may be applied
/// so that the output depends only on the inputs, never on how transport interleaved them.
///
/// Rules:
/// - a DR sample is complete when velocity, attitude and depth of the same stamp are in
///   (each stream arrives in order: DDS reliable, one writer);
/// - a sample not later than the last one of its stream (a DR stream; a range or failed cycle
///   of the same beacon not transmitted after the last one) is a repeat: counted
///   (`inputs_repeated`) and dropped. A restarted source (the simulator resuming, a driver
///   reconnecting) re-sends its last samples; applying a range twice would count it twice;
/// - a range, or an output instant, at time t is processed once DR covers t and the ranging
///   schedule guarantees no range stamped before t is still to come: every AcousticRange
///   (measured, failed or schedule-only) carries the next ping time of its beacon, and a
///   range's stamp is never before its transmission;
/// - at equal times ranges come before output instants (as in the in-process simulator).
/// With `wait_for_schedule` false (live use without a schedule) ranges and outputs go as soon
/// as DR covers them, and a range older than the last one applied is counted late and dropped.
/// `max_schedule_wait_ns` bounds the wait for the schedule in live use: once DR has run that
/// far past an instant, it is processed even though a range may still come (a dead modem must
/// not stop the estimates; a range that comes later is counted late). 0: wait for ever, as
/// simulation and replay need for their bit-for-bit results.
/// Output instants start at the first multiple of `output_period_ns` that DR covers: a
/// vehicle's clock (UTC) starts wherever it is, the simulator's at 0.

#include <algorithm>
#include <climits>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sbnav/estimator/bank.hpp"

namespace sbnav::estimator {

struct FusionConfig {
  std::int64_t output_period_ns = 0;  ///< estimates at every multiple of it (0: none)
  bool wait_for_schedule = true;
  std::int64_t max_schedule_wait_ns = 0;  ///< see above; 0: no limit
};

/// A range message as the modem driver (or simulator) publishes it.
struct RangeInput {
  enum class Status { kMeasured = 0, kFailed = 1, kSchedule = 2 };
  Status status = Status::kMeasured;
  std::int64_t transmit_ns = 0;
  std::int64_t next_ping_ns = 0;
  RangeObs obs;
};

struct FusionCounters {
  std::uint64_t dr_incomplete = 0;   ///< partial DR samples dropped (a stream lost a sample)
  std::uint64_t dr_invalid_velocity = 0;
  std::uint64_t ranges_failed = 0;   ///< cycles the modem reported without a range
  std::uint64_t inputs_rejected = 0; ///< non-finite or absurd values at the input
  std::uint64_t inputs_repeated = 0; ///< samples not later than their stream's last (dropped)
};

class FusionEstimator {
 public:
  FusionEstimator(BankConfig bank, FusionConfig cfg);

  /// `water_track`: the velocity is through the water, not over ground (DrSample::water_track).
  void on_velocity(std::int64_t stamp_ns, double speed_mps, bool valid, bool water_track = false);
  void on_attitude(std::int64_t stamp_ns, double heading_rad);
  void on_depth(std::int64_t stamp_ns, double depth_m);
  void on_range(const RangeInput& r);

  /// A sound speed profile from a CTD, from `stamp_ns` on (EstimatorBank::add_sound_speed):
  /// the ranges waiting here are corrected by their own stamps, so the outcome does not depend
  /// on when it arrived among them. Returns why it was refused (counted), or "".
  std::string on_sound_speed(std::int64_t stamp_ns, const std::vector<double>& depth_m,
                             const std::vector<double>& c_mps) {
    return bank_.add_sound_speed(stamp_ns, depth_m, c_mps);
  }

  /// Estimates that became ready since the last call, in stamp order (all estimators per
  /// instant).
  std::vector<Estimate> take_ready();

  /// A restarted estimator process: carry on from a checkpoint (see EstimatorBank::resume).
  /// Outputs then start after the first DR sample, never at or before the checkpoint.
  void resume(const ResumeState& r) {
    bank_.resume(r);
    outputs_after_ns_ = r.stamp_ns;
  }
  /// The last complete DR sample (stamp 0 before the first).
  const DrSample& last_sample() const { return last_sample_; }

  const EstimatorBank& bank() const { return bank_; }
  const FusionCounters& counters() const { return counters_; }
  std::int64_t next_output_ns() const { return next_output_ns_; }

 private:
  struct Partial {
    std::optional<double> speed, heading, depth;
    bool valid = true;
    bool water_track = false;
  };
  void complete(std::int64_t stamp_ns);
  void process();
  bool scheduled_past(std::int64_t t_ns) const;

  FusionConfig cfg_;
  EstimatorBank bank_;
  std::map<std::int64_t, Partial> partial_;
  std::multimap<std::int64_t, RangeObs> ranges_;  // waiting, by stamp
  std::map<int, std::int64_t> next_ping_;         // per beacon
  std::map<int, std::int64_t> last_transmit_ns_;  // per beacon: the last cycle received
  std::int64_t last_velocity_ns_ = INT64_MIN, last_attitude_ns_ = INT64_MIN, last_depth_ns_ = INT64_MIN;
  /// True (and counted) when `stamp_ns` is not after `last_ns`; else `last_ns` = `stamp_ns`.
  bool repeated(std::int64_t stamp_ns, std::int64_t& last_ns);
  std::int64_t next_output_ns_ = 0;
  double last_valid_speed_mps_ = 0.0;
  DrSample last_sample_;
  std::int64_t outputs_after_ns_ = INT64_MIN;  ///< resumed: instants up to it were published
  std::vector<Estimate> ready_;
  FusionCounters counters_;
};

}  // namespace sbnav::estimator
