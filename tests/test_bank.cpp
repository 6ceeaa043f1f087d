#include <gtest/gtest.h>

#include "sbnav/estimator/bank.hpp"

namespace {
using namespace sbnav::est;
constexpr std::int64_t kDt = 100'000'000;

BankConfig config() {
  BankConfig c;
  c.pf_config.particles = 500;
  c.pf_config.disc_radius_m = 5.0;
  c.initial_sigma_m = 3.0;
  return c;
}

RangeObs range_at(std::int64_t t, const Eigen::Vector2d& auv, double depth) {
  RangeObs o;
  o.stamp_ns = t;
  o.beacon_m = {auv.x() + 300.0, auv.y() + 200.0, 1.0};
  o.range_m = expected_range(auv, depth, o.beacon_m);
  return o;
}

TEST(EstimatorBank, runs_dr_ekf_and_pf_side_by_side) {
  EstimatorBank bank(config());
  EXPECT_EQ(bank.names(), (std::vector<std::string>{"dr", "ekf", "pf"}));
  for (std::int64_t k = 0; k <= 10; ++k) bank.add_dr({k * kDt, 1.0, 0.0, 50.0});
  const auto e = bank.estimates_at(10 * kDt);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_NEAR(e[0].x_m.x(), 1.0, 1e-12);  // 1 m/s for 1 s
  EXPECT_NEAR(e[1].x_m.x(), 1.0, 1e-12);
}

TEST(EstimatorBank, applies_a_range_only_once_dr_covers_its_stamp) {
  EstimatorBank bank(config());
  for (std::int64_t k = 0; k <= 10; ++k) bank.add_dr({k * kDt, 1.0, 0.0, 50.0});
  const std::int64_t t = 12 * kDt + 5'000'000;  // between two future DR samples
  EXPECT_TRUE(bank.add_range(range_at(t, {1.25, 0.0}, 50.0)).empty());
  EXPECT_TRUE(bank.add_dr({11 * kDt, 1.0, 0.0, 50.0}).empty());
  EXPECT_TRUE(bank.add_dr({12 * kDt, 1.0, 0.0, 50.0}).empty());
  const auto applied = bank.add_dr({13 * kDt, 1.0, 0.0, 50.0});
  ASSERT_EQ(applied.size(), 2u);  // ekf, pf
  EXPECT_EQ(applied[0].estimator, "ekf");
  EXPECT_EQ(applied[0].stamp_ns, t);
  EXPECT_TRUE(applied[0].result.accepted);
}

TEST(EstimatorBank, output_does_not_depend_on_the_arrival_order_of_queued_ranges) {
  auto run = [](bool reversed) {
    EstimatorBank bank(config());
    bank.add_dr({0, 1.0, 0.0, 50.0});
    std::vector<RangeObs> r = {range_at(5 * kDt, {0.5, 0}, 50.0),
                               range_at(15 * kDt, {1.5, 0}, 50.0),
                               range_at(25 * kDt, {2.5, 0}, 50.0)};
    if (reversed) std::reverse(r.begin(), r.end());
    for (const auto& o : r) bank.add_range(o);
    for (std::int64_t k = 1; k <= 30; ++k) bank.add_dr({k * kDt, 1.0, 0.0, 50.0});
    return bank.estimates_at(30 * kDt);
  };
  const auto a = run(false), b = run(true);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].x_m, b[i].x_m) << a[i].estimator;
    EXPECT_EQ(a[i].p_m2, b[i].p_m2) << a[i].estimator;
  }
}

TEST(EstimatorBank, counts_late_and_invalid_ranges_without_applying_them) {
  EstimatorBank bank(config());
  for (std::int64_t k = 0; k <= 20; ++k) bank.add_dr({k * kDt, 1.0, 0.0, 50.0});
  bank.add_range(range_at(15 * kDt, {1.5, 0}, 50.0));
  bank.add_range(range_at(10 * kDt, {1.0, 0}, 50.0));  // older than the one applied
  RangeObs bad = range_at(18 * kDt, {1.8, 0}, 50.0);
  bad.range_m = -3.0;
  bank.add_range(bad);
  bad.range_m = std::nan("");
  bank.add_range(bad);
  bad.range_m = 100.0;
  bad.beacon_m.x() = INFINITY;
  bank.add_range(bad);
  const auto& c = bank.counters();
  EXPECT_EQ(c.ranges_in, 5u);
  EXPECT_EQ(c.ranges_late, 1u);
  EXPECT_EQ(c.ranges_invalid, 3u);
  EXPECT_EQ(c.accepted.at("ekf"), 1u);
  EXPECT_EQ(c.accepted.at("pf"), 1u);
}

TEST(EstimatorBank, rejects_non_finite_dr_samples_and_counts_them) {
  EstimatorBank bank(config());
  bank.add_dr({0, 1.0, 0.0, 50.0});
  bank.add_dr({kDt, std::nan(""), 0.0, 50.0});
  bank.add_dr({kDt, 1.0, 0.0, 50.0});
  EXPECT_EQ(bank.counters().dr_rejected, 1u);
  EXPECT_TRUE(bank.estimates_at(kDt)[0].x_m.allFinite());
}

TEST(EstimatorBank, ring_initialised_pf_starts_at_the_first_range) {
  BankConfig c = config();
  c.pf_config.init = PfInit::kRing;
  c.ekf = false;
  EstimatorBank bank(c);
  bank.add_dr({0, 1.0, 0.0, 50.0});
  EXPECT_FALSE(bank.estimate_at("pf", 0)->initialised);
  bank.add_range(range_at(0, {0.0, 0.0}, 50.0));
  bank.add_dr({kDt, 1.0, 0.0, 50.0});
  EXPECT_TRUE(bank.particle_filter()->initialised());
  EXPECT_TRUE(bank.estimate_at("pf", kDt)->initialised);
}

}  // namespace
