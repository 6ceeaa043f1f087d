#include "estimator_component.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/AttitudePubSubTypes.h>
#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <sbnav/msg/HealthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>
#include <sbnav/msg/SoundSpeedProfilePubSubTypes.h>

#include <nlohmann/json.hpp>

#include <condition_variable>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <iostream>
#include <fstream>
#include <mutex>
#include <set>
#include <vector>
#include <thread>

#include "sbnav/estimator/estimator_set.hpp"
#include "sbnav/estimator/fusion.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/health.hpp"
#include "nav_message.hpp"

namespace sbnav::estimator {
namespace {

estimator::RangeInput to_core(const msg::AcousticRange& m) {
  estimator::RangeInput r;
  r.status = m.status() == 1   ? estimator::RangeInput::Status::kFailed
             : m.status() == 2 ? estimator::RangeInput::Status::kSchedule
                               : estimator::RangeInput::Status::kMeasured;
  r.transmit_ns = m.transmit_ns();
  r.next_ping_ns = m.next_ping_ns();
  r.obs.stamp_ns = m.stamp_ns();
  r.obs.beacon_m = {m.beacon_x_m(), m.beacon_y_m(), m.beacon_z_m()};
  r.obs.range_m = m.range_m();
  r.obs.beacon_id = m.beacon_id();
  return r;
}

class EstimatorComponent : public runtime::dds::Component {
 public:
  EstimatorComponent() : Component("estimator") {}

 protected:
  void on_configure(runtime::dds::Params& p) override {
    const std::string path = p.string("estimators", "", "the vehicle's estimators file (models, prior, filters: estimator::VehicleEstimators; `sbnav estimators MISSION` writes one for a simulated vehicle)", true);
    vehicle_ = p.string("vehicle", "", "vehicle name", true);
    estimator::VehicleEstimators v;
    try {
      v = estimator::load_vehicle_estimators(path);
    } catch (const estimator::VehicleConfigError& e) {
      throw runtime::dds::ParamError(e.what());
    }
    if (v.vehicle.empty()) v.vehicle = vehicle_;
    if (v.vehicle != vehicle_) throw runtime::dds::ParamError(path + " is the estimators file of '" + v.vehicle + "', not of '" + vehicle_ + "'");
    ns_ = p.string("ns", "", "topic namespace");
    stats_file_ = p.string("stats_file", "", "where to write message counters at release (JSON)");
    health_period_ns_ = static_cast<std::int64_t>(1e9 * p.number("health_period_s", 1.0, "s", 0.01, 3600.0, "Health publication period (wall clock)"));
    nav_readers_ = static_cast<int>(p.integer("nav_readers", 0, 0, 64, "before subscribing to the sensors, wait (up to match_timeout_s) until the nav topic has this many readers: the simulator and a recorder"));
    health_readers_ = static_cast<int>(p.integer("health_readers", 0, 0, 64, "same for the health topic (a recorder)"));
    match_timeout_ = std::chrono::milliseconds(static_cast<std::int64_t>(1000.0 * p.number("match_timeout_s", 10.0, "s", 0.0, 3600.0, "how long the first estimates wait for a nav reader to match")));
    checkpoint_file_ = p.string("checkpoint_file", "", "after each published instant, its estimates and the DR velocity go to this file (replaced atomically); a restarted process resumes from it (empty: no checkpoints)");
    resume_ = p.string("resume", "restart", "restart: resume from checkpoint_file when the launcher restarted this process (SBNAV_LAUNCH_RESTART > 0), else start from the prior and remove a stale checkpoint; always: resume whenever the file exists; never");
    if (resume_ != "restart" && resume_ != "always" && resume_ != "never") throw runtime::dds::ParamError("resume: expected restart, always or never, got '" + resume_ + "'");
    gap_speed_sigma_mps_ = p.number("gap_speed_sigma_mps", 0.3, "m/s", 0.0, 10.0, "resuming: 1-sigma speed error assumed over the gap since the checkpoint (its covariance grows by (sigma * gap)^2)");
    estimator::FusionConfig fc;
    fc.output_period_ns = v.output_period_ns;
    fc.max_schedule_wait_ns = static_cast<std::int64_t>(
        1e9 * p.number("max_range_wait_s", 0.0, "s", 0.0, 86400.0,
                       "live use: publish an instant once DR is this far past it even if the "
                       "modem's range for it has not come (0: wait for the range schedule, as "
                       "simulation and replay need)"));
    try {
      fusion_ = std::make_unique<estimator::FusionEstimator>(v.bank(), fc);
    } catch (const std::exception& e) {  // an estimator type this build does not know
      throw runtime::dds::ParamError(path + ": " + e.what());
    }
    participant_ = std::make_unique<runtime::dds::Participant>("estimator_" + (ns_.empty() ? "" : ns_ + "_") + vehicle_);
    nav_ = std::make_unique<runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType>>(
        *participant_, runtime::dds::topic_name(ns_, vehicle_, "nav"));
    health_ = std::make_unique<runtime::dds::HealthPublisher>(*participant_, "estimator/" + (ns_.empty() ? "" : ns_ + "/") + vehicle_);
  }

  void on_activate() override {
    stop_ = false;
    stop_flag_ = false;
    resume_if_asked();
    // Readers that must see every estimate (a recorder) match before any input can arrive:
    // the simulator starts only once the sensor readers below exist.
    if (nav_readers_ > 0 && !nav_->wait_for_readers(nav_readers_, match_timeout_))
      throw runtime::dds::DdsError("fewer than " + std::to_string(nav_readers_) + " readers on " + nav_->topic() +
                         " within match_timeout_s");
    if (health_readers_ > 0 && !health_->wait_for_readers(health_readers_, match_timeout_))
      throw runtime::dds::DdsError("fewer than " + std::to_string(health_readers_) + " readers on " +
                         health_->topic() + " within match_timeout_s");
    auto feed = [this](auto&& f) {
      std::lock_guard<std::mutex> lock(mutex_);
      f();
      for (auto& e : fusion_->take_ready()) {
        if (!extra_states_problem(e.extra).empty()) ++extras_refused_;  // position goes out without them
        for (const auto& x : e.extra) extras_not_finite_ += std::isfinite(x.value) && std::isfinite(x.sigma) ? 0 : 1;
        outbox_.push_back(to_msg(e));
      }
      cv_.notify_all();
    };
    dvl_ = std::make_unique<runtime::dds::Reader<msg::DvlVelocity, msg::DvlVelocityPubSubType>>(
        *participant_, runtime::dds::topic_name(ns_, vehicle_, "dvl"), [this, feed](const msg::DvlVelocity& m) {
          feed([&] { fusion_->on_velocity(m.stamp_ns(), m.vx_mps(), m.valid(), m.water_track()); });
        });
    attitude_ = std::make_unique<runtime::dds::Reader<msg::Attitude, msg::AttitudePubSubType>>(
        *participant_, runtime::dds::topic_name(ns_, vehicle_, "attitude"), [this, feed](const msg::Attitude& m) {
          feed([&] { fusion_->on_attitude(m.stamp_ns(), m.heading_rad()); });
        });
    depth_ = std::make_unique<runtime::dds::Reader<msg::Depth, msg::DepthPubSubType>>(
        *participant_, runtime::dds::topic_name(ns_, vehicle_, "depth"), [this, feed](const msg::Depth& m) {
          feed([&] { fusion_->on_depth(m.stamp_ns(), m.depth_m()); });
        });
    range_ = std::make_unique<runtime::dds::Reader<msg::AcousticRange, msg::AcousticRangePubSubType>>(
        *participant_, runtime::dds::topic_name(ns_, vehicle_, "range"), [this, feed](const msg::AcousticRange& m) {
          feed([&] {
            fusion_->on_range(to_core(m));
            // For the latency of a range: from here to the first estimate of an instant at or
            // after its stamp, which is the first to have used it (ranges go before outputs).
            if (m.status() == 0) {
              if (range_arrivals_.size() >= kLatencySamples) range_arrivals_.pop_front();  // never published
              range_arrivals_.push_back({m.stamp_ns(), std::chrono::steady_clock::now()});
            }
          });
        });
    subscribe_sound_speed(feed);
    // Last, so that a reader that cannot be created leaves no thread behind.
    publisher_ = std::thread([this] { publish_loop(); });
  }

  void on_deactivate() override {
    if (dvl_) received_[dvl_->topic()] = dvl_->received();
    if (attitude_) received_[attitude_->topic()] = attitude_->received();
    if (depth_) received_[depth_->topic()] = depth_->received();
    if (range_) received_[range_->topic()] = range_->received();
    if (sound_speed_) received_[sound_speed_->topic()] = sound_speed_->received();
    {
      std::lock_guard<std::mutex> lock(readers_mutex_);
      dvl_.reset();
      attitude_.reset();
      depth_.reset();
      range_.reset();
      sound_speed_.reset();
    }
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
  /// Sound speed profiles (a CTD): applied by stamp with the ranges (fusion.hpp), so a replay
  /// that feeds them first gives the same estimates. An invalid one is counted and logged. The
  /// topic is latched (transient-local): an estimator that starts, or is restarted, after the
  /// cast was published gets it from the CTD's writer while that lives.
  template <class Feed>
  void subscribe_sound_speed(Feed feed) {
    sound_speed_ = std::make_unique<runtime::dds::Reader<msg::SoundSpeedProfile, msg::SoundSpeedProfilePubSubType>>(
        *participant_, runtime::dds::topic_name(ns_, vehicle_, "sound_speed"), [this, feed](const msg::SoundSpeedProfile& m) {
          feed([&] {
            const std::string why = fusion_->on_sound_speed(m.stamp_ns(), m.depth_m(), m.c_mps());
            if (!why.empty())
              spdlog::warn("estimator {}: sound speed profile of {} (stamp {} ns) rejected: {}", vehicle_,
                           m.source().to_string(), m.stamp_ns(), why);
            else
              spdlog::info("estimator {}: sound speed profile of {} with {} points from {} ns", vehicle_,
                           m.source().to_string(), m.depth_m().size(), m.stamp_ns());
          });
        },
        runtime::dds::kLatchedReaderProfile);  // a late or restarted estimator still gets the last cast
  }

  void publish_loop() {
    using Clock = std::chrono::steady_clock;
    auto next_health = Clock::now();
    // A volatile writer only delivers to readers it has matched. The first estimates follow
    // the simulator's first samples, whose reader may still be matching the writer: hold them
    // for up to match_timeout, then publish whether or not anybody listens.
    const auto give_up_waiting = Clock::now() + match_timeout_;
    std::unique_lock<std::mutex> lock(mutex_);
    // Writes with `lock` released; a failure ends the loop (reported through failure()).
    auto write = [&](const msg::NavEstimate& m) {
      lock.unlock();
      try {
        nav_->write(m, &stop_flag_);
      } catch (const std::exception& e) {
        lock.lock();
        failure_ = e.what();
        return false;
      }
      lock.lock();
      return true;
    };
    for (;;) {
      // A source of our inputs that started after our first estimates (a restarted simulator
      // resuming from its journal) waits for the estimates of the instant it stopped at, which
      // its dead predecessor may have received instead. Once that participant both reads our
      // nav topic (matched on our side) and has delivered inputs to us (so its reader had
      // matched us before it published), it gets our last instant again. Counted in
      // `published`, and as `republished` in Health.
      lock.unlock();
      const std::vector<runtime::dds::ParticipantId> fresh = new_sources();
      lock.lock();
      if (!fresh.empty()) {
        for (const auto& [name, m] : last_written_) {
          if (!write(m)) return;
          ++republished_;
        }
      }
      const bool can_write = nav_->matched() > 0 || Clock::now() >= give_up_waiting;
      const auto wake = std::min(next_health, Clock::now() + std::chrono::milliseconds(20));
      cv_.wait_until(lock, wake, [&] { return stop_ || (can_write && !outbox_.empty()); });
      bool wrote = false;
      while (!outbox_.empty() && (nav_->matched() > 0 || Clock::now() >= give_up_waiting)) {
        msg::NavEstimate m = std::move(outbox_.front());
        outbox_.pop_front();
        // The sources of the first estimates are the original ones: nothing to re-send them.
        if (last_written_.empty()) {
          lock.unlock();
          new_sources();
          lock.lock();
        }
        if (!write(m)) return;
        note_range_latencies(m.stamp_ns());
        // An instant is complete once the next message is of a later one (or none is left).
        if (!last_written_.empty() && last_written_.begin()->second.stamp_ns() != m.stamp_ns()) last_written_.clear();
        last_written_[m.estimator().to_string()] = m;
        wrote = true;
      }
      if (wrote && !checkpoint_file_.empty() && (outbox_.empty() || outbox_.front().stamp_ns() != last_written_.begin()->second.stamp_ns())) {
        const nlohmann::json j = checkpoint_json(last_written_, fusion_->last_sample());
        lock.unlock();
        write_checkpoint(j);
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

  /// Under mutex_: the ranges that the estimate of instant `stamp_ns`, just written, is the
  /// first to include; their latency from arrival to this publication. Keeps at most the
  /// last kLatencySamples (a ring: a long mission's figures are of its recent ranges).
  void note_range_latencies(std::int64_t stamp_ns) {
    const auto now = std::chrono::steady_clock::now();
    while (!range_arrivals_.empty() && range_arrivals_.front().stamp_ns <= stamp_ns) {
      const double us = std::chrono::duration<double, std::micro>(now - range_arrivals_.front().arrival).count();
      if (range_latency_us_.size() < kLatencySamples) {
        range_latency_us_.push_back(us);
        range_latency_stamp_ns_.push_back(range_arrivals_.front().stamp_ns);
      } else {
        range_latency_us_[range_latencies_ % kLatencySamples] = us;
        range_latency_stamp_ns_[range_latencies_ % kLatencySamples] = range_arrivals_.front().stamp_ns;
      }
      ++range_latencies_;
      range_arrivals_.pop_front();
    }
  }

  /// p50, p99 and max of the range latencies (microseconds), under mutex_.
  nlohmann::json range_latency_json() const {
    nlohmann::json j = {{"ranges", range_latencies_}};
    if (range_latency_us_.empty()) return j;
    std::vector<double> v = range_latency_us_;
    std::sort(v.begin(), v.end());
    const auto at = [&](double q) {  // nearest rank
      const double rank = q * static_cast<double>(v.size() - 1) + 0.5;
      return v[std::min(v.size() - 1, static_cast<std::size_t>(rank))];
    };
    j["p50_us"] = at(0.50);
    j["p99_us"] = at(0.99);
    j["max_us"] = v.back();
    j["min_us"] = v.front();
    j["above_1s"] = static_cast<std::size_t>(v.end() - std::upper_bound(v.begin(), v.end(), 1e6));
    j["samples"] = v.size();
    // The slowest ten, with the range stamps they came from, for a look at the tail.
    nlohmann::json slow = nlohmann::json::array();
    std::vector<std::size_t> idx(range_latency_us_.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return range_latency_us_[a] > range_latency_us_[b]; });
    for (std::size_t k = 0; k < std::min<std::size_t>(10, idx.size()); ++k)
      slow.push_back({{"range_stamp_ns", range_latency_stamp_ns_[idx[k]]}, {"us", range_latency_us_[idx[k]]}});
    j["slowest"] = slow;
    return j;
  }

  /// Participants that now both read our nav topic and sent us inputs, not seen before.
  std::vector<runtime::dds::ParticipantId> new_sources() {
    std::set<runtime::dds::ParticipantId> senders;
    {
      std::lock_guard<std::mutex> lock(readers_mutex_);  // deactivation deletes the readers
      if (!dvl_ || !attitude_ || !depth_ || !range_) return {};
      for (const auto& s : {dvl_->sources(), attitude_->sources(), depth_->sources(), range_->sources()})
        senders.insert(s.begin(), s.end());
    }
    std::vector<runtime::dds::ParticipantId> out;
    for (const auto& p : nav_->reader_participants())
      if (senders.count(p) && served_sources_.insert(p).second) out.push_back(p);
    return out;
  }

  void resume_if_asked() {
    if (checkpoint_file_.empty() || resume_ == "never") return;
    const char* restart = std::getenv("SBNAV_LAUNCH_RESTART");
    const bool restarted = restart && std::atoi(restart) > 0;
    std::error_code ec;
    if (!std::filesystem::exists(checkpoint_file_, ec)) return;
    if (resume_ == "restart" && !restarted) {
      std::filesystem::remove(checkpoint_file_, ec);  // a previous run's: not this mission's state
      return;
    }
    std::ifstream in(checkpoint_file_);
    try {
      estimator::ResumeState r = resume_from(nlohmann::json::parse(in));
      r.gap_speed_sigma_mps = gap_speed_sigma_mps_;
      std::lock_guard<std::mutex> lock(mutex_);
      fusion_->resume(r);
      resumed_from_ns_ = r.stamp_ns;
      spdlog::info("estimator: resuming from {} (instant {} ns)", checkpoint_file_, r.stamp_ns);
    } catch (const std::exception& e) {
      // Navigation goes on from the prior; Health says why.
      checkpoint_error_ = checkpoint_file_ + " unreadable (" + e.what() + "): started from the prior";
      spdlog::warn("estimator: {}", checkpoint_error_);
    }
  }

  void write_checkpoint(const nlohmann::json& j) {
    const std::string tmp = checkpoint_file_ + ".tmp";
    {
      std::ofstream out(tmp, std::ios::trunc);
      out << j.dump() << "\n";
      if (!out) {
        ++checkpoint_failures_;
        return;
      }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, checkpoint_file_, ec);
    if (ec) ++checkpoint_failures_;
    else ++checkpoints_;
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
      c["inputs_repeated"] = f.inputs_repeated;
      c["republished"] = republished_;
      c["ranges_in"] = b.ranges_in;
      c["ranges_late"] = b.ranges_late;
      c["ranges_invalid"] = b.ranges_invalid;
      c["dr_rejected"] = b.dr_rejected;
      c["sound_speed_profiles"] = b.sound_speed_profiles;
      c["sound_speed_rejected"] = b.sound_speed_rejected;
      c["sound_speed_late"] = b.sound_speed_late;
      c["estimates_unsent"] = unsent_;
      c["checkpoints"] = checkpoints_;
      c["checkpoint_failures"] = checkpoint_failures_;
      c["extra_states_refused"] = extras_refused_;
      c["extra_states_not_finite"] = extras_not_finite_;
      if (resumed_from_ns_ != INT64_MIN) c["resumed_from_ns"] = static_cast<std::uint64_t>(resumed_from_ns_);
      for (const auto& [e, n] : b.accepted) c[e + ".accepted"] = n;
      for (const auto& [e, why] : b.rejected)
        for (const auto& [r, n] : why) c[e + ".rejected." + r] = n;
    }
    const bool degraded = c["inputs_rejected"] + c["ranges_invalid"] + c["dr_rejected"] + c["checkpoint_failures"] + c["extra_states_refused"] + c["sound_speed_rejected"] > 0 ||
                          !checkpoint_error_.empty();
    health_->publish(degraded ? runtime::dds::HealthState::kDegraded : runtime::dds::HealthState::kNormal, c,
                     !checkpoint_error_.empty() ? checkpoint_error_ : degraded ? "rejected inputs, see counters" : "");
  }

  void write_stats() {
    if (stats_file_.empty()) return;
    nlohmann::json j;
    j["component"] = name();
    j["received"] = received_;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      j["inputs_repeated"] = fusion_->counters().inputs_repeated;
      j["republished"] = republished_;
      const auto& f = fusion_->counters();
      j["fusion"] = {{"dr_incomplete", f.dr_incomplete},
                     {"inputs_rejected", f.inputs_rejected},
                     {"ranges_failed", f.ranges_failed},
                     {"next_output_ns", fusion_->next_output_ns()},
                     {"last_dr_ns", fusion_->last_sample().stamp_ns}};
      // Real time from a measured range's arrival to the first NavEstimate that used it
      // (written): what a vehicle waits for a fix. In simulation it measures the pacing.
      j["range_to_estimate_latency"] = range_latency_json();
    }
    j["published"][nav_->topic()] = nav_->published();
    j["published"][health_->topic()] = health_->published();
    std::ofstream(stats_file_) << j.dump(2) << "\n";
  }

  std::string vehicle_, ns_, stats_file_;
  std::int64_t health_period_ns_ = 1'000'000'000;
  int nav_readers_ = 0, health_readers_ = 0;
  std::unique_ptr<estimator::FusionEstimator> fusion_;
  std::unique_ptr<runtime::dds::Participant> participant_;
  std::unique_ptr<runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType>> nav_;
  std::unique_ptr<runtime::dds::HealthPublisher> health_;
  std::unique_ptr<runtime::dds::Reader<msg::DvlVelocity, msg::DvlVelocityPubSubType>> dvl_;
  std::unique_ptr<runtime::dds::Reader<msg::Attitude, msg::AttitudePubSubType>> attitude_;
  std::unique_ptr<runtime::dds::Reader<msg::Depth, msg::DepthPubSubType>> depth_;
  std::unique_ptr<runtime::dds::Reader<msg::AcousticRange, msg::AcousticRangePubSubType>> range_;
  std::unique_ptr<runtime::dds::Reader<msg::SoundSpeedProfile, msg::SoundSpeedProfilePubSubType>> sound_speed_;
  mutable std::mutex mutex_;
  std::mutex readers_mutex_;  // the sensor readers' lifetime against the publish thread
  std::condition_variable cv_;
  std::deque<msg::NavEstimate> outbox_;
  bool stop_ = false;
  std::atomic<bool> stop_flag_{false};
  std::thread publisher_;
  std::string failure_;
  std::map<std::string, std::uint64_t> received_;
  std::chrono::milliseconds match_timeout_{10000};
  std::uint64_t unsent_ = 0;
  std::string checkpoint_file_, resume_, checkpoint_error_;
  double gap_speed_sigma_mps_ = 0.3;
  // The last instant published, by estimator (publish thread only: read there unlocked).
  std::map<std::string, msg::NavEstimate> last_written_;
  std::set<runtime::dds::ParticipantId> served_sources_;  // publish thread only
  std::uint64_t checkpoints_ = 0, checkpoint_failures_ = 0, republished_ = 0;
  // Estimates whose extra states could not go out (over NavEstimate's bounds), and extra
  // states published as not known (NaN value or sigma).
  std::uint64_t extras_refused_ = 0, extras_not_finite_ = 0;
  std::int64_t resumed_from_ns_ = INT64_MIN;
  struct RangeArrival {
    std::int64_t stamp_ns;
    std::chrono::steady_clock::time_point arrival;
  };
  static constexpr std::size_t kLatencySamples = 100000;
  std::deque<RangeArrival> range_arrivals_;  // under mutex_
  std::vector<double> range_latency_us_;     // under mutex_
  std::vector<std::int64_t> range_latency_stamp_ns_;  // under mutex_: the range of each
  std::uint64_t range_latencies_ = 0;        // under mutex_
};

}  // namespace

std::unique_ptr<runtime::dds::Component> make_estimator_component() {
  return std::make_unique<EstimatorComponent>();
}

}  // namespace sbnav::estimator
