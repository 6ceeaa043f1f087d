#include "sim_component.hpp"

#include "journal.hpp"

#include <algorithm>
#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/AttitudePubSubTypes.h>
#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <sbnav/msg/GnssFixPubSubTypes.h>
#include <sbnav/msg/GroundTruthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>

#include <nlohmann/json.hpp>

#include <climits>
#include <condition_variable>
#include <deque>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "sbnav/common/units.hpp"
#include "sbnav/runtime/dds.hpp"
#include "sbnav/runtime/health.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/report.hpp"
#include "sbnav/sim/world.hpp"

namespace sbnav::simc {
namespace {
using namespace std::chrono_literals;

template <class T, class PST>
using WriterPtr = std::unique_ptr<rt::Writer<T, PST>>;

/// How a link stamps and paces its messages.
struct LinkClock {
  double rate = 0.0;           ///< x real time; 0: as fast as the readers allow
  bool utc = false;            ///< stamps are epoch_ns + mission time, paced on the UTC clock
  std::int64_t epoch_ns = 0;   ///< UTC of mission time 0 (utc only; set by start_clock)
};

/// The world's link to estimator processes: it publishes what the sensors and the modem of
/// each AUV would, and waits for the estimates of each output instant (lockstep per instant).
/// Without `sensors` (hardware in the loop: device emulators and real drivers stand between
/// the simulator and the estimator) it publishes only the ground truth and waits for nothing.
class DdsLink : public sim::NavigationLink {
 public:
  /// Message counters go to `traffic` when the link is destroyed (with its world).
  /// `journal` (may be null) receives every answer of the estimators; `replay` are the answers
  /// of a previous instance of this simulator, which the link gives back without publishing
  /// anything until they are used up (a restart resuming silently).
  DdsLink(rt::Participant& p, const sim::Mission& m, const std::string& world, const std::string& ns,
          const std::atomic<bool>& stop, LinkClock clock, bool sensors,
          std::int64_t truth_period_ns, std::chrono::milliseconds timeout, nlohmann::json* traffic,
          std::unique_ptr<Journal> journal = nullptr, std::deque<JournalRecord> replay = {})
      : m_(m), world_(world), stop_(stop), clock_(clock), sensors_(sensors), truth_period_ns_(truth_period_ns),
        timeout_(timeout), traffic_(traffic), journal_(std::move(journal)), replay_(std::move(replay)),
        replay_records_(replay_.size()) {
    for (const auto& a : m.auvs) {
      auto v = std::make_unique<Vehicle>();
      v->truth = std::make_unique<rt::Writer<msg::GroundTruth, msg::GroundTruthPubSubType>>(p, rt::topic_name(ns, a.name, "truth"));
      if (!sensors_) {
        vehicles_.push_back(std::move(v));
        continue;
      }
      v->dvl = std::make_unique<rt::Writer<msg::DvlVelocity, msg::DvlVelocityPubSubType>>(p, rt::topic_name(ns, a.name, "dvl"));
      v->attitude = std::make_unique<rt::Writer<msg::Attitude, msg::AttitudePubSubType>>(p, rt::topic_name(ns, a.name, "attitude"));
      v->depth = std::make_unique<rt::Writer<msg::Depth, msg::DepthPubSubType>>(p, rt::topic_name(ns, a.name, "depth"));
      v->range = std::make_unique<rt::Writer<msg::AcousticRange, msg::AcousticRangePubSubType>>(p, rt::topic_name(ns, a.name, "range"));
      Vehicle* raw = v.get();
      v->nav = std::make_unique<rt::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>>(
          p, rt::topic_name(ns, a.name, "nav"), [this, raw](const msg::NavEstimate& e) {
            std::lock_guard<std::mutex> lock(mutex_);
            est::Estimate x;
            x.estimator = e.estimator();
            x.stamp_ns = e.stamp_ns();
            x.x_m = {e.x_m(), e.y_m()};
            x.p_m2 << e.cov_xx_m2(), e.cov_xy_m2(), e.cov_xy_m2(), e.cov_yy_m2();
            x.n_eff = e.n_eff();
            x.initialised = e.initialised();
            raw->estimates[{x.estimator, x.stamp_ns}] = x;
            cv_.notify_all();
          });
      vehicles_.push_back(std::move(v));
    }
    for (const auto& b : m.beacons) {
      Beacon bw;
      if (sensors_) bw.gnss = std::make_unique<rt::Writer<msg::GnssFix, msg::GnssFixPubSubType>>(p, rt::topic_name(ns, b.name, "gnss"));
      bw.truth = std::make_unique<rt::Writer<msg::GroundTruth, msg::GroundTruthPubSubType>>(p, rt::topic_name(ns, b.name, "truth"));
      beacons_.push_back(std::move(bw));
    }
  }

  /// Waits until every sensor writer has `readers` readers, every reader a writer, and the
  /// ground-truth and GNSS writers `other_readers` readers (a recorder; device emulators).
  void wait_for_peers(int readers, int other_readers, std::chrono::milliseconds timeout) {
    for (auto& v : vehicles_) {
      if (other_readers > 0 && !v->truth->wait_for_readers(other_readers, timeout))
        throw rt::DdsError("fewer than " + std::to_string(other_readers) + " readers on " +
                           v->truth->topic() + " within the timeout");
    }
    for (auto& b : beacons_) {
      if (b.gnss && !b.gnss->wait_for_readers(other_readers, timeout))
        throw rt::DdsError("no recorder on " + b.gnss->topic() + " within the timeout");
      if (!b.truth->wait_for_readers(other_readers, timeout))
        throw rt::DdsError("fewer than " + std::to_string(other_readers) + " readers on " +
                           b.truth->topic() + " within the timeout");
    }
    if (!sensors_) return;
    for (auto& v : vehicles_) {
      for (bool ok : {v->dvl->wait_for_readers(readers, timeout), v->attitude->wait_for_readers(readers, timeout),
                      v->depth->wait_for_readers(readers, timeout), v->range->wait_for_readers(readers, timeout),
                      v->nav->wait_for_writers(1, timeout)}) {
        if (!ok) throw rt::DdsError("estimator processes not discovered within the timeout (" +
                                    v->dvl->topic() + ")");
      }
    }
  }

  /// `epoch_ns`: UTC of mission time 0 (utc clock only).
  void start_clock(std::int64_t epoch_ns) {
    wall0_ = std::chrono::steady_clock::now();
    replay_started_ = wall0_;
    clock_.epoch_ns = clock_.utc ? epoch_ns : 0;
    for (auto& v : vehicles_) {
      if (!sensors_) continue;
      v->nav_matches_seen = v->nav->matches_total();
      v->range_matches_seen = v->range->matches_total();
    }
  }

  void dr_sample(std::size_t auv, const est::DrSample& s) override {
    if (!sensors_) return pace(s.stamp_ns);
    if (!replaying()) pace(s.stamp_ns);
    Vehicle& v = *vehicles_[auv];
    msg::DvlVelocity d;
    d.stamp_ns(at(s.stamp_ns));
    d.vx_mps(s.speed_mps);
    d.valid(true);
    d.bottom_range_m(-1.0);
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

  void schedule(std::size_t auv, int beacon, std::int64_t first) override {
    if (!sensors_) return;
    msg::AcousticRange r;
    r.stamp_ns(at(0));
    r.status(2);
    r.beacon_id(beacon);
    r.next_ping_ns(at(first));
    put(vehicles_[auv]->range, r);
  }

  void ping(std::size_t auv, int beacon, std::int64_t t, std::int64_t next,
            const std::optional<est::RangeObs>& obs) override {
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

  void truth(std::size_t auv, std::int64_t t, const sim::AuvState& s) override {
    if (truth_period_ns_ <= 0 || t % truth_period_ns_ != 0) return;
    msg::GroundTruth g;
    g.stamp_ns(at(t));
    g.x_m(s.xy_m.x());
    g.y_m(s.xy_m.y());
    g.depth_m(s.depth_m);
    g.heading_rad(s.heading_rad);
    g.speed_mps(s.speed_mps);
    put(vehicles_[auv]->truth, g);
  }

  void beacon_truth(std::size_t b, std::int64_t t, const Eigen::Vector2d& true_m) override {
    if (truth_period_ns_ <= 0 || t % truth_period_ns_ != 0) return;
    msg::GroundTruth g;
    g.stamp_ns(at(t));
    g.x_m(true_m.x());
    g.y_m(true_m.y());
    g.depth_m(m_.beacons[b].depth_m);
    put(beacons_[b].truth, g);
  }

  void beacon_fix(std::size_t b, std::int64_t t, const Eigen::Vector2d& /*true_m*/,
                  const Eigen::Vector2d& fix_m, double sigma_m) override {
    if (!sensors_) return;
    msg::GnssFix f;
    f.stamp_ns(at(t));
    f.lat_deg(std::nan(""));  // simulated missions have no geodetic datum yet
    f.lon_deg(std::nan(""));
    f.alt_m(0.0);
    f.x_m(fix_m.x());
    f.y_m(fix_m.y());
    f.fix_type(sigma_m < 0.1 ? 6 : 3);  // RTK fixed for centimetre sigmas, else 3-D
    f.hdop(1.0);
    f.sigma_h_m(sigma_m);
    put(beacons_[b].gnss, f);
  }

  std::optional<est::Estimate> estimate(std::size_t auv, const std::string& name,
                                        std::int64_t t_mission) override {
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
      if (stop_) throw rt::DdsError("stopped");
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
        throw rt::DdsError("no " + name + " estimate for t = " + std::to_string(ns_to_s(t_mission)) +
                           " s from " + v.nav->topic());
    }
    // Estimates came: a replaced estimator process (if any) delivers, nothing to skip.
    v.nav_matches_seen = v.nav->matches_total();
    v.range_matches_seen = std::max(v.range_matches_seen, v.range->matches_total());
    est::Estimate e = est[key];
    e.stamp_ns = t_mission;
    if (journal_) journal_->append({auv, name, t_mission, e, false});
    // Estimates of earlier instants are no longer needed by this world.
    for (auto it = est.begin(); it != est.end();) it = it->first.second < t ? est.erase(it) : std::next(it);
    return e;
  }

  est::BankCounters counters(std::size_t) const override { return {}; }

  ~DdsLink() override {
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

 private:
  struct Vehicle {
    WriterPtr<msg::DvlVelocity, msg::DvlVelocityPubSubType> dvl;
    WriterPtr<msg::Attitude, msg::AttitudePubSubType> attitude;
    WriterPtr<msg::Depth, msg::DepthPubSubType> depth;
    WriterPtr<msg::AcousticRange, msg::AcousticRangePubSubType> range;
    WriterPtr<msg::GroundTruth, msg::GroundTruthPubSubType> truth;
    std::unique_ptr<rt::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>> nav;
    std::map<std::pair<std::string, std::int64_t>, est::Estimate> estimates;
    // Restarted estimators: matches seen so far, instants skipped (mission time) by estimator.
    std::uint64_t nav_matches_seen = 0, range_matches_seen = 0, restarts_seen = 0;
    std::int64_t skip_through_ns = INT64_MIN;
    std::map<std::string, std::set<std::int64_t>> skipped;
  };

  std::optional<est::Estimate> skip(Vehicle& v, std::size_t auv, const std::string& name, std::int64_t t_mission,
                                    bool restart) {
    v.skipped[name].insert(t_mission);  // asked for by the planner and the evaluation: once
    if (journal_) journal_->append({auv, name, t_mission, std::nullopt, restart});
    return std::nullopt;
  }

  bool replaying() const { return !replay_.empty(); }

  /// Writes, or while replaying counts what the previous instance published.
  template <class W, class M>
  void put(W& w, const M& m) {
    if (replaying()) ++replayed_[w->topic()];
    else w->write(m, &stop_);
  }

  /// The previous instance's answer for this instant (the same questions come in the same
  /// order: the simulation is deterministic). The last one switches the link to live.
  std::optional<est::Estimate> replay_next(Vehicle& v, std::size_t auv, const std::string& name,
                                           std::int64_t t_mission) {
    JournalRecord r = std::move(replay_.front());
    replay_.pop_front();
    if (r.auv != auv || r.estimator != name || r.t_ns != t_mission)
      throw rt::DdsError(journal_->path() + " does not match the mission: it has " + r.estimator + " of AUV " +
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
      std::cerr << "sim: world " << world_ << ": live again at t = " << ns_to_s(t_mission) << " s after replaying "
                << replay_records_ << " answers in " << replay_wall_s_ << " s\n";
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

  /// A mission time as stamped on the wire.
  std::int64_t at(std::int64_t t_ns) const { return clock_.epoch_ns + t_ns; }

  void pace(std::int64_t t_ns) {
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

  const sim::Mission& m_;
  std::string world_;
  const std::atomic<bool>& stop_;
  LinkClock clock_;
  bool sensors_;
  std::int64_t truth_period_ns_;
  std::chrono::milliseconds timeout_;
  nlohmann::json* traffic_;
  std::unique_ptr<Journal> journal_;
  std::deque<JournalRecord> replay_;
  std::size_t replay_records_ = 0;
  std::int64_t resumed_at_ns_ = 0;
  double replay_wall_s_ = 0.0;  // from the start of the clock (peers matched) to live
  std::chrono::steady_clock::time_point replay_started_ = std::chrono::steady_clock::now();
  std::map<std::string, std::uint64_t> replayed_;  // samples not published again, by topic
  std::chrono::steady_clock::time_point wall0_ = std::chrono::steady_clock::now();
  std::mutex mutex_;
  std::condition_variable cv_;
  // Last: its readers' callbacks use mutex_ and cv_, so they must go first.
  std::vector<std::unique_ptr<Vehicle>> vehicles_;
  struct Beacon {
    WriterPtr<msg::GnssFix, msg::GnssFixPubSubType> gnss;
    WriterPtr<msg::GroundTruth, msg::GroundTruthPubSubType> truth;
  };
  std::vector<Beacon> beacons_;
};

class SimComponent : public rt::Component {
 public:
  SimComponent() : Component("sim") {}
  bool finishes() const override { return true; }
  bool done() const override { return done_; }
  std::string failure() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return failure_;
  }

 protected:
  void on_configure(rt::Params& p) override {
    const std::string path = p.string("mission", "", "mission file", true);
    mission_ = std::make_unique<sim::Mission>(sim::load_mission(path));
    seed_ = static_cast<std::uint64_t>(p.integer("seed", static_cast<std::int64_t>(mission_->seed), 0, INT64_MAX, "mission seed"));
    out_ = p.string("out", "", "output folder for summary.json, estimates.csv and stats (empty: none)");
    rate_ = p.number("rate", 0.0, "x real time", 0.0, 1e6, "pace at this multiple of real time; 0: as fast as the readers allow");
    const std::string clock = p.string("clock", "mission", "mission: stamps are mission time (0 at the start); utc: stamps are UTC, paced at real time, as real devices and drivers need");
    if (clock != "mission" && clock != "utc") throw rt::ParamError("clock: expected mission or utc, got '" + clock + "'");
    utc_ = clock == "utc";
    if (utc_ && rate_ != 0.0 && rate_ != 1.0) throw rt::ParamError("rate: a utc clock runs at real time (rate 1)");
    start_delay_s_ = p.number("start_delay_s", 0.0, "s", 0.0, 3600.0, "utc clock: mission time 0 is the first whole UTC second at least this long after the peers matched (time for drivers to connect to the emulators)");
    epoch_file_ = p.string("epoch_file", "", "utc clock: file that receives the UTC of mission time 0 (ns since the Unix epoch)");
    sensors_ = p.boolean("sensors", true, "publish the sensor and range topics and wait for the estimators; false: ground truth only, for device emulators (hardware in the loop)");
    readers_ = static_cast<int>(p.integer("readers", 1, 1, 64, "readers each sensor topic must have before the run starts"));
    recorders_ = static_cast<int>(p.integer("recorders", 0, 0, 64, "readers the ground-truth, GNSS and health topics must have before the run starts (recorders)"));
    truth_readers_ = static_cast<int>(p.integer("truth_readers", recorders_, 0, 64, "readers the ground-truth topics must have before the run starts (recorders and device emulators; default: recorders)"));
    timeout_ms_ = static_cast<int>(1000.0 * p.number("timeout_s", 60.0, "s", 0.1, 3600.0, "longest wait for discovery or an estimate"));
    truth_period_ns_ = static_cast<std::int64_t>(1e9 * p.number("truth_period_s", 1.0, "s", 0.0, 3600.0, "GroundTruth publication period (0: none)"));
    threads_ = static_cast<int>(p.integer("threads", 2, 1, 64, "worlds simulated in parallel"));
    journal_dir_ = p.string("journal_dir", "", "each world journals the estimators' answers to journal-<world>.txt here, so that a restarted simulator can resume (empty: no journal)");
    resume_ = p.string("resume", "restart", "restart: when the launcher restarted this process (SBNAV_LAUNCH_RESTART > 0), replay the mission silently up to the end of the journal and go on from there, else start a new journal; never: always start anew");
    if (resume_ != "restart" && resume_ != "never") throw rt::ParamError("resume: expected restart or never, got '" + resume_ + "'");
    if (!journal_dir_.empty() && (utc_ || !sensors_))
      throw rt::ParamError("journal_dir: only a simulator on the mission clock with sensors can resume (a utc clock cannot be replayed)");
    participant_ = std::make_unique<rt::Participant>("sim_" + mission_->name);
    health_ = std::make_unique<rt::HealthPublisher>(*participant_, "sim/" + mission_->name);
    for (const auto& plan : sim::plan_worlds(*mission_)) {
      const std::string ns = mission_->world_mode == sim::WorldMode::kShared ? "" : plan.name;
      namespaces_[plan.name] = ns;
    }
  }

  void on_activate() override {
    stop_ = false;
    done_ = false;
    thread_ = std::thread([this] { run(); });
  }

  void on_deactivate() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  void on_release() override {
    health_.reset();
    participant_.reset();
  }

 private:
  void run() {
    try {
      // The links are made here, not in configure: each world's writers exist before discovery.
      if (recorders_ > 0 && !health_->wait_for_readers(recorders_, std::chrono::milliseconds(timeout_ms_)))
        throw rt::DdsError("no recorder on " + health_->topic() + " within the timeout");
      nlohmann::json stats;
      stats["component"] = "sim";
      stats["published"] = nlohmann::json::object();
      stats["received"] = nlohmann::json::object();
      const auto result = sim::run_with_links(
          *mission_, seed_,
          [&](const sim::WorldPlan& plan) {
            LinkClock clock;
            clock.rate = rate_;
            clock.utc = utc_;
            std::unique_ptr<Journal> journal;
            std::deque<JournalRecord> replay;
            if (!journal_dir_.empty()) {
              journal = std::make_unique<Journal>(journal_dir_ + "/journal-" + plan.name + ".txt", mission_->name, seed_,
                                                  plan.name);
              const char* restart = std::getenv("SBNAV_LAUNCH_RESTART");
              if (resume_ == "restart" && restart && std::atoi(restart) > 0) {
                replay = journal->resume();
                std::lock_guard<std::mutex> lock(mutex_);
                std::cerr << "sim: world " << plan.name << ": resuming from " << journal->path() << " ("
                          << replay.size() << " answers to replay)\n";
              } else {
                journal->create();
              }
            }
            auto link = std::make_unique<DdsLink>(*participant_, *mission_, plan.name, namespaces_.at(plan.name), stop_,
                                                  clock, sensors_, truth_period_ns_,
                                                  std::chrono::milliseconds(timeout_ms_), &stats, std::move(journal),
                                                  std::move(replay));
            link->wait_for_peers(readers_, std::max(recorders_, truth_readers_), std::chrono::milliseconds(timeout_ms_));
            link->start_clock(epoch_ns());
            return link;
          },
          {}, threads_);
      std::map<std::string, std::uint64_t> c;
      for (const auto& w : result.reports) {
        const std::string k = w.world + "." + w.vehicle + ".";
        c[k + "pings"] = w.acoustic.pings;
        c[k + "delivered"] = w.acoustic.delivered;
        c[k + "lost"] = w.acoustic.lost + w.acoustic.blackout + w.acoustic.out_of_range;
        c[k + "outliers"] = w.acoustic.false_responses + w.acoustic.multipath;
      }
      health_->publish(rt::HealthState::kNormal, c, "");
      health_->wait_for_acknowledgments(std::chrono::milliseconds(timeout_ms_));
      if (!out_.empty()) {
        // Without sensors the estimates are beyond reach: only the traffic is reported.
        if (sensors_) sim::write_outputs(*mission_, result, out_);
        stats["published"][health_->topic()] = health_->published();
        std::ofstream(out_ + "/stats-sim.json") << stats.dump(2) << "\n";
      }
    } catch (const std::exception& e) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        failure_ = e.what();
      }
      try {
        health_->publish(rt::HealthState::kError, {}, e.what());
      } catch (const std::exception&) {
        // the failure itself is reported through failure()
      }
    }
    done_ = true;
  }

  /// UTC of mission time 0, chosen when the first world starts (every world shares it).
  std::int64_t epoch_ns() {
    if (!utc_) return 0;
    std::lock_guard<std::mutex> lock(mutex_);
    if (epoch_ns_ == 0) {
      const std::int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                      std::chrono::system_clock::now().time_since_epoch())
                                      .count();
      const std::int64_t earliest = now_ns + static_cast<std::int64_t>(start_delay_s_ * 1e9);
      epoch_ns_ = (earliest / 1'000'000'000 + 1) * 1'000'000'000;
      if (!epoch_file_.empty()) {
        std::ofstream f(epoch_file_);
        f << epoch_ns_ << "\n";
        if (!f) throw std::runtime_error(epoch_file_ + ": cannot write the epoch");
      }
    }
    return epoch_ns_;
  }

  std::unique_ptr<sim::Mission> mission_;
  std::uint64_t seed_ = 0;
  std::string out_;
  double rate_ = 0.0;
  bool utc_ = false, sensors_ = true;
  double start_delay_s_ = 0.0;
  std::string epoch_file_;
  std::int64_t epoch_ns_ = 0;
  int truth_readers_ = 0;
  int readers_ = 1;
  int recorders_ = 0;
  int timeout_ms_ = 60000;
  std::int64_t truth_period_ns_ = 0;
  int threads_ = 2;
  std::string journal_dir_, resume_;
  std::unique_ptr<rt::Participant> participant_;
  std::unique_ptr<rt::HealthPublisher> health_;
  std::map<std::string, std::string> namespaces_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> done_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::string failure_;
};

}  // namespace

std::unique_ptr<rt::Component> make_sim_component() { return std::make_unique<SimComponent>(); }

}  // namespace sbnav::simc
