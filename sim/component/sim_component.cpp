/// @file
/// The simulator component: parameters, the worlds' DDS links, outputs and Health.

#include "sim_component.hpp"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "dds_link.hpp"
#include "journal.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/health.hpp"
#include "sbnav/sim/bound_report.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/report.hpp"
#include "sbnav/sim/world.hpp"

namespace sbnav::sim {
namespace {
using namespace std::chrono_literals;

class SimComponent : public runtime::dds::Component {
 public:
  SimComponent() : Component("sim") {}
  bool finishes() const override { return true; }
  bool done() const override { return done_; }
  std::string failure() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return failure_;
  }

 protected:
  void on_configure(runtime::dds::Params& p) override {
    const std::string path = p.string("mission", "", "mission file", true);
    mission_ = std::make_unique<sim::Mission>(sim::load_mission(path));
    seed_ = static_cast<std::uint64_t>(p.integer("seed", static_cast<std::int64_t>(mission_->seed), 0, INT64_MAX, "mission seed"));
    out_ = p.string("out", "", "output folder for summary.json, estimates.csv and stats (empty: none)");
    stats_file_ = p.string("stats_file", "", "where the stats go (empty: <out>/stats-sim.json)");
    rate_ = p.number("rate", 0.0, "x real time", 0.0, 1e6, "pace at this multiple of real time; 0: as fast as the readers allow");
    const std::string clock = p.string("clock", "mission", "mission: stamps are mission time (0 at the start); utc: stamps are UTC, paced at real time, as real devices and drivers need");
    if (clock != "mission" && clock != "utc") throw runtime::dds::ParamError("clock: expected mission or utc, got '" + clock + "'");
    utc_ = clock == "utc";
    if (utc_ && rate_ != 0.0 && rate_ != 1.0) throw runtime::dds::ParamError("rate: a utc clock runs at real time (rate 1)");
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
    if (resume_ != "restart" && resume_ != "never") throw runtime::dds::ParamError("resume: expected restart or never, got '" + resume_ + "'");
    if (!journal_dir_.empty() && (utc_ || !sensors_))
      throw runtime::dds::ParamError("journal_dir: only a simulator on the mission clock with sensors can resume (a utc clock cannot be replayed)");
    participant_ = std::make_unique<runtime::dds::Participant>("sim_" + mission_->name);
    health_ = std::make_unique<runtime::dds::HealthPublisher>(*participant_, "sim/" + mission_->name);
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
        throw runtime::dds::DdsError("no recorder on " + health_->topic() + " within the timeout");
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
                spdlog::info("sim: world {}: resuming from {} ({} answers to replay)", plan.name,
                             journal->path(), replay.size());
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
      health_->publish(runtime::dds::HealthState::kNormal, c, "");
      health_->wait_for_acknowledgments(std::chrono::milliseconds(timeout_ms_));
      if (!out_.empty()) {
        // Without sensors the estimates are beyond reach: only the traffic is reported.
        if (sensors_) {
          sim::write_outputs(*mission_, result, out_);
          // For the bag (the recorder stores it at close) and the renderer's errors.png.
          sim::write_bound_json(*mission_, result, out_ + "/bound.json");
        }
        stats["published"][health_->topic()] = health_->published();
        std::ofstream(stats_file_.empty() ? out_ + "/stats-sim.json" : stats_file_) << stats.dump(2) << "\n";
      }
    } catch (const std::exception& e) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        failure_ = e.what();
      }
      try {
        health_->publish(runtime::dds::HealthState::kError, {}, e.what());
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
  std::string out_, stats_file_;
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
  std::unique_ptr<runtime::dds::Participant> participant_;
  std::unique_ptr<runtime::dds::HealthPublisher> health_;
  std::map<std::string, std::string> namespaces_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> done_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::string failure_;
};

}  // namespace

std::unique_ptr<runtime::dds::Component> make_sim_component() { return std::make_unique<SimComponent>(); }

}  // namespace sbnav::sim
