#include "sbnav/sim/models.hpp"

#include <algorithm>
#include <cmath>

#include "sbnav/common/units.hpp"

namespace sbnav::sim {

AuvMotion::AuvMotion(const AuvSpec& spec) : spec_(spec) {
  s_.xy_m = spec.start_m;
  s_.heading_rad = spec.start_heading_rad;
  s_.speed_mps = spec.start_speed_mps;
  s_.depth_m = spec.start_depth_m;
}

GaussMarkov::GaussMarkov(const GaussMarkovSpec& spec, std::uint64_t seed)
    : spec_(spec), rng_(seed) {
  if (spec_.sigma > 0.0) x_ = spec_.sigma * rng_.normal();
}

double GaussMarkov::step(double dt_s) {
  if (!(spec_.sigma > 0.0)) return x_;
  if (dt_s != cached_dt_s_) {
    cached_dt_s_ = dt_s;
    a_ = std::exp(-dt_s / spec_.tau_s);
    b_ = spec_.sigma * std::sqrt(1.0 - a_ * a_);
  }
  x_ = a_ * x_ + b_ * rng_.normal();
  return x_;
}

WaterCurrent::WaterCurrent(const CurrentSpec& spec, std::uint64_t seed)
    : spec_(spec),
      north_(spec.drift, stream_seed(seed, "current/north")),
      east_(spec.drift, stream_seed(seed, "current/east")) {}

void WaterCurrent::step(double dt_s) {
  if (!spec_.enabled) return;
  north_.step(dt_s);
  east_.step(dt_s);
}

Eigen::Vector2d WaterCurrent::velocity_mps() const {
  if (!spec_.enabled) return Eigen::Vector2d::Zero();
  return spec_.mean_mps + Eigen::Vector2d(north_.value(), east_.value());
}

void AuvMotion::step(double dt, const Eigen::Vector2d& current, const NavBelief* belief) {
  // Steered by the truth, or by what the AUV believes; the turn acts on the true heading.
  const Eigen::Vector2d& pos = belief ? belief->xy_m : s_.xy_m;
  const double course = belief ? belief->course_rad : s_.heading_rad;
  double turn = 0.0;
  double depth_target = s_.depth_m;
  while (s_.waypoint < spec_.waypoints.size()) {
    const Waypoint& wp = spec_.waypoints[s_.waypoint];
    const Eigen::Vector2d rel = wp.xy_m - pos;
    const double dist = rel.norm();
    const double turn_radius = s_.speed_mps / spec_.turn_rate_rad_s;
    const Eigen::Vector2d fwd(std::cos(course), std::sin(course));
    // Reached, or passed within reach of the turning circle.
    if (dist < spec_.accept_radius_m || (rel.dot(fwd) < 0.0 && dist < 2.0 * turn_radius)) {
      ++s_.waypoint;
      continue;
    }
    const double want = std::atan2(rel.y(), rel.x());
    const double err = std::remainder(want - course, 2.0 * kPi);
    const double max_turn = spec_.turn_rate_rad_s * dt;
    turn = std::clamp(err, -max_turn, max_turn);
    s_.speed_mps = wp.speed_mps;
    depth_target = wp.depth_m;
    break;
  }
  const double v = s_.speed_mps;
  const double h0 = s_.heading_rad;
  if (std::fabs(turn) < 1e-12) {
    s_.xy_m += v * dt * Eigen::Vector2d(std::cos(h0), std::sin(h0));
  } else {
    // x' = v cos(h0 + w t), y' = v sin(h0 + w t), integrated exactly over dt.
    const double w = turn / dt;
    s_.xy_m += (v / w) * Eigen::Vector2d(std::sin(h0 + turn) - std::sin(h0),
                                         std::cos(h0) - std::cos(h0 + turn));
  }
  if (current.x() != 0.0 || current.y() != 0.0) s_.xy_m += current * dt;
  s_.current_mps = current;
  s_.heading_rad = std::remainder(h0 + turn, 2.0 * kPi);
  const double max_dz = spec_.depth_rate_mps * dt;
  s_.depth_m += std::clamp(depth_target - s_.depth_m, -max_dz, max_dz);
}

DrSensorModel::DrSensorModel(const AuvSensors& sensors, std::uint64_t seed, const std::string& name)
    : sensors_(sensors),
      speed_rng_(stream_seed(seed, "auv/" + name + "/speed")),
      heading_rng_(stream_seed(seed, "auv/" + name + "/heading")),
      depth_rng_(stream_seed(seed, "auv/" + name + "/depth")),
      heading_drift_(sensors.heading_bias_drift,
                     stream_seed(seed, "auv/" + name + "/heading_bias")),
      drift_on_(sensors.heading_bias_drift.sigma > 0.0) {}

DvlTrack DrSensorModel::track_at(std::int64_t t_ns, double depth_m) const {
  const DvlSpec& d = sensors_.dvl;
  switch (d.switching) {
    case DvlSpec::Switching::kFixed:
      return d.track;
    case DvlSpec::Switching::kAltitude:
      return d.seabed_depth_m - depth_m < d.bottom_lock_range_m ? DvlTrack::kBottom
                                                                : DvlTrack::kWater;
    case DvlSpec::Switching::kSchedule:
      break;
  }
  DvlTrack track = d.schedule.empty() ? d.track : d.schedule.front().track;
  for (const auto& c : d.schedule) {
    if (c.t_ns > t_ns) break;
    track = c.track;
  }
  return track;
}

estimator::DrSample DrSensorModel::sample(std::int64_t t_ns, const AuvState& truth) {
  if (drift_on_ && sampled_ && t_ns > last_t_ns_) heading_drift_.step(ns_to_s(t_ns - last_t_ns_));
  sampled_ = true;
  last_t_ns_ = t_ns;
  last_track_ = track_at(t_ns, truth.depth_m);
  // Water-track sees the velocity through the water, along the heading; bottom-track the
  // velocity over ground, pushed sideways by a current.
  double speed = truth.speed_mps, drift_angle = 0.0;
  const bool pushed = last_track_ == DvlTrack::kBottom &&
                      (truth.current_mps.x() != 0.0 || truth.current_mps.y() != 0.0);
  if (pushed) {
    const Eigen::Vector2d g = truth.ground_velocity_mps();
    const double c = std::cos(truth.heading_rad), s = std::sin(truth.heading_rad);
    const double forward = c * g.x() + s * g.y(), starboard = -s * g.x() + c * g.y();
    speed = std::hypot(forward, starboard);
    drift_angle = std::atan2(starboard, forward);
  }
  if (sensors_.dvl.scale_factor != 1.0) speed *= sensors_.dvl.scale_factor;
  double course = truth.heading_rad + sensors_.heading_bias_rad;
  if (drift_on_) course += heading_drift_.value();
  if (pushed) course += drift_angle;
  last_course_rad_ = course;
  last_clean_speed_mps_ = speed + sensors_.speed_bias_mps;
  estimator::DrSample s;
  s.stamp_ns = t_ns;
  s.speed_mps = speed + sensors_.speed_bias_mps + sensors_.speed_sigma_mps * speed_rng_.normal();
  s.heading_rad = course + sensors_.heading_sigma_rad * heading_rng_.normal();
  s.depth_m = truth.depth_m + sensors_.depth_sigma_m * depth_rng_.normal();
  s.water_track = last_track_ == DvlTrack::kWater;
  return s;
}

BeaconMotion::BeaconMotion(const BeaconSpec& spec)
    : spec_(spec), xy_(spec.start_m), target_(spec.start_m) {
  if (!spec_.adaptive) xy_ = rigid_at(0.0);
}

void BeaconMotion::set_target(const Eigen::Vector2d& target_m, std::int64_t arrive_by_ns) {
  target_ = target_m;
  arrive_by_ns_ = arrive_by_ns;
}

Eigen::Vector2d BeaconMotion::rigid_at(double t_s) const {
  if (spec_.orbit) {  // the same interpolation as below, between samples 1 s apart
    const RigidOrbit& o = *spec_.orbit;
    if (t_s <= 0.0) return o.sample(0.0);
    if (t_s >= o.last_t_s) return o.sample(o.last_t_s);
    const double k = std::floor(t_s);
    const Eigen::Vector2d a = o.sample(k), b = o.sample(k + 1.0);
    const double f = (t_s - k) / ((k + 1.0) - k);
    return a + f * (b - a);
  }
  const auto& pts = spec_.rigid;
  if (t_s <= pts.front().t_s) return pts.front().xy_m;
  if (t_s >= pts.back().t_s) return pts.back().xy_m;
  const auto it = std::upper_bound(pts.begin(), pts.end(), t_s,
                                   [](double t, const RigidPoint& p) { return t < p.t_s; });
  const RigidPoint& b = *it;
  const RigidPoint& a = *(it - 1);
  const double f = (t_s - a.t_s) / (b.t_s - a.t_s);
  return a.xy_m + f * (b.xy_m - a.xy_m);
}

void BeaconMotion::step(std::int64_t t_ns, double dt_s) {
  if (!spec_.adaptive) {
    xy_ = rigid_at(ns_to_s(t_ns));
    return;
  }
  const Eigen::Vector2d rel = target_ - xy_;
  const double dist = rel.norm();
  if (dist <= 0.0) return;
  const double remaining_s = std::max(ns_to_s(arrive_by_ns_ - t_ns) + dt_s, dt_s);
  const double speed = std::min(spec_.max_speed_mps, dist / remaining_s);
  const double move = std::min(speed * dt_s, dist);
  xy_ += rel * (move / dist);
}

AcousticChannel::AcousticChannel(const AcousticSpec& spec, std::uint64_t seed,
                                 const std::string& name)
    : spec_(spec), rng_(stream_seed(seed, "acoustic/" + name)) {}

PingOutcome AcousticChannel::ping(std::int64_t t_ns, const Eigen::Vector3d& beacon_true_m,
                                  const Eigen::Vector3d& beacon_reported_m, const AuvState& auv,
                                  int beacon_id) {
  // Fixed draws per ping: fault selector, false range, multipath excess, range noise.
  const double u_fault = rng_.uniform();
  const double u_false = rng_.uniform();
  const double u_multipath = rng_.uniform();
  const double n_range = rng_.normal();

  PingOutcome out;
  // With a profile: the harmonic mean of c over the depths of the straight path.
  const double c = spec_.sound_speed_profile
                       ? spec_.sound_speed_profile->effective_mps(beacon_true_m.z(), auv.depth_m)
                       : spec_.sound_speed_true_mps;
  const Eigen::Vector3d auv0(auv.xy_m.x(), auv.xy_m.y(), auv.depth_m);
  const Eigen::Vector2d v = auv.ground_velocity_mps();
  double tau = (auv0 - beacon_true_m).norm() / c;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p(auv0.x() + v.x() * tau, auv0.y() + v.y() * tau, auv0.z());
    tau = (p - beacon_true_m).norm() / c;
  }
  out.travel_time_s = tau;
  out.true_slant_m = c * tau;

  for (const auto& [b0, b1] : spec_.blackouts_ns) {
    if (t_ns >= b0 && t_ns < b1) {
      out.kind = PingOutcome::Kind::kBlackout;
      return out;
    }
  }
  if (out.true_slant_m > spec_.max_range_m) {
    out.kind = PingOutcome::Kind::kOutOfRange;
    return out;
  }
  double range = spec_.sound_speed_assumed_mps * tau +
                 spec_.noise.sigma_at(out.true_slant_m) * n_range;
  out.kind = PingOutcome::Kind::kDelivered;
  if (u_fault < spec_.lost_fraction) {
    out.kind = PingOutcome::Kind::kLost;
    return out;
  } else if (u_fault < spec_.lost_fraction + spec_.false_fraction) {
    out.kind = PingOutcome::Kind::kFalse;
    range = u_false * spec_.max_range_m;
  } else if (u_fault < spec_.lost_fraction + spec_.false_fraction + spec_.multipath_fraction) {
    out.kind = PingOutcome::Kind::kMultipath;
    range += spec_.multipath_min_m + u_multipath * (spec_.multipath_max_m - spec_.multipath_min_m);
  }
  estimator::RangeObs obs;
  obs.stamp_ns = t_ns + static_cast<std::int64_t>(std::llround(tau * 1e9));
  obs.beacon_m = beacon_reported_m;
  obs.range_m = range;
  obs.sigma_m = spec_.noise.sigma_at(range);
  obs.beacon_id = beacon_id;
  out.obs = obs;
  return out;
}

}  // namespace sbnav::sim
