#pragma once
/// @file
/// `DdsLink`: a simulated world's navigation link over DDS (sensor, range and truth writers,
/// the lockstep wait for estimates, and the journal replay of a restarted simulator).

#include <sbnav/msg/AcousticRangePubSubTypes.h>
#include <sbnav/msg/AttitudePubSubTypes.h>
#include <sbnav/msg/DepthPubSubTypes.h>
#include <sbnav/msg/DvlVelocityPubSubTypes.h>
#include <sbnav/msg/GnssFixPubSubTypes.h>
#include <sbnav/msg/GroundTruthPubSubTypes.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <climits>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "journal.hpp"
#include "sbnav/common/local_frame.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/sim/world.hpp"

namespace sbnav::sim {

template <class T, class PST>
using WriterPtr = std::unique_ptr<runtime::dds::Writer<T, PST>>;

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
  DdsLink(runtime::dds::Participant& p, const sim::Mission& m, const std::string& world, const std::string& ns,
          const std::atomic<bool>& stop, LinkClock clock, bool sensors,
          std::int64_t truth_period_ns, std::chrono::milliseconds timeout, nlohmann::json* traffic,
          std::unique_ptr<Journal> journal = nullptr, std::deque<JournalRecord> replay = {});

  /// Waits until every sensor writer has `readers` readers, every reader a writer, and the
  /// ground-truth and GNSS writers `other_readers` readers (a recorder; device emulators).
  void wait_for_peers(int readers, int other_readers, std::chrono::milliseconds timeout);

  /// `epoch_ns`: UTC of mission time 0 (utc clock only).
  void start_clock(std::int64_t epoch_ns);

  void dr_sample(std::size_t auv, const estimator::DrSample& s) override;
  void schedule(std::size_t auv, int beacon, std::int64_t first) override;
  void ping(std::size_t auv, int beacon, std::int64_t t, std::int64_t next,
            const std::optional<estimator::RangeObs>& obs) override;
  void truth(std::size_t auv, std::int64_t t, const sim::AuvState& s, const sim::ExtraTruth& extra) override;
  void beacon_truth(std::size_t b, std::int64_t t, const Eigen::Vector2d& true_m) override;
  void beacon_fix(std::size_t b, std::int64_t t, const Eigen::Vector2d& true_m,
                  const Eigen::Vector2d& fix_m, double sigma_m) override;
  std::optional<estimator::Estimate> estimate(std::size_t auv, const std::string& name,
                                        std::int64_t t_mission) override;
  estimator::BankCounters counters(std::size_t) const override { return {}; }

  ~DdsLink() override;

 private:
  struct Vehicle {
    WriterPtr<msg::DvlVelocity, msg::DvlVelocityPubSubType> dvl;
    WriterPtr<msg::Attitude, msg::AttitudePubSubType> attitude;
    WriterPtr<msg::Depth, msg::DepthPubSubType> depth;
    WriterPtr<msg::AcousticRange, msg::AcousticRangePubSubType> range;
    WriterPtr<msg::GroundTruth, msg::GroundTruthPubSubType> truth;
    std::unique_ptr<runtime::dds::Reader<msg::NavEstimate, msg::NavEstimatePubSubType>> nav;
    std::map<std::pair<std::string, std::int64_t>, estimator::Estimate> estimates;
    // Restarted estimators: matches seen so far, instants skipped (mission time) by estimator.
    std::uint64_t nav_matches_seen = 0, range_matches_seen = 0, restarts_seen = 0;
    std::int64_t skip_through_ns = INT64_MIN;
    std::map<std::string, std::set<std::int64_t>> skipped;
  };

  std::optional<estimator::Estimate> skip(Vehicle& v, std::size_t auv, const std::string& name, std::int64_t t_mission,
                                    bool restart);

  bool replaying() const { return !replay_.empty(); }

  /// Writes, or while replaying counts what the previous instance published.
  template <class W, class M>
  void put(W& w, const M& m);

  /// The previous instance's answer for this instant (the same questions come in the same
  /// order: the simulation is deterministic). The last one switches the link to live.
  std::optional<estimator::Estimate> replay_next(Vehicle& v, std::size_t auv, const std::string& name,
                                           std::int64_t t_mission);

  /// A mission time as stamped on the wire.
  std::int64_t at(std::int64_t t_ns) const { return clock_.epoch_ns + t_ns; }

  void pace(std::int64_t t_ns);

  const sim::Mission& m_;
  LocalFrame frame_;  ///< the mission datum: the beacons' GNSS fixes get latitudes through it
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

}  // namespace sbnav::sim
