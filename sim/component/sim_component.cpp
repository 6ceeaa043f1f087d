#include "sim_component.hpp"

#include <algorithm>
#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/AttitudePubSubTypes.h>
#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <sbnav/msg/GnssFixPubSubTypes.h>
#include <sbnav/msg/GroundTruthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>

#include <nlohmann/json.hpp>

#include <condition_variable>
#include <fstream>
#include <map>
#include <mutex>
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

/// The world's link to estimator processes: it publishes what the sensors and the modem of
/// each AUV would, and waits for the estimates of each output instant (lockstep per instant).
class DdsLink : public sim::NavigationLink {
 public:
  /// Message counters go to `traffic` when the link is destroyed (with its world).
  DdsLink(rt::Participant& p, const sim::Mission& m, const std::string& ns,
          const std::atomic<bool>& stop, double rate, std::int64_t truth_period_ns,
          std::chrono::milliseconds timeout, nlohmann::json* traffic)
      : m_(m), stop_(stop), rate_(rate), truth_period_ns_(truth_period_ns), timeout_(timeout),
        traffic_(traffic) {
    for (const auto& a : m.auvs) {
      auto v = std::make_unique<Vehicle>();
      v->dvl = std::make_unique<rt::Writer<msg::DvlVelocity, msg::DvlVelocityPubSubType>>(p, rt::topic_name(ns, a.name, "dvl"));
      v->attitude = std::make_unique<rt::Writer<msg::Attitude, msg::AttitudePubSubType>>(p, rt::topic_name(ns, a.name, "attitude"));
      v->depth = std::make_unique<rt::Writer<msg::Depth, msg::DepthPubSubType>>(p, rt::topic_name(ns, a.name, "depth"));
      v->range = std::make_unique<rt::Writer<msg::AcousticRange, msg::AcousticRangePubSubType>>(p, rt::topic_name(ns, a.name, "range"));
      v->truth = std::make_unique<rt::Writer<msg::GroundTruth, msg::GroundTruthPubSubType>>(p, rt::topic_name(ns, a.name, "truth"));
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
      beacons_.push_back({std::make_unique<rt::Writer<msg::GnssFix, msg::GnssFixPubSubType>>(p, rt::topic_name(ns, b.name, "gnss")),
                          std::make_unique<rt::Writer<msg::GroundTruth, msg::GroundTruthPubSubType>>(p, rt::topic_name(ns, b.name, "truth"))});
    }
  }

  /// Waits until every sensor writer has `readers` readers, every reader a writer, and the
  /// ground-truth and GNSS writers `other_readers` readers (a recorder).
  void wait_for_peers(int readers, int other_readers, std::chrono::milliseconds timeout) {
    for (auto& v : vehicles_) {
      if (other_readers > 0 && !v->truth->wait_for_readers(other_readers, timeout))
        throw rt::DdsError("no recorder on " + v->truth->topic() + " within the timeout");
    }
    for (auto& b : beacons_) {
      for (bool ok : {b.gnss->wait_for_readers(other_readers, timeout), b.truth->wait_for_readers(other_readers, timeout)})
        if (!ok) throw rt::DdsError("no recorder on " + b.gnss->topic() + " within the timeout");
    }
    for (auto& v : vehicles_) {
      for (bool ok : {v->dvl->wait_for_readers(readers, timeout), v->attitude->wait_for_readers(readers, timeout),
                      v->depth->wait_for_readers(readers, timeout), v->range->wait_for_readers(readers, timeout),
                      v->nav->wait_for_writers(1, timeout)}) {
        if (!ok) throw rt::DdsError("estimator processes not discovered within the timeout (" +
                                    v->dvl->topic() + ")");
      }
    }
  }

  void start_clock() { wall0_ = std::chrono::steady_clock::now(); }

  void dr_sample(std::size_t auv, const est::DrSample& s) override {
    pace(s.stamp_ns);
    Vehicle& v = *vehicles_[auv];
    msg::DvlVelocity d;
    d.stamp_ns(s.stamp_ns);
    d.vx_mps(s.speed_mps);
    d.valid(true);
    d.bottom_range_m(-1.0);
    v.dvl->write(d, &stop_);
    msg::Attitude a;
    a.stamp_ns(s.stamp_ns);
    a.heading_rad(s.heading_rad);
    v.attitude->write(a, &stop_);
    msg::Depth z;
    z.stamp_ns(s.stamp_ns);
    z.depth_m(s.depth_m);
    v.depth->write(z, &stop_);
  }

  void schedule(std::size_t auv, int beacon, std::int64_t first) override {
    msg::AcousticRange r;
    r.stamp_ns(0);
    r.status(2);
    r.beacon_id(beacon);
    r.next_ping_ns(first);
    vehicles_[auv]->range->write(r, &stop_);
  }

  void ping(std::size_t auv, int beacon, std::int64_t t, std::int64_t next,
            const std::optional<est::RangeObs>& obs) override {
    msg::AcousticRange r;
    r.transmit_ns(t);
    r.next_ping_ns(next);
    r.beacon_id(beacon);
    r.sound_speed_mps(m_.acoustic.sound_speed_assumed_mps);
    r.two_way(false);
    if (obs) {
      r.status(0);
      r.stamp_ns(obs->stamp_ns);
      r.beacon_x_m(obs->beacon_m.x());
      r.beacon_y_m(obs->beacon_m.y());
      r.beacon_z_m(obs->beacon_m.z());
      r.beacon_sigma_m(m_.beacons[static_cast<std::size_t>(beacon)].gnss_sigma_m);
      r.range_m(obs->range_m);
      r.travel_time_s(obs->range_m / m_.acoustic.sound_speed_assumed_mps);
    } else {
      r.status(1);
      r.stamp_ns(t);
    }
    vehicles_[auv]->range->write(r, &stop_);
  }

  void truth(std::size_t auv, std::int64_t t, const sim::AuvState& s) override {
    if (truth_period_ns_ <= 0 || t % truth_period_ns_ != 0) return;
    msg::GroundTruth g;
    g.stamp_ns(t);
    g.x_m(s.xy_m.x());
    g.y_m(s.xy_m.y());
    g.depth_m(s.depth_m);
    g.heading_rad(s.heading_rad);
    g.speed_mps(s.speed_mps);
    vehicles_[auv]->truth->write(g, &stop_);
  }

  void beacon_fix(std::size_t b, std::int64_t t, const Eigen::Vector2d& true_m,
                  const Eigen::Vector2d& fix_m, double sigma_m) override {
    msg::GnssFix f;
    f.stamp_ns(t);
    f.lat_deg(std::nan(""));  // simulated missions have no geodetic datum yet
    f.lon_deg(std::nan(""));
    f.alt_m(0.0);
    f.x_m(fix_m.x());
    f.y_m(fix_m.y());
    f.fix_type(sigma_m < 0.1 ? 6 : 3);  // RTK fixed for centimetre sigmas, else 3-D
    f.hdop(1.0);
    f.sigma_h_m(sigma_m);
    beacons_[b].gnss->write(f, &stop_);
    msg::GroundTruth g;
    g.stamp_ns(t);
    g.x_m(true_m.x());
    g.y_m(true_m.y());
    g.depth_m(m_.beacons[b].depth_m);
    beacons_[b].truth->write(g, &stop_);
  }

  std::optional<est::Estimate> estimate(std::size_t auv, const std::string& name,
                                        std::int64_t t) override {
    std::unique_lock<std::mutex> lock(mutex_);
    auto& est = vehicles_[auv]->estimates;
    const auto key = std::make_pair(name, t);
    const auto deadline = std::chrono::steady_clock::now() + timeout_;
    while (est.find(key) == est.end()) {
      if (stop_) throw rt::DdsError("stopped");
      if (cv_.wait_until(lock, deadline) == std::cv_status::timeout && est.find(key) == est.end())
        throw rt::DdsError("no " + name + " estimate for t = " + std::to_string(ns_to_s(t)) +
                           " s from " + vehicles_[auv]->nav->topic());
    }
    est::Estimate e = est[key];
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
      v->dvl->wait_for_acknowledgments(left());
      v->attitude->wait_for_acknowledgments(left());
      v->depth->wait_for_acknowledgments(left());
      v->range->wait_for_acknowledgments(left());
      v->truth->wait_for_acknowledgments(left());
    }
    for (const auto& b : beacons_) {
      b.gnss->wait_for_acknowledgments(left());
      b.truth->wait_for_acknowledgments(left());
    }
    if (!traffic_) return;
    auto& published = (*traffic_)["published"];
    auto& received = (*traffic_)["received"];
    for (const auto& v : vehicles_) {
      published[v->dvl->topic()] = v->dvl->published();
      published[v->attitude->topic()] = v->attitude->published();
      published[v->depth->topic()] = v->depth->published();
      published[v->range->topic()] = v->range->published();
      published[v->truth->topic()] = v->truth->published();
      received[v->nav->topic()] = v->nav->received();
    }
    for (const auto& b : beacons_) {
      published[b.gnss->topic()] = b.gnss->published();
      published[b.truth->topic()] = b.truth->published();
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
  };

  void pace(std::int64_t t_ns) {
    if (rate_ <= 0.0) return;
    const auto due = wall0_ + std::chrono::nanoseconds(static_cast<std::int64_t>(static_cast<double>(t_ns) / rate_));
    std::this_thread::sleep_until(due);
  }

  const sim::Mission& m_;
  const std::atomic<bool>& stop_;
  double rate_;
  std::int64_t truth_period_ns_;
  std::chrono::milliseconds timeout_;
  nlohmann::json* traffic_;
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
    readers_ = static_cast<int>(p.integer("readers", 1, 1, 64, "readers each sensor topic must have before the run starts"));
    recorders_ = static_cast<int>(p.integer("recorders", 0, 0, 64, "readers the ground-truth, GNSS and health topics must have before the run starts (recorders)"));
    timeout_ms_ = static_cast<int>(1000.0 * p.number("timeout_s", 60.0, "s", 0.1, 3600.0, "longest wait for discovery or an estimate"));
    truth_period_ns_ = static_cast<std::int64_t>(1e9 * p.number("truth_period_s", 1.0, "s", 0.0, 3600.0, "GroundTruth publication period (0: none)"));
    threads_ = static_cast<int>(p.integer("threads", 2, 1, 64, "worlds simulated in parallel"));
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
            auto link = std::make_unique<DdsLink>(*participant_, *mission_, namespaces_.at(plan.name), stop_, rate_,
                                                  truth_period_ns_, std::chrono::milliseconds(timeout_ms_), &stats);
            link->wait_for_peers(readers_, recorders_, std::chrono::milliseconds(timeout_ms_));
            link->start_clock();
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
        sim::write_outputs(*mission_, result, out_);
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

  std::unique_ptr<sim::Mission> mission_;
  std::uint64_t seed_ = 0;
  std::string out_;
  double rate_ = 0.0;
  int readers_ = 1;
  int recorders_ = 0;
  int timeout_ms_ = 60000;
  std::int64_t truth_period_ns_ = 0;
  int threads_ = 2;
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
