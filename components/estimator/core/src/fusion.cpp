#include "sbnav/estimator/fusion.hpp"

#include <algorithm>
#include <cmath>

namespace sbnav::estimator {

FusionEstimator::FusionEstimator(BankConfig bank, FusionConfig cfg) : cfg_(cfg), bank_(bank) {}

bool FusionEstimator::repeated(std::int64_t stamp_ns, std::int64_t& last_ns) {
  if (stamp_ns <= last_ns) {
    ++counters_.inputs_repeated;
    return true;
  }
  last_ns = stamp_ns;
  return false;
}

void FusionEstimator::on_velocity(std::int64_t stamp_ns, double speed_mps, bool valid, bool water_track) {
  if (!std::isfinite(speed_mps) || std::fabs(speed_mps) > 50.0) {
    ++counters_.inputs_rejected;
    return;
  }
  if (repeated(stamp_ns, last_velocity_ns_)) return;
  auto& p = partial_[stamp_ns];
  p.speed = speed_mps;
  p.valid = valid;
  p.water_track = water_track;
  complete(stamp_ns);
}

void FusionEstimator::on_attitude(std::int64_t stamp_ns, double heading_rad) {
  if (!std::isfinite(heading_rad) || std::fabs(heading_rad) > 100.0) {
    ++counters_.inputs_rejected;
    return;
  }
  if (repeated(stamp_ns, last_attitude_ns_)) return;
  partial_[stamp_ns].heading = heading_rad;
  complete(stamp_ns);
}

void FusionEstimator::on_depth(std::int64_t stamp_ns, double depth_m) {
  if (!std::isfinite(depth_m) || depth_m < -100.0 || depth_m > 12000.0) {
    ++counters_.inputs_rejected;
    return;
  }
  if (repeated(stamp_ns, last_depth_ns_)) return;
  partial_[stamp_ns].depth = depth_m;
  complete(stamp_ns);
}

void FusionEstimator::complete(std::int64_t stamp_ns) {
  auto it = partial_.find(stamp_ns);
  const Partial& p = it->second;
  if (!p.speed || !p.heading || !p.depth) return;
  // Older partial samples can no longer complete: each stream is in order.
  counters_.dr_incomplete += static_cast<std::uint64_t>(std::distance(partial_.begin(), it));
  DrSample s;
  s.stamp_ns = stamp_ns;
  if (p.valid) {
    last_valid_speed_mps_ = *p.speed;
  } else {
    ++counters_.dr_invalid_velocity;  // no bottom lock: hold the last valid speed
  }
  s.speed_mps = p.valid ? *p.speed : last_valid_speed_mps_;
  s.heading_rad = *p.heading;
  s.depth_m = *p.depth;
  s.water_track = p.water_track;
  partial_.erase(partial_.begin(), std::next(it));
  if (bank_.dead_reckoner().empty() && cfg_.output_period_ns > 0) {
    // The first output instant DR can cover: ceil(stamp / period) * period.
    const std::int64_t period = cfg_.output_period_ns;
    const std::int64_t from = outputs_after_ns_ == INT64_MIN ? stamp_ns : std::max(stamp_ns, outputs_after_ns_ + 1);
    const std::int64_t first = (from / period + (from % period > 0 ? 1 : 0)) * period;
    next_output_ns_ = std::max(next_output_ns_, first);
  }
  last_sample_ = s;
  bank_.add_dr(s);
  process();
}

void FusionEstimator::on_range(const RangeInput& r) {
  const bool measured = r.status == RangeInput::Status::kMeasured;
  if (measured && (!std::isfinite(r.obs.range_m) || !(r.obs.range_m > 0.0) || !r.obs.beacon_m.allFinite() ||
                   r.obs.stamp_ns < r.transmit_ns)) {
    ++counters_.inputs_rejected;
  } else if (r.status != RangeInput::Status::kSchedule) {
    // One message per cycle and beacon, in transmission order. (Schedule-only messages only
    // raise the next ping time: repeating one changes nothing.)
    auto last = last_transmit_ns_.try_emplace(r.obs.beacon_id, INT64_MIN).first;
    if (repeated(r.transmit_ns, last->second)) return;
    if (measured) ranges_.emplace(r.obs.stamp_ns, r.obs);
    else ++counters_.ranges_failed;
  }
  auto& next = next_ping_[r.obs.beacon_id];
  next = std::max(next, r.next_ping_ns);
  process();
}

bool FusionEstimator::scheduled_past(std::int64_t t_ns) const {
  if (!cfg_.wait_for_schedule) return true;
  if (next_ping_.empty()) return false;
  for (const auto& [beacon, next] : next_ping_) {
    if (next < t_ns) return false;
  }
  return true;
}

void FusionEstimator::process() {
  if (bank_.dead_reckoner().empty()) return;
  const std::int64_t covered = bank_.dead_reckoner().last_stamp_ns();
  for (;;) {
    const bool have_range = !ranges_.empty();
    const bool have_output = cfg_.output_period_ns > 0;
    const std::int64_t tr = have_range ? ranges_.begin()->first : INT64_MAX;
    const std::int64_t to = have_output ? next_output_ns_ : INT64_MAX;
    if (!have_range && !have_output) return;
    const bool range_first = tr <= to;  // ranges before outputs at equal times
    const std::int64_t t = range_first ? tr : to;
    if (t > covered) return;
    if (!scheduled_past(t) &&
        (cfg_.max_schedule_wait_ns <= 0 || covered - t < cfg_.max_schedule_wait_ns))
      return;
    if (range_first) {
      bank_.add_range(ranges_.begin()->second);
      ranges_.erase(ranges_.begin());
    } else {
      for (auto& e : bank_.estimates_at(t)) ready_.push_back(std::move(e));
      next_output_ns_ += cfg_.output_period_ns;
    }
  }
}

std::vector<Estimate> FusionEstimator::take_ready() {
  std::vector<Estimate> out;
  out.swap(ready_);
  return out;
}

}  // namespace sbnav::estimator
