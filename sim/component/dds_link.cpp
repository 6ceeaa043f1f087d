/// @file
/// `DdsLink`: publishing a world's sensors, ranges and truth, waiting for its estimates, and
/// replaying a journal after a restart.

#include "dds_link.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <thread>

#include "sbnav/common/units.hpp"

namespace sbnav::sim {

template <class W, class M>
void DdsLink::put(W& w, const M& m) {
  if (replaying()) ++replayed_[w->topic()];
  else w->write(m, &stop_);
}

DdsLink::DdsLink(runtime::dds::Participant& p, const sim::Mission& m, const std::string& world, const std::string& ns,
                 const std::atomic<bool>& stop, LinkClock clock, bool sensors,
                 std::int64_t truth_period_ns, std::chrono::milliseconds timeout, nlohmann::json* traffic,
                 std::unique_ptr<Journal> journal, std::deque<JournalRecord> replay)
    : m_(m), frame_(Geodetic{m.datum.lat_deg, m.datum.lon_deg, m.datum.alt_m}), world_(world), stop_(stop), clock_(clock), sensors_(sensors), truth_period_ns_(truth_period_ns),
      timeout_(timeout), traffic_(traffic), journal_(std::move(journal)), replay_(std::move(replay)),
      replay_records_(replay_.size()) {
  for (const auto& a : m.auvs) {
    auto v = std::make_unique<Vehicle>();
    v->truth = std::make_unique<runtime::dds::Writer<msg::GroundTruth, msg::GroundTruthPubSubType>>(p, runtime::dds::topic_name(ns, a.name, "truth"));
    if (!sensors_) {
      vehicles_.push_back(std::move(v));
      continue;
    }
    v->dvl = std::make_unique<runtime::dds::Writer<msg::DvlVelocity, msg::DvlVelocityPubSubType>>(p, runtime::dds::topic_name(ns, a.name, "dvl"));
    v->attitude = std::make_unique<runtime::dds::Writer<msg::Attitude, msg::AttitudePubSubType>>(p, runtime::dds::topic_name(ns, a.name, "attitude"));
    v->depth = std::make_unique<runtime::dds::Writer<msg::Depth, msg::DepthPubSubType>>(p, runtime::dds::topic_name(ns, a.name, "depth"));
    v->range = std::make_unique<runtime::dds::Writer<msg::AcousticRange, msg::AcousticRangePubSubType>>(p, runtime::dds::topic_name(ns, a.name, "range"));
    Vehicle* raw = v.get();
    v->nav = std::make_unique<runtime::dds::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>>(
        p, runtime::dds::topic_name(ns, a.name, "nav"), [this, raw](const msg::NavEstimate& e) {
          std::lock_guard<std::mutex> lock(mutex_);
          estimator::Estimate x;
          x.estimator = e.estimator();
          x.stamp_ns = e.stamp_ns();
          x.x_m = {e.x_m(), e.y_m()};
          x.p_m2 << e.cov_xx_m2(), e.cov_xy_m2(), e.cov_xy_m2(), e.cov_yy_m2();
          x.n_eff = e.n_eff();
          x.initialised = e.initialised();
          for (const auto& s : e.extra()) x.extra.push_back({s.name().to_string(), s.value(), s.sigma()});
          raw->estimates[{x.estimator, x.stamp_ns}] = x;
          cv_.notify_all();
        });
    vehicles_.push_back(std::move(v));
  }
  for (const auto& b : m.beacons) {
    Beacon bw;
    if (sensors_) bw.gnss = std::make_unique<runtime::dds::Writer<msg::GnssFix, msg::GnssFixPubSubType>>(p, runtime::dds::topic_name(ns, b.name, "gnss"));
    bw.truth = std::make_unique<runtime::dds::Writer<msg::GroundTruth, msg::GroundTruthPubSubType>>(p, runtime::dds::topic_name(ns, b.name, "truth"));
    beacons_.push_back(std::move(bw));
  }
}

void DdsLink::wait_for_peers(int readers, int other_readers, std::chrono::milliseconds timeout) {
  for (auto& v : vehicles_) {
    if (other_readers > 0 && !v->truth->wait_for_readers(other_readers, timeout))
      throw runtime::dds::DdsError("fewer than " + std::to_string(other_readers) + " readers on " +
                         v->truth->topic() + " within the timeout");
  }
  for (auto& b : beacons_) {
    if (b.gnss && !b.gnss->wait_for_readers(other_readers, timeout))
      throw runtime::dds::DdsError("no recorder on " + b.gnss->topic() + " within the timeout");
    if (!b.truth->wait_for_readers(other_readers, timeout))
      throw runtime::dds::DdsError("fewer than " + std::to_string(other_readers) + " readers on " +
                         b.truth->topic() + " within the timeout");
  }
  if (!sensors_) return;
  for (auto& v : vehicles_) {
    for (bool ok : {v->dvl->wait_for_readers(readers, timeout), v->attitude->wait_for_readers(readers, timeout),
                    v->depth->wait_for_readers(readers, timeout), v->range->wait_for_readers(readers, timeout),
                    v->nav->wait_for_writers(1, timeout)}) {
      if (!ok) throw runtime::dds::DdsError("estimator processes not discovered within the timeout (" +
                                  v->dvl->topic() + ")");
    }
  }
}

void DdsLink::start_clock(std::int64_t epoch_ns) {
  wall0_ = std::chrono::steady_clock::now();
  replay_started_ = wall0_;
  clock_.epoch_ns = clock_.utc ? epoch_ns : 0;
  for (auto& v : vehicles_) {
    if (!sensors_) continue;
    v->nav_matches_seen = v->nav->matches_total();
    v->range_matches_seen = v->range->matches_total();
  }
}

void DdsLink::dr_sample(std::size_t auv, const estimator::DrSample& s) {
  if (!sensors_) return pace(s.stamp_ns);
  if (!replaying()) pace(s.stamp_ns);
  Vehicle& v = *vehicles_[auv];
  msg::DvlVelocity d;
  d.stamp_ns(at(s.stamp_ns));
  d.vx_mps(s.speed_mps);
  d.valid(true);
  d.bottom_range_m(-1.0);
  d.water_track(s.water_track);
  put(v.dvl, d);
  msg::Attitude a;
  a.stamp_ns(at(s.stamp_ns));
  a.heading_rad(s.heading_rad);
  put(v.attitude, a);
  msg::Depth z;
  z.stamp_ns(at(s.stamp_ns));
  z.depth_m(s.depth_m);
  put(v.depth, z);
}

void DdsLink::schedule(std::size_t auv, int beacon, std::int64_t first) {
  if (!sensors_) return;
  msg::AcousticRange r;
  r.stamp_ns(at(0));
  r.status(2);
  r.beacon_id(beacon);
  r.next_ping_ns(at(first));
  put(vehicles_[auv]->range, r);
}

void DdsLink::ping(std::size_t auv, int beacon, std::int64_t t, std::int64_t next,
                   const std::optional<estimator::RangeObs>& obs) {
  if (!sensors_) return;
  msg::AcousticRange r;
  r.transmit_ns(at(t));
  r.next_ping_ns(at(next));
  r.beacon_id(beacon);
  r.sound_speed_mps(m_.acoustic.sound_speed_assumed_mps);
  r.two_way(false);
  if (obs) {
    r.status(0);
    r.stamp_ns(at(obs->stamp_ns));
    r.beacon_x_m(obs->beacon_m.x());
    r.beacon_y_m(obs->beacon_m.y());
    r.beacon_z_m(obs->beacon_m.z());
    r.beacon_sigma_m(m_.beacons[static_cast<std::size_t>(beacon)].gnss_sigma_m);
    r.range_m(obs->range_m);
    r.travel_time_s(obs->range_m / m_.acoustic.sound_speed_assumed_mps);
  } else {
    r.status(1);
    r.stamp_ns(at(t));
  }
  put(vehicles_[auv]->range, r);
}

void DdsLink::truth(std::size_t auv, std::int64_t t, const sim::AuvState& s, const sim::ExtraTruth& x) {
  if (truth_period_ns_ <= 0 || t % truth_period_ns_ != 0) return;
  msg::GroundTruth g;
  g.stamp_ns(at(t));
  g.x_m(s.xy_m.x());
  g.y_m(s.xy_m.y());
  g.depth_m(s.depth_m);
  g.heading_rad(s.heading_rad);
  g.speed_mps(s.speed_mps);
  g.speed_bias_mps(x.speed_bias_mps);
  g.speed_scale(x.speed_scale);
  g.heading_bias_rad(x.heading_bias_rad);
  g.current_n_mps(x.current_n_mps);
  g.current_e_mps(x.current_e_mps);
  g.range_scale(x.range_scale);
  put(vehicles_[auv]->truth, g);
}

void DdsLink::beacon_truth(std::size_t b, std::int64_t t, const Eigen::Vector2d& true_m) {
  if (truth_period_ns_ <= 0 || t % truth_period_ns_ != 0) return;
  msg::GroundTruth g;
  g.stamp_ns(at(t));
  g.x_m(true_m.x());
  g.y_m(true_m.y());
  g.depth_m(m_.beacons[b].depth_m);
  const double none = std::nan("");  // a beacon has no DR sensors
  g.speed_bias_mps(none);
  g.speed_scale(none);
  g.heading_bias_rad(none);
  g.current_n_mps(none);
  g.current_e_mps(none);
  g.range_scale(none);
  put(beacons_[b].truth, g);
}

void DdsLink::beacon_fix(std::size_t b, std::int64_t t, const Eigen::Vector2d& /*true_m*/,
                         const Eigen::Vector2d& fix_m, double sigma_m) {
  if (!sensors_) return;
  msg::GnssFix f;
  f.stamp_ns(at(t));
  const Geodetic g = frame_.to_geodetic_2d(fix_m);  // the fix's position through the mission datum
  f.lat_deg(g.lat_deg);
  f.lon_deg(g.lon_deg);
  f.alt_m(g.height_m);
  f.x_m(fix_m.x());
  f.y_m(fix_m.y());
  f.fix_type(sigma_m < 0.1 ? 6 : 3);  // RTK fixed for centimetre sigmas, else 3-D
  f.hdop(1.0);
  f.sigma_h_m(sigma_m);
  put(beacons_[b].gnss, f);
}

std::optional<estimator::Estimate> DdsLink::estimate(std::size_t auv, const std::string& name,
                                               std::int64_t t_mission) {
  if (!sensors_) return std::nullopt;  // the estimator is beyond the devices, out of reach
  const std::int64_t t = at(t_mission);
  Vehicle& v = *vehicles_[auv];
  std::unique_lock<std::mutex> lock(mutex_);
  if (replaying()) return replay_next(v, auv, name, t_mission);
  auto& est = v.estimates;
  const auto key = std::make_pair(name, t);
  const auto deadline = std::chrono::steady_clock::now() + timeout_;
  if (t <= v.skip_through_ns) return skip(v, auv, name, t_mission, false);
  while (est.find(key) == est.end()) {
    if (stop_) throw runtime::dds::DdsError("stopped");
    // A new estimator process (the launcher restarted a dead one) has matched the nav topic
    // and the sensor topics: it only sees samples from now on, so it will never publish
    // this instant. Skip it (reported as a gap) and go on; the restarted estimator resumes
    // from its checkpoint with the samples that follow.
    if (v.nav->matches_total() > v.nav_matches_seen && v.range->matches_total() > v.range_matches_seen) {
      v.nav_matches_seen = v.nav->matches_total();
      v.range_matches_seen = v.range->matches_total();
      v.skip_through_ns = t;
      ++v.restarts_seen;
      return skip(v, auv, name, t_mission, true);
    }
    const auto wake = std::min(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(20));
    if (cv_.wait_until(lock, wake) == std::cv_status::timeout && std::chrono::steady_clock::now() >= deadline &&
        est.find(key) == est.end())
      throw runtime::dds::DdsError("no " + name + " estimate for t = " + std::to_string(ns_to_s(t_mission)) +
                         " s from " + v.nav->topic());
  }
  // Estimates came: a replaced estimator process (if any) delivers, nothing to skip.
  v.nav_matches_seen = v.nav->matches_total();
  v.range_matches_seen = std::max(v.range_matches_seen, v.range->matches_total());
  estimator::Estimate e = est[key];
  e.stamp_ns = t_mission;
  if (journal_) journal_->append({auv, name, t_mission, e, false});
  // Estimates of earlier instants are no longer needed by this world.
  for (auto it = est.begin(); it != est.end();) it = it->first.second < t ? est.erase(it) : std::next(it);
  return e;
}

DdsLink::~DdsLink() {
  // Everything written reaches every reader still matched (a recorder outlives us) before
  // the writers go.
  const auto deadline = std::chrono::steady_clock::now() + timeout_;
  auto left = [&] {
    return std::max(std::chrono::milliseconds(0), std::chrono::duration_cast<std::chrono::milliseconds>(
                                                      deadline - std::chrono::steady_clock::now()));
  };
  for (const auto& v : vehicles_) {
    v->truth->wait_for_acknowledgments(left());
    if (!sensors_) continue;
    v->dvl->wait_for_acknowledgments(left());
    v->attitude->wait_for_acknowledgments(left());
    v->depth->wait_for_acknowledgments(left());
    v->range->wait_for_acknowledgments(left());
  }
  for (const auto& b : beacons_) {
    if (b.gnss) b.gnss->wait_for_acknowledgments(left());
    b.truth->wait_for_acknowledgments(left());
  }
  if (!traffic_) return;
  auto& published = (*traffic_)["published"];
  auto& received = (*traffic_)["received"];
  // Published: by this instance, plus, after a restart, what the previous instances
  // published up to where this one resumed (the samples it replayed silently).
  auto count = [&](const auto& w) {
    const auto it = replayed_.find(w->topic());
    published[w->topic()] = w->published() + (it == replayed_.end() ? 0 : it->second);
  };
  for (const auto& v : vehicles_) {
    count(v->truth);
    if (!sensors_) continue;
    count(v->dvl);
    count(v->attitude);
    count(v->depth);
    count(v->range);
    received[v->nav->topic()] = v->nav->received();
  }
  for (const auto& b : beacons_) {
    if (b.gnss) count(b.gnss);
    count(b.truth);
  }
  if (replay_records_ > 0) {
    (*traffic_)["resumed"].push_back({{"world", world_},
                                      {"journal", journal_ ? journal_->path() : ""},
                                      {"records_replayed", replay_records_},
                                      {"resumed_at_s", ns_to_s(resumed_at_ns_)},
                                      {"replay_wall_s", replay_wall_s_},
                                      {"samples_replayed", replayed_}});
  }
  // Instants without an estimate because an estimator process died and was restarted.
  for (std::size_t i = 0; i < vehicles_.size(); ++i) {
    const Vehicle& v = *vehicles_[i];
    if (v.restarts_seen == 0) continue;
    nlohmann::json g;
    g["topic"] = v.nav->topic();
    g["vehicle"] = m_.auvs[i].name;
    g["estimator_restarts"] = v.restarts_seen;
    for (const auto& [name, ts] : v.skipped) {
      nlohmann::json list = nlohmann::json::array();
      for (auto t : ts) list.push_back(ns_to_s(t));
      g["skipped_instants_s"][name] = list;
    }
    (*traffic_)["gaps"].push_back(g);
  }
}

std::optional<estimator::Estimate> DdsLink::skip(Vehicle& v, std::size_t auv, const std::string& name,
                                           std::int64_t t_mission, bool restart) {
  v.skipped[name].insert(t_mission);  // asked for by the planner and the evaluation: once
  if (journal_) journal_->append({auv, name, t_mission, std::nullopt, restart});
  return std::nullopt;
}

std::optional<estimator::Estimate> DdsLink::replay_next(Vehicle& v, std::size_t auv, const std::string& name,
                                                  std::int64_t t_mission) {
  JournalRecord r = std::move(replay_.front());
  replay_.pop_front();
  if (r.auv != auv || r.estimator != name || r.t_ns != t_mission)
    throw runtime::dds::DdsError(journal_->path() + " does not match the mission: it has " + r.estimator + " of AUV " +
                       std::to_string(r.auv) + " at " + std::to_string(r.t_ns) + " ns where the world asks for " +
                       name + " of AUV " + std::to_string(auv) + " at " + std::to_string(t_mission) + " ns");
  if (!r.estimate) {
    v.skipped[name].insert(t_mission);
    if (r.restart) {
      ++v.restarts_seen;
      v.skip_through_ns = at(t_mission);
    }
  }
  if (replay_.empty()) {
    // Live from here: pace on from this instant; estimator processes matched so far are
    // the ones that answer (a replaced one is noticed by a new match from now on).
    resumed_at_ns_ = t_mission;
    replay_wall_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - replay_started_).count();
    spdlog::info("sim: world {}: live again at t = {} s after replaying {} answers in {} s", world_,
                 ns_to_s(t_mission), replay_records_, replay_wall_s_);
    if (clock_.rate > 0.0)
      wall0_ = std::chrono::steady_clock::now() -
               std::chrono::nanoseconds(static_cast<std::int64_t>(static_cast<double>(t_mission) / clock_.rate));
    for (auto& x : vehicles_) {
      if (!x->nav) continue;
      x->nav_matches_seen = x->nav->matches_total();
      x->range_matches_seen = x->range->matches_total();
    }
  }
  return r.estimate;
}

void DdsLink::pace(std::int64_t t_ns) {
  if (clock_.utc) {  // devices see real time: sleep (interruptibly) until the UTC instant
    const auto due = std::chrono::system_clock::time_point(
        std::chrono::duration_cast<std::chrono::system_clock::duration>(std::chrono::nanoseconds(at(t_ns))));
    while (!stop_ && std::chrono::system_clock::now() < due)
      std::this_thread::sleep_for(std::min<std::chrono::system_clock::duration>(
          due - std::chrono::system_clock::now(), std::chrono::milliseconds(100)));
    return;
  }
  if (clock_.rate <= 0.0) return;
  const auto due = wall0_ + std::chrono::nanoseconds(static_cast<std::int64_t>(static_cast<double>(t_ns) / clock_.rate));
  std::this_thread::sleep_until(due);
}

}  // namespace sbnav::sim
