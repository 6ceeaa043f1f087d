#include "estimator_component.hpp"

#include <algorithm>
#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/AttitudePubSubTypes.h>
#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <sbnav/msg/HealthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>

#include <nlohmann/json.hpp>

#include <condition_variable>
#include <deque>
#include <fstream>
#include <mutex>
#include <thread>

#include "sbnav/estimator/fusion.hpp"
#include "sbnav/runtime/dds.hpp"
#include "sbnav/runtime/health.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/world.hpp"

namespace sbnav::estimator {
namespace {

est::RangeInput to_core(const msg::AcousticRange& m) {
  est::RangeInput r;
  r.status = m.status() == 1   ? est::RangeInput::Status::kFailed
             : m.status() == 2 ? est::RangeInput::Status::kSchedule
                               : est::RangeInput::Status::kMeasured;
  r.transmit_ns = m.transmit_ns();
  r.next_ping_ns = m.next_ping_ns();
  r.obs.stamp_ns = m.stamp_ns();
  r.obs.beacon_m = {m.beacon_x_m(), m.beacon_y_m(), m.beacon_z_m()};
  r.obs.range_m = m.range_m();
  r.obs.beacon_id = m.beacon_id();
  return r;
}

msg::NavEstimate to_msg(const est::Estimate& e) {
  msg::NavEstimate m;
  m.stamp_ns(e.stamp_ns);
  m.estimator(e.estimator);
  m.x_m(e.x_m.x());
  m.y_m(e.x_m.y());
  m.lat_deg(std::nan(""));
  m.lon_deg(std::nan(""));
  m.cov_xx_m2(e.p_m2(0, 0));
  m.cov_xy_m2(e.p_m2(0, 1));
  m.cov_yy_m2(e.p_m2(1, 1));
  m.n_eff(e.n_eff);
  m.initialised(e.initialised);
  m.depth_m(e.depth_m);
  // Counters as of the estimate's instant (not of its publication): output depends on inputs only.
  m.ranges_accepted(static_cast<std::uint32_t>(e.ranges_accepted));
  m.ranges_rejected(static_cast<std::uint32_t>(e.ranges_rejected));
  m.last_range_stamp_ns(e.last_range_stamp_ns);
  m.last_range_accepted(e.last_range_accepted);
  m.last_range_reason(e.last_range_reason);
  m.last_range_innovation_m(e.last_range_innovation_m);
  m.last_range_nis(e.last_range_nis);
  return m;
}

class EstimatorComponent : public rt::Component {
 public:
  EstimatorComponent() : Component("estimator") {}

 protected:
  void on_configure(rt::Params& p) override {
    const std::string mission_path = p.string("mission", "", "mission file the estimator's models come from", true);
    mission_ = std::make_unique<sim::Mission>(sim::load_mission(mission_path));
    seed_ = static_cast<std::uint64_t>(p.integer("seed", static_cast<std::int64_t>(mission_->seed), 0, INT64_MAX, "mission seed (the prior and the PF streams derive from it)"));
    const std::string world = p.string("world", "", "world of the mission (per-estimator missions: the filter's name)");
    vehicle_ = p.string("vehicle", "", "vehicle name", true);
    ns_ = p.string("ns", "", "topic namespace");
    stats_file_ = p.string("stats_file", "", "where to write message counters at release (JSON)");
    health_period_ns_ = static_cast<std::int64_t>(1e9 * p.number("health_period_s", 1.0, "s", 0.01, 3600.0, "Health publication period (wall clock)"));
    nav_readers_ = static_cast<int>(p.integer("nav_readers", 0, 0, 64, "before subscribing to the sensors, wait (up to match_timeout_s) until the nav topic has this many readers: the simulator and a recorder"));
    health_readers_ = static_cast<int>(p.integer("health_readers", 0, 0, 64, "same for the health topic (a recorder)"));
    match_timeout_ = std::chrono::milliseconds(static_cast<std::int64_t>(1000.0 * p.number("match_timeout_s", 10.0, "s", 0.0, 3600.0, "how long the first estimates wait for a nav reader to match")));
    const auto plans = sim::plan_worlds(*mission_);
    const sim::WorldPlan* plan = &plans.front();
    for (const auto& pl : plans) if (pl.name == world) plan = &pl;
    if (!world.empty() && plan->name != world) throw rt::ParamError("no world '" + world + "' in " + mission_path);
    std::size_t auv = mission_->auvs.size();
    for (std::size_t i = 0; i < mission_->auvs.size(); ++i) if (mission_->auvs[i].name == vehicle_) auv = i;
    if (auv == mission_->auvs.size()) throw rt::ParamError("no vehicle '" + vehicle_ + "' in " + mission_path);
    est::FusionConfig fc;
    fc.output_period_ns = sim::output_period_ns(*mission_);
    fc.max_schedule_wait_ns = static_cast<std::int64_t>(
        1e9 * p.number("max_range_wait_s", 0.0, "s", 0.0, 86400.0,
                       "live use: publish an instant once DR is this far past it even if the "
                       "modem's range for it has not come (0: wait for the range schedule, as "
                       "simulation and replay need)"));
    fusion_ = std::make_unique<est::FusionEstimator>(
        sim::bank_config(*mission_, mission_->auvs[auv], seed_, plan->enabled), fc);
    participant_ = std::make_unique<rt::Participant>("estimator_" + (ns_.empty() ? "" : ns_ + "_") + vehicle_);
    nav_ = std::make_unique<rt::Writer<msg::NavEstimate, msg::NavEstimatePubSubType>>(
        *participant_, rt::topic_name(ns_, vehicle_, "nav"));
    health_ = std::make_unique<rt::HealthPublisher>(*participant_, "estimator/" + (ns_.empty() ? "" : ns_ + "/") + vehicle_);
  }

  void on_activate() override {
    stop_ = false;
    stop_flag_ = false;
    // Readers that must see every estimate (a recorder) match before any input can arrive:
    // the simulator starts only once the sensor readers below exist.
    if (nav_readers_ > 0 && !nav_->wait_for_readers(nav_readers_, match_timeout_))
      throw rt::DdsError("fewer than " + std::to_string(nav_readers_) + " readers on " + nav_->topic() +
                         " within match_timeout_s");
    if (health_readers_ > 0 && !health_->wait_for_readers(health_readers_, match_timeout_))
      throw rt::DdsError("fewer than " + std::to_string(health_readers_) + " readers on " +
                         health_->topic() + " within match_timeout_s");
    auto feed = [this](auto&& f) {
      std::lock_guard<std::mutex> lock(mutex_);
      f();
      for (auto& e : fusion_->take_ready()) outbox_.push_back(to_msg(e));
      cv_.notify_all();
    };
    dvl_ = std::make_unique<rt::Reader<msg::DvlVelocity, msg::DvlVelocityPubSubType>>(
        *participant_, rt::topic_name(ns_, vehicle_, "dvl"), [this, feed](const msg::DvlVelocity& m) {
          feed([&] { fusion_->on_velocity(m.stamp_ns(), m.vx_mps(), m.valid()); });
        });
    attitude_ = std::make_unique<rt::Reader<msg::Attitude, msg::AttitudePubSubType>>(
        *participant_, rt::topic_name(ns_, vehicle_, "attitude"), [this, feed](const msg::Attitude& m) {
          feed([&] { fusion_->on_attitude(m.stamp_ns(), m.heading_rad()); });
        });
    depth_ = std::make_unique<rt::Reader<msg::Depth, msg::DepthPubSubType>>(
        *participant_, rt::topic_name(ns_, vehicle_, "depth"), [this, feed](const msg::Depth& m) {
          feed([&] { fusion_->on_depth(m.stamp_ns(), m.depth_m()); });
        });
    range_ = std::make_unique<rt::Reader<msg::AcousticRange, msg::AcousticRangePubSubType>>(
        *participant_, rt::topic_name(ns_, vehicle_, "range"), [this, feed](const msg::AcousticRange& m) {
          feed([&] { fusion_->on_range(to_core(m)); });
        });
    // Last, so that a reader that cannot be created leaves no thread behind.
    publisher_ = std::thread([this] { publish_loop(); });
  }

  void on_deactivate() override {
    if (dvl_) received_[dvl_->topic()] = dvl_->received();
    if (attitude_) received_[attitude_->topic()] = attitude_->received();
    if (depth_) received_[depth_->topic()] = depth_->received();
    if (range_) received_[range_->topic()] = range_->received();
    dvl_.reset();
    attitude_.reset();
    depth_.reset();
    range_.reset();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
      stop_flag_ = true;
      cv_.notify_all();
    }
    if (publisher_.joinable()) publisher_.join();
    publish_health();
    // Everything written reaches the readers still matched (a recorder stopped after us).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    auto left = [&] {
      return std::max(std::chrono::milliseconds(0), std::chrono::duration_cast<std::chrono::milliseconds>(
                                                        deadline - std::chrono::steady_clock::now()));
    };
    nav_->wait_for_acknowledgments(left());
    health_->wait_for_acknowledgments(left());
    write_stats();
  }

  void on_release() override {
    health_.reset();
    nav_.reset();
    participant_.reset();
  }

  std::string failure() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return failure_;
  }

 private:
  void publish_loop() {
    using Clock = std::chrono::steady_clock;
    auto next_health = Clock::now();
    // A volatile writer only delivers to readers it has matched. The first estimates follow
    // the simulator's first samples, whose reader may still be matching the writer: hold them
    // for up to match_timeout, then publish whether or not anybody listens.
    const auto give_up_waiting = Clock::now() + match_timeout_;
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      const bool can_write = nav_->matched() > 0 || Clock::now() >= give_up_waiting;
      const auto wake = std::min(next_health, Clock::now() + std::chrono::milliseconds(20));
      cv_.wait_until(lock, wake, [&] { return stop_ || (can_write && !outbox_.empty()); });
      while (!outbox_.empty() && (nav_->matched() > 0 || Clock::now() >= give_up_waiting)) {
        msg::NavEstimate m = std::move(outbox_.front());
        outbox_.pop_front();
        lock.unlock();
        try {
          nav_->write(m, &stop_flag_);
        } catch (const std::exception& e) {
          lock.lock();
          failure_ = e.what();
          return;
        }
        lock.lock();
      }
      if (stop_) {
        unsent_ += outbox_.size();
        outbox_.clear();
        return;
      }
      if (Clock::now() >= next_health) {
        lock.unlock();
        publish_health();
        lock.lock();
        next_health += std::chrono::nanoseconds(health_period_ns_);
      }
    }
  }

  void publish_health() {
    std::map<std::string, std::uint64_t> c;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto& f = fusion_->counters();
      const auto& b = fusion_->bank().counters();
      c["dr_incomplete"] = f.dr_incomplete;
      c["dr_invalid_velocity"] = f.dr_invalid_velocity;
      c["ranges_failed"] = f.ranges_failed;
      c["inputs_rejected"] = f.inputs_rejected;
      c["ranges_in"] = b.ranges_in;
      c["ranges_late"] = b.ranges_late;
      c["ranges_invalid"] = b.ranges_invalid;
      c["dr_rejected"] = b.dr_rejected;
      c["estimates_unsent"] = unsent_;
      for (const auto& [e, n] : b.accepted) c[e + ".accepted"] = n;
      for (const auto& [e, why] : b.rejected)
        for (const auto& [r, n] : why) c[e + ".rejected." + r] = n;
    }
    const bool degraded = c["inputs_rejected"] + c["ranges_invalid"] + c["dr_rejected"] > 0;
    health_->publish(degraded ? rt::HealthState::kDegraded : rt::HealthState::kNormal, c,
                     degraded ? "rejected inputs, see counters" : "");
  }

  void write_stats() {
    if (stats_file_.empty()) return;
    nlohmann::json j;
    j["component"] = name();
    j["received"] = received_;
    j["published"][nav_->topic()] = nav_->published();
    j["published"][health_->topic()] = health_->published();
    std::ofstream(stats_file_) << j.dump(2) << "\n";
  }

  std::unique_ptr<sim::Mission> mission_;
  std::uint64_t seed_ = 0;
  std::string vehicle_, ns_, stats_file_;
  std::int64_t health_period_ns_ = 1'000'000'000;
  int nav_readers_ = 0, health_readers_ = 0;
  std::unique_ptr<est::FusionEstimator> fusion_;
  std::unique_ptr<rt::Participant> participant_;
  std::unique_ptr<rt::Writer<msg::NavEstimate, msg::NavEstimatePubSubType>> nav_;
  std::unique_ptr<rt::HealthPublisher> health_;
  std::unique_ptr<rt::Reader<msg::DvlVelocity, msg::DvlVelocityPubSubType>> dvl_;
  std::unique_ptr<rt::Reader<msg::Attitude, msg::AttitudePubSubType>> attitude_;
  std::unique_ptr<rt::Reader<msg::Depth, msg::DepthPubSubType>> depth_;
  std::unique_ptr<rt::Reader<msg::AcousticRange, msg::AcousticRangePubSubType>> range_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<msg::NavEstimate> outbox_;
  bool stop_ = false;
  std::atomic<bool> stop_flag_{false};
  std::thread publisher_;
  std::string failure_;
  std::map<std::string, std::uint64_t> received_;
  std::chrono::milliseconds match_timeout_{10000};
  std::uint64_t unsent_ = 0;
};

}  // namespace

std::unique_ptr<rt::Component> make_estimator_component() {
  return std::make_unique<EstimatorComponent>();
}

}  // namespace sbnav::estimator
