#include <gtest/gtest.h>

#include <cstring>
#include <deque>
#include <map>
#include <tuple>
#include <variant>

#include "support/paper_bank.hpp"
#include "sbnav/common/rng.hpp"
#include "sbnav/estimator/fusion.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/report.hpp"
#include "sbnav/sim/world.hpp"

namespace {
using namespace sbnav;
using namespace sbnav::sim;

// A stand-in for DDS between the simulator and the estimator: four streams (velocity,
// attitude, depth, range), each delivered in order but interleaved with the others at random
// and delayed by a random number of messages, as separate reliable writers may be.
// Every estimate a link handed to its world, by (world, auv, estimator, instant).
using EstimateLog =
    std::map<std::tuple<std::string, std::size_t, std::string, std::int64_t>, estimator::Estimate>;

class ShuffledFusionLink : public NavigationLink {
 public:
  ShuffledFusionLink(const Mission& m, std::uint64_t seed, const WorldPlan& plan,
                     std::uint64_t shuffle_seed, EstimateLog* log = nullptr)
      : rng_(shuffle_seed), world_(plan.name), log_(log) {
    for (const auto& a : m.auvs) {
      estimator::FusionConfig fc;
      fc.output_period_ns = output_period_ns(m);
      estimators_.emplace_back(bank_config(m, a, seed, plan.enabled), fc);
      streams_.emplace_back();
      ready_.emplace_back();
    }
  }
  void dr_sample(std::size_t auv, const estimator::DrSample& s) override {
    streams_[auv][0].push_back(s);
    streams_[auv][1].push_back(s);
    streams_[auv][2].push_back(s);
    deliver_some(auv);
  }
  void schedule(std::size_t auv, int beacon, std::int64_t first) override {
    estimator::RangeInput r;
    r.status = estimator::RangeInput::Status::kSchedule;
    r.next_ping_ns = first;
    r.obs.beacon_id = beacon;
    streams_[auv][3].push_back(r);
    deliver_some(auv);
  }
  void ping(std::size_t auv, int beacon, std::int64_t t, std::int64_t next,
            const std::optional<estimator::RangeObs>& obs) override {
    estimator::RangeInput r;
    r.status = obs ? estimator::RangeInput::Status::kMeasured : estimator::RangeInput::Status::kFailed;
    r.transmit_ns = t;
    r.next_ping_ns = next;
    if (obs) r.obs = *obs;
    r.obs.beacon_id = beacon;
    streams_[auv][3].push_back(r);
    deliver_some(auv);
  }
  std::optional<estimator::Estimate> estimate(std::size_t auv, const std::string& name,
                                        std::int64_t t) override {
    // Like waiting on a DDS reader: deliver until the estimate of instant t is out.
    for (;;) {
      const auto it = ready_[auv].find({name, t});
      if (it != ready_[auv].end()) {
        if (log_) (*log_)[{world_, auv, name, t}] = it->second;
        return it->second;
      }
      if (!deliver_one(auv)) return std::nullopt;
    }
  }
  estimator::BankCounters counters(std::size_t auv) const override {
    return estimators_[auv].bank().counters();
  }

 private:
  using Msg = std::variant<estimator::DrSample, estimator::RangeInput>;
  void deliver_some(std::size_t auv) {
    const int n = static_cast<int>(rng_.uniform() * 3.0);  // 0, 1 or 2: messages stay in flight
    for (int i = 0; i < n; ++i) deliver_one(auv);
  }
  bool deliver_one(std::size_t auv) {
    auto& q = streams_[auv];
    const bool dr_waiting = !q[0].empty() || !q[1].empty() || !q[2].empty();
    if (!dr_waiting && q[3].empty()) return false;
    // Ranges lag: while DR is waiting, the range stream is served only 0.2 % of the time.
    int k = 3;
    if (dr_waiting && (q[3].empty() || rng_.uniform() >= 0.002)) {
      do {
        k = static_cast<int>(rng_.uniform() * 3.0);
      } while (q[k].empty());
    }
    const Msg msg = q[k].front();
    q[k].pop_front();
    auto& f = estimators_[auv];
    if (k == 0) f.on_velocity(std::get<0>(msg).stamp_ns, std::get<0>(msg).speed_mps, true);
    if (k == 1) f.on_attitude(std::get<0>(msg).stamp_ns, std::get<0>(msg).heading_rad);
    if (k == 2) f.on_depth(std::get<0>(msg).stamp_ns, std::get<0>(msg).depth_m);
    if (k == 3) f.on_range(std::get<1>(msg));
    for (auto& e : f.take_ready()) ready_[auv][{e.estimator, e.stamp_ns}] = e;
    return true;
  }
  Rng rng_;
  std::string world_;
  EstimateLog* log_;
  std::vector<estimator::FusionEstimator> estimators_;
  std::vector<std::array<std::deque<Msg>, 4>> streams_;
  std::vector<std::map<std::pair<std::string, std::int64_t>, estimator::Estimate>> ready_;
};

// The in-process BankLink, recording the estimates it hands to its world.
class RecordingBankLink : public BankLink {
 public:
  RecordingBankLink(const Mission& m, std::uint64_t seed, const WorldPlan& plan, EstimateLog* log)
      : BankLink(m, seed, plan.enabled), world_(plan.name), log_(log) {}
  std::optional<estimator::Estimate> estimate(std::size_t auv, const std::string& name,
                                        std::int64_t t) override {
    auto e = BankLink::estimate(auv, name, t);
    if (e) (*log_)[{world_, auv, name, t}] = *e;
    return e;
  }

 private:
  std::string world_;
  EstimateLog* log_;
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The range bookkeeping each estimate carries (counters and the last range's fate) is the same
// in both logs, to the bit. Returns the number of estimates whose last range was rejected.
std::size_t expect_same_range_fields(const EstimateLog& a, const EstimateLog& b) {
  EXPECT_EQ(a.size(), b.size());
  std::size_t rejected = 0;
  for (const auto& [key, ea] : a) {
    const auto it = b.find(key);
    if (it == b.end()) {
      ADD_FAILURE() << std::get<0>(key) << "/" << std::get<2>(key) << " at " << std::get<3>(key)
                    << " missing";
      continue;
    }
    const estimator::Estimate& eb = it->second;
    const std::string where = std::get<0>(key) + "/" + std::to_string(std::get<1>(key)) + "/" +
                              std::get<2>(key) + " at " + std::to_string(std::get<3>(key));
    EXPECT_EQ(ea.ranges_accepted, eb.ranges_accepted) << where;
    EXPECT_EQ(ea.ranges_rejected, eb.ranges_rejected) << where;
    EXPECT_EQ(ea.last_range_stamp_ns, eb.last_range_stamp_ns) << where;
    EXPECT_EQ(ea.last_range_accepted, eb.last_range_accepted) << where;
    EXPECT_EQ(ea.last_range_reason, eb.last_range_reason) << where;
    EXPECT_TRUE(same_bits(ea.last_range_innovation_m, eb.last_range_innovation_m))
        << where << ": " << ea.last_range_innovation_m << " vs " << eb.last_range_innovation_m;
    EXPECT_TRUE(same_bits(ea.last_range_nis, eb.last_range_nis))
        << where << ": " << ea.last_range_nis << " vs " << eb.last_range_nis;
    EXPECT_LE(ea.last_range_stamp_ns, ea.stamp_ns) << where;
    if (!ea.last_range_accepted && !ea.last_range_reason.empty()) ++rejected;
  }
  return rejected;
}

void expect_identical(const MissionResult& a, const MissionResult& b) {
  ASSERT_EQ(a.series.size(), b.series.size());
  for (std::size_t i = 0; i < a.series.size(); ++i) {
    const auto& sa = a.series[i].samples;
    const auto& sb = b.series[i].samples;
    ASSERT_EQ(sa.size(), sb.size()) << a.series[i].estimator;
    for (std::size_t k = 0; k < sa.size(); ++k) {
      ASSERT_EQ(sa[k].t_ns, sb[k].t_ns);
      ASSERT_EQ(sa[k].est_m, sb[k].est_m) << a.series[i].vehicle << "/" << a.series[i].estimator
                                          << " sample " << k;
      ASSERT_EQ(sa[k].p_m2, sb[k].p_m2);
    }
  }
}

Mission shortened(const std::string& name, std::int64_t max_duration_s) {
  Mission m = load_mission(std::string(SBNAV_SOURCE_DIR "/missions/") + name + ".yaml");
  m.duration_ns = std::min<std::int64_t>(m.duration_ns, max_duration_s * 1'000'000'000LL);
  return m;
}

class FusionMatchesInProcess : public ::testing::TestWithParam<std::string> {};

TEST_P(FusionMatchesInProcess, shuffled_and_delayed_inputs_give_bit_identical_estimates) {
  const Mission m = shortened(GetParam(), 3600);
  EstimateLog direct_log;
  const MissionResult direct = run_with_links(m, 3, [&](const WorldPlan& plan) {
    return std::make_unique<RecordingBankLink>(m, 3, plan, &direct_log);
  });
  ASSERT_FALSE(direct_log.empty());
  for (std::uint64_t shuffle : {1u, 2u}) {
    EstimateLog fused_log;
    const MissionResult fused = run_with_links(m, 3, [&](const WorldPlan& plan) {
      return std::make_unique<ShuffledFusionLink>(m, 3, plan, shuffle, &fused_log);
    });
    expect_identical(direct, fused);
    const std::size_t rejected = expect_same_range_fields(direct_log, fused_log);
    // Where the channel makes outliers and the EKF gates, the check covers rejections too.
    bool gated = false;
    for (const auto& e : m.estimators)
      if (const auto* k = dynamic_cast<const estimator::SettingsOf<estimator::EkfConfig>*>(e.settings.get()))
        gated = gated || k->config.gate_nis > 0.0;
    if (gated && (m.acoustic.false_fraction > 0.0 || m.acoustic.multipath_fraction > 0.0)) {
      EXPECT_GT(rejected, 0u);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Missions, FusionMatchesInProcess,
                         ::testing::Values("paper_sim", "novik_bay_2014", "unknown_start",
                                           "multi_auv"));

// DR samples k = 0..last, every 0.1 s from `t0_ns`, at 1 m/s heading north and `depth_m`.
void feed_dr(estimator::FusionEstimator& f, std::int64_t t0_ns, std::int64_t last, double depth_m) {
  for (std::int64_t k = 0; k <= last; ++k) {
    f.on_velocity(t0_ns + k * 100'000'000, 1.0, true);
    f.on_attitude(t0_ns + k * 100'000'000, 0.0);
    f.on_depth(t0_ns + k * 100'000'000, depth_m);
  }
}

TEST(FusionEstimator, rejects_garbage_inputs_and_counts_them) {
  test::PaperBank bc;
  bc.pf_config.particles = 100;
  estimator::FusionConfig fc;
  fc.output_period_ns = 1'000'000'000;
  estimator::FusionEstimator f(bc, fc);
  f.on_velocity(0, std::nan(""), true);
  f.on_attitude(0, INFINITY);
  f.on_depth(0, -1e6);
  f.on_velocity(0, 1.0, true);
  f.on_attitude(0, 0.0);
  f.on_depth(0, 10.0);
  estimator::RangeInput r;
  r.transmit_ns = 0;
  r.next_ping_ns = 10'000'000'000;
  r.obs.stamp_ns = 5;
  r.obs.range_m = -4.0;
  f.on_range(r);
  r.obs.range_m = 100.0;
  r.obs.beacon_m.x() = std::nan("");
  f.on_range(r);
  r.obs.beacon_m.x() = 0.0;
  r.obs.stamp_ns = -10;  // received before it was sent
  f.on_range(r);
  EXPECT_EQ(f.counters().inputs_rejected, 6u);
  const auto ready = f.take_ready();
  ASSERT_EQ(ready.size(), 3u);  // dr, ekf, pf at t = 0
  for (const auto& e : ready) EXPECT_TRUE(e.x_m.allFinite());
}

TEST(FusionEstimator, waits_for_the_schedule_before_publishing) {
  test::PaperBank bc;
  bc.pf = false;
  estimator::FusionConfig fc;
  fc.output_period_ns = 1'000'000'000;
  estimator::FusionEstimator f(bc, fc);
  feed_dr(f, 0, 20, 5.0);
  EXPECT_TRUE(f.take_ready().empty());  // a range stamped before 1 s might still come
  estimator::RangeInput r;
  r.status = estimator::RangeInput::Status::kSchedule;
  r.next_ping_ns = 1'500'000'000;
  f.on_range(r);
  EXPECT_EQ(f.take_ready().size(), 4u);  // t = 0 and 1 s, dr and ekf
}

// The counters an estimate carries are those of its instant, whatever the arrival order.
TEST(FusionEstimator, estimates_carry_the_range_counters_of_their_instant) {
  auto run = [](bool range_first) {
    test::PaperBank bc;
    bc.pf = false;
    estimator::FusionConfig fc;
    fc.output_period_ns = 5'000'000'000;
    estimator::FusionEstimator f(bc, fc);
    estimator::RangeInput r;
    r.status = estimator::RangeInput::Status::kMeasured;
    r.transmit_ns = 7'000'000'000;
    r.next_ping_ns = 100'000'000'000;
    r.obs.stamp_ns = 7'000'000'000;
    r.obs.beacon_m = {7.0, 60.0, 1.5};
    r.obs.range_m = estimator::expected_range({7.0, 0.0}, 3.0, r.obs.beacon_m);
    estimator::RangeInput sched;
    sched.status = estimator::RangeInput::Status::kSchedule;
    sched.next_ping_ns = 7'000'000'000;
    f.on_range(sched);
    if (range_first) f.on_range(r);
    feed_dr(f, 0, 100, 3.0);
    if (!range_first) f.on_range(r);
    std::vector<std::uint64_t> accepted;
    for (const auto& e : f.take_ready())
      if (e.estimator == "ekf") accepted.push_back(e.ranges_accepted);
    return accepted;
  };
  const std::vector<std::uint64_t> expected = {0, 0, 1};  // t = 0, 5, 10 s
  EXPECT_EQ(run(true), expected);
  EXPECT_EQ(run(false), expected);
}

// A restarted source (the simulator resuming, a driver reconnecting) re-sends its last
// samples: each is dropped and counted, and the estimates are those of a single delivery.
TEST(FusionEstimator, repeated_samples_are_dropped_and_counted_and_change_nothing) {
  auto run = [](bool repeat) {
    test::PaperBank bc;
    bc.pf_config.particles = 200;
    estimator::FusionConfig fc;
    fc.output_period_ns = 5'000'000'000;
    estimator::FusionEstimator f(bc, fc);
    estimator::RangeInput sched;
    sched.status = estimator::RangeInput::Status::kSchedule;
    sched.next_ping_ns = 7'000'000'000;
    f.on_range(sched);
    estimator::RangeInput r;
    r.transmit_ns = 7'000'000'000;
    r.next_ping_ns = 12'000'000'000;
    r.obs.stamp_ns = 7'040'000'000;
    r.obs.beacon_m = {7.0, 60.0, 1.5};
    r.obs.range_m = estimator::expected_range({6.0, 0.0}, 3.0, r.obs.beacon_m);
    estimator::RangeInput failed;
    failed.status = estimator::RangeInput::Status::kFailed;
    failed.transmit_ns = 12'000'000'000;
    failed.next_ping_ns = 100'000'000'000;
    feed_dr(f, 0, 60, 3.0);
    f.on_range(r);
    if (repeat) {
      feed_dr(f, 4'000'000'000, 20, 3.0);  // 4.0 .. 6.0 s again
      f.on_range(sched);                    // a schedule repeated is harmless, not counted
      f.on_range(r);
    }
    feed_dr(f, 6'100'000'000, 80, 3.0);
    f.on_range(failed);
    if (repeat) f.on_range(failed);
    std::vector<estimator::Estimate> out = f.take_ready();
    return std::make_pair(out, f.counters());
  };
  const auto [once, c1] = run(false);
  const auto [twice, c2] = run(true);
  EXPECT_EQ(c1.inputs_repeated, 0u);
  EXPECT_EQ(c2.inputs_repeated, 21u * 3u + 2u);
  EXPECT_EQ(c2.ranges_failed, 1u);
  EXPECT_EQ(c2.dr_incomplete, 0u);
  ASSERT_EQ(once.size(), twice.size());
  ASSERT_GE(once.size(), 9u);  // dr, ekf, pf at 0, 5, 10 s
  for (std::size_t i = 0; i < once.size(); ++i) {
    EXPECT_EQ(once[i].estimator, twice[i].estimator);
    EXPECT_EQ(once[i].stamp_ns, twice[i].stamp_ns);
    EXPECT_EQ(once[i].x_m, twice[i].x_m) << once[i].estimator << " at " << once[i].stamp_ns;
    EXPECT_EQ(once[i].p_m2, twice[i].p_m2) << once[i].estimator << " at " << once[i].stamp_ns;
    EXPECT_EQ(once[i].ranges_accepted, twice[i].ranges_accepted);
  }
  EXPECT_EQ(once.back().ranges_accepted, 1u) << "the range was applied once";
}

TEST(FusionEstimator, an_incomplete_dr_sample_is_dropped_and_counted) {
  test::PaperBank bc;
  estimator::FusionConfig fc;
  fc.wait_for_schedule = false;
  estimator::FusionEstimator f(bc, fc);
  f.on_velocity(0, 1.0, true);
  f.on_attitude(0, 0.0);  // depth of t = 0 never comes
  f.on_velocity(1, 1.0, true);
  f.on_attitude(1, 0.0);
  f.on_depth(1, 3.0);
  EXPECT_EQ(f.counters().dr_incomplete, 1u);
  EXPECT_EQ(f.bank().dead_reckoner().last_stamp_ns(), 1);
}

// Each estimate carries the fate of the last range before its instant, whatever the arrival
// order: none at 0 and 5 s, the gated outlier of 7 s at 10 s, the good range of 12 s at 15 s.
TEST(FusionEstimator, estimates_carry_the_fate_of_the_last_range_before_their_instant) {
  struct Fate {
    std::int64_t stamp_ns;
    bool accepted;
    std::string reason;
    bool has_innovation;
    bool operator==(const Fate& o) const {
      return stamp_ns == o.stamp_ns && accepted == o.accepted && reason == o.reason &&
             has_innovation == o.has_innovation;
    }
  };
  auto run = [](bool ranges_first) {
    test::PaperBank bc;
    bc.pf = false;
    estimator::FusionConfig fc;
    fc.output_period_ns = 5'000'000'000;
    estimator::FusionEstimator f(bc, fc);
    std::vector<estimator::RangeInput> ranges;
    for (const std::int64_t t : {7'000'000'000LL, 12'000'000'000LL}) {
      estimator::RangeInput r;
      r.transmit_ns = t;
      r.next_ping_ns = t == 7'000'000'000LL ? 12'000'000'000LL : 100'000'000'000LL;
      r.obs.stamp_ns = t;
      r.obs.beacon_m = {7.0, 60.0, 1.5};
      const double x_m = 1e-9 * static_cast<double>(t);  // 1 m/s north
      r.obs.range_m = estimator::expected_range({x_m, 0.0}, 3.0, r.obs.beacon_m);
      if (t == 7'000'000'000LL) r.obs.range_m += 300.0;  // an outlier
      ranges.push_back(r);
    }
    estimator::RangeInput sched;
    sched.status = estimator::RangeInput::Status::kSchedule;
    sched.next_ping_ns = 7'000'000'000;
    f.on_range(sched);
    if (ranges_first)
      for (const auto& r : ranges) f.on_range(r);
    feed_dr(f, 0, 160, 3.0);
    if (!ranges_first)
      for (const auto& r : ranges) f.on_range(r);
    std::vector<Fate> fates;
    for (const auto& e : f.take_ready())
      if (e.estimator == "ekf")
        fates.push_back({e.last_range_stamp_ns, e.last_range_accepted, e.last_range_reason,
                         std::isfinite(e.last_range_innovation_m)});
    return fates;
  };
  const std::vector<Fate> expected = {{0, false, "", false},  // t = 0
                                      {0, false, "", false},  // 5 s
                                      {7'000'000'000, false, "gate", true},
                                      {12'000'000'000, true, "", true}};
  EXPECT_EQ(run(true), expected);
  EXPECT_EQ(run(false), expected);
}

}  // namespace

// A vehicle's stamps are UTC: the outputs start at the first multiple of the period that DR
// covers, not at 0 (which would mean 10^8 empty instants before the first real one).
TEST(FusionEstimator, outputs_start_at_the_first_period_multiple_of_a_utc_clock) {
  test::PaperBank bc;
  bc.pf = false;
  estimator::FusionConfig fc;
  fc.output_period_ns = 5'000'000'000;
  fc.wait_for_schedule = false;
  estimator::FusionEstimator f(bc, fc);
  const std::int64_t t0 = 1'781'000'003'250'000'000;  // 2026-06-09, 3.25 s past a multiple of 5 s
  feed_dr(f, t0, 100, 3.0);
  const auto ready = f.take_ready();
  ASSERT_EQ(ready.size(), 4u);  // dr and ekf at t0 + 1.75 s and t0 + 6.75 s
  EXPECT_EQ(ready.front().stamp_ns, t0 + 1'750'000'000);
  EXPECT_EQ(ready.back().stamp_ns, t0 + 6'750'000'000);
  EXPECT_EQ(f.next_output_ns(), t0 + 11'750'000'000);
}

// A modem that stops answering must not stop the estimates in live use: with a bound on the
// wait, an instant goes out once DR is that far past it; without one, it waits.
TEST(FusionEstimator, a_bounded_schedule_wait_publishes_without_the_modem) {
  auto run = [](std::int64_t wait_ns) {
    test::PaperBank bc;
    bc.pf = false;
    estimator::FusionConfig fc;
    fc.output_period_ns = 1'000'000'000;
    fc.max_schedule_wait_ns = wait_ns;
    estimator::FusionEstimator f(bc, fc);
    estimator::RangeInput sched;
    sched.status = estimator::RangeInput::Status::kSchedule;
    sched.next_ping_ns = 2'000'000'000;  // the last ping announced; its result never comes
    f.on_range(sched);
    feed_dr(f, 0, 100, 3.0);  // DR up to 10 s
    std::vector<std::int64_t> stamps;
    for (const auto& e : f.take_ready())
      if (e.estimator == "ekf") stamps.push_back(e.stamp_ns / 1'000'000'000);
    return stamps;
  };
  EXPECT_EQ(run(0), (std::vector<std::int64_t>{0, 1, 2}));
  EXPECT_EQ(run(3'000'000'000), (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7}));
}
