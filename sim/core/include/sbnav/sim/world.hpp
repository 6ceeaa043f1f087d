#pragma once
/// @file
/// One simulated world and the link through which its AUVs reach their estimators. In
/// `sbnav sim` the link is an in-process EstimatorBank per AUV; in `sbnav run` it is a DDS link
/// to estimator processes. The world cannot tell the two apart, which is what makes both runs
/// give the same numbers.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "sbnav/estimator/bank.hpp"
#include "sbnav/sim/bound_tracker.hpp"
#include "sbnav/sim/mission.hpp"
#include "sbnav/sim/models.hpp"
#include "sbnav/sim/simulator.hpp"

namespace sbnav::sim {

/// What the world sends to, and asks of, the estimators of its AUVs.
class NavigationLink {
 public:
  virtual ~NavigationLink() = default;
  virtual void dr_sample(std::size_t auv, const estimator::DrSample& s) = 0;
  /// Before the first ping: beacon `beacon` will first ping `auv` at `first_ping_ns`.
  virtual void schedule(std::size_t auv, int beacon, std::int64_t first_ping_ns) = 0;
  /// A ping transmitted at `ping_ns`, the next one at `next_ping_ns`; `obs` is empty when
  /// nothing was received.
  virtual void ping(std::size_t auv, int beacon, std::int64_t ping_ns, std::int64_t next_ping_ns,
                    const std::optional<estimator::RangeObs>& obs) = 0;
  /// The estimate of `estimator` for `auv` at `t_ns`, once DR up to `t_ns` has been sent.
  virtual std::optional<estimator::Estimate> estimate(std::size_t auv, const std::string& estimator,
                                                std::int64_t t_ns) = 0;
  /// Counters of the estimators of `auv` (empty when the link cannot know them).
  virtual estimator::BankCounters counters(std::size_t auv) const = 0;
  /// The true state of `auv` at `t_ns`, after every step (for ground-truth topics), with the
  /// truth of the states the augmented estimators carry.
  virtual void truth(std::size_t /*auv*/, std::int64_t /*t_ns*/, const AuvState& /*s*/,
                     const ExtraTruth& /*extra*/) {}
  /// After every step: beacon `beacon`'s true position (for ground-truth topics).
  virtual void beacon_truth(std::size_t /*beacon*/, std::int64_t /*t_ns*/,
                            const Eigen::Vector2d& /*true_m*/) {}
  /// Once a second: beacon `beacon`'s true position and its GNSS fix (with 1-sigma error).
  virtual void beacon_fix(std::size_t /*beacon*/, std::int64_t /*t_ns*/,
                          const Eigen::Vector2d& /*true_m*/, const Eigen::Vector2d& /*fix_m*/,
                          double /*sigma_m*/) {}
};

/// What the estimators of AUV `a` run: the mission's estimators (those named in `run`), the
/// AUV's own sensor errors and the channel's noise for entries without models of their own, the
/// prior drawn from the mission seed. A vehicle's estimator component reads the same from a
/// file (vehicle_estimators_yaml).
estimator::VehicleEstimators vehicle_estimators(const Mission& m, const AuvSpec& a, std::uint64_t seed,
                                          const std::set<std::string>& run);
/// vehicle_estimators(...).bank().
estimator::BankConfig bank_config(const Mission& m, const AuvSpec& a, std::uint64_t seed,
                            const std::set<std::string>& enabled);
/// `v` as an estimators file (estimator::parse_vehicle_estimators reads it back bit for bit).
std::string vehicle_estimators_yaml(const Mission& m, const estimator::VehicleEstimators& v);

/// In-process link: one EstimatorBank per AUV.
class BankLink : public NavigationLink {
 public:
  BankLink(const Mission& m, std::uint64_t seed, const std::set<std::string>& enabled);
  void dr_sample(std::size_t auv, const estimator::DrSample& s) override;
  void schedule(std::size_t, int, std::int64_t) override {}
  void ping(std::size_t auv, int beacon, std::int64_t ping_ns, std::int64_t next_ping_ns,
            const std::optional<estimator::RangeObs>& obs) override;
  std::optional<estimator::Estimate> estimate(std::size_t auv, const std::string& estimator,
                                        std::int64_t t_ns) override;
  estimator::BankCounters counters(std::size_t auv) const override;

 private:
  std::vector<estimator::EstimatorBank> banks_;
};

/// Which worlds a mission has: name, estimators it runs, estimators it records, guide.
struct WorldPlan {
  std::string name;
  std::set<std::string> enabled;
  std::set<std::string> recorded;
  std::string guide;
};
std::vector<WorldPlan> plan_worlds(const Mission& m);

/// Every AUV and beacon of the mission, stepped at the DR rate.
class World {
 public:
  /// `models`: whose posterior bounds to follow (bound_tracker.hpp; empty: the types' own).
  World(const Mission& m, std::uint64_t seed, WorldPlan plan, std::unique_ptr<NavigationLink> link,
        const BoundModelFn& models = {});
  ~World();

  std::int64_t steps() const { return m_.duration_ns / m_.dr_period_ns; }
  /// Sends the samples of t = 0 and lets adaptive beacons plan their first leg.
  void start();
  /// Advances to t = n * dr_period.
  void step(std::int64_t n);

  const WorldPlan& plan() const { return plan_; }
  std::vector<Series> take_series() { return std::move(series_); }
  std::vector<WorldReport> reports() const;
  NavigationLink& link() { return *link_; }
  /// The true biases, scale factor, current and range scale of AUV `auv` now.
  ExtraTruth extra_truth(std::size_t auv) const;

 private:
  struct Auv;
  struct Beacon;
  struct Ping {
    std::size_t beacon;
    std::size_t auv;
    std::int64_t offset_ns;
  };
  void plan_beacon(std::size_t b, std::int64_t t);
  void transmit(std::size_t i, std::int64_t t);
  void evaluate(std::int64_t t);

  const Mission& m_;
  WorldPlan plan_;
  std::unique_ptr<NavigationLink> link_;
  std::vector<Auv> auvs_;
  std::vector<Beacon> beacons_;
  std::vector<AcousticChannel> channels_;
  std::vector<Ping> pings_;
  std::vector<Series> series_;
  /// Each series' estimator's sound speed settings (series_ order): its range-scale truth.
  std::vector<std::optional<estimator::SoundSpeedConfig>> series_sound_speed_;
  std::vector<AcousticCounters> acoustic_;
  WaterCurrent current_;
  std::unique_ptr<BoundTracker> bounds_;
};

/// Makes the link of one world.
using LinkFactory = std::function<std::unique_ptr<NavigationLink>(const WorldPlan&)>;

/// Runs every world of the mission, each through the link `make_link` gives it. Worlds run one
/// after the other, or on `threads` threads when the links allow it.
MissionResult run_with_links(const Mission& m, std::uint64_t seed, const LinkFactory& make_link,
                             const std::function<void(double)>& progress = {}, int threads = 1,
                             const BoundModelFn& models = {});

/// Output period an estimator must use so that every evaluation instant of `m` (each ranging
/// cycle and each full hour) is one of its output instants.
std::int64_t output_period_ns(const Mission& m);

}  // namespace sbnav::sim
