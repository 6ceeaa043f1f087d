#include <gtest/gtest.h>

#include <cmath>

#include "support/paper_bank.hpp"
#include "sbnav/estimator/bank.hpp"

namespace {
using namespace sbnav::estimator;
using sbnav::test::PaperBank;
constexpr std::int64_t kDt = 100'000'000;

PaperBank config() {
  PaperBank c;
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
  PaperBank c = config();
  c.pf_config.init = PfInit::kRing;
  c.ekf = false;
  EstimatorBank bank(c);
  bank.add_dr({0, 1.0, 0.0, 50.0});
  EXPECT_FALSE(bank.estimate_at("pf", 0)->initialised);
  bank.add_range(range_at(0, {0.0, 0.0}, 50.0));
  bank.add_dr({kDt, 1.0, 0.0, 50.0});
  EXPECT_TRUE(bank.estimate_at("pf", kDt)->initialised);
}

// The estimate reports what its filter did with the last range: the EKF gates a 200 m outlier
// ("gate", with the innovation and NIS the gate tested), the PF's likelihood takes it, and the
// next good range is accepted by both.
TEST(EstimatorBank, a_gated_outlier_shows_as_rejected_by_the_ekf_until_the_next_good_range) {
  EstimatorBank bank(config());
  const RangeErrorModel model = config().range_model;
  for (std::int64_t k = 0; k <= 20; ++k) bank.add_dr({k * kDt, 1.0, 0.0, 50.0});

  // Before any range: nothing to report.
  for (const auto& e : bank.estimates_at(2 * kDt)) {
    EXPECT_EQ(e.last_range_stamp_ns, 0) << e.estimator;
    EXPECT_FALSE(e.last_range_accepted) << e.estimator;
    EXPECT_EQ(e.last_range_reason, "") << e.estimator;
    EXPECT_TRUE(std::isnan(e.last_range_innovation_m)) << e.estimator;
    EXPECT_TRUE(std::isnan(e.last_range_nis)) << e.estimator;
  }

  bank.add_range(range_at(5 * kDt, {0.5, 0.0}, 50.0));
  const auto good = bank.estimate_at("ekf", 5 * kDt);
  ASSERT_TRUE(good);
  EXPECT_EQ(good->last_range_stamp_ns, 5 * kDt);
  EXPECT_TRUE(good->last_range_accepted);
  EXPECT_EQ(good->last_range_reason, "");
  EXPECT_LT(std::fabs(good->last_range_innovation_m), 0.5);  // EKF at DR, DR exact
  EXPECT_LT(good->last_range_nis, 1.0);

  const Eigen::Vector2d x_before = bank.estimate_at("ekf", 5 * kDt)->x_m;  // at its update
  RangeObs outlier = range_at(10 * kDt, {1.0, 0.0}, 50.0);
  outlier.range_m += 200.0;
  const auto out = bank.add_range(outlier);
  ASSERT_EQ(out.size(), 2u);
  // A gated range leaves the EKF at its prediction: innovation and NIS from that state.
  const Eigen::Vector2d x_pred = bank.estimate_at("ekf", 10 * kDt)->x_m;
  const Eigen::Matrix2d p_pred = bank.estimate_at("ekf", 10 * kDt)->p_m2;
  EXPECT_NEAR((x_pred - x_before).x(), 0.5, 1e-9);
  const Eigen::RowVector2d h = range_jacobian(x_pred, 50.0, outlier.beacon_m);
  const double sigma = model.sigma_at(outlier.range_m);
  const double innovation = outlier.range_m - expected_range(x_pred, 50.0, outlier.beacon_m);
  const double nis =
      innovation * innovation / ((h * p_pred * h.transpose())(0, 0) + sigma * sigma);
  for (const std::int64_t t : {10 * kDt, 15 * kDt}) {  // reported until the next range
    const auto e = bank.estimate_at("ekf", t);
    ASSERT_TRUE(e);
    EXPECT_EQ(e->last_range_stamp_ns, 10 * kDt);
    EXPECT_FALSE(e->last_range_accepted);
    EXPECT_EQ(e->last_range_reason, "gate");
    EXPECT_NEAR(e->last_range_innovation_m, innovation, 1e-9);
    EXPECT_NEAR(e->last_range_innovation_m, 200.0, 1.0);
    EXPECT_NEAR(e->last_range_nis, nis, 1e-9 * nis);
    EXPECT_GT(e->last_range_nis, config().ekf_config.gate_nis);
    EXPECT_EQ(e->ranges_accepted, 1u);
    EXPECT_EQ(e->ranges_rejected, 1u);
  }
  const auto pf = bank.estimate_at("pf", 10 * kDt);
  ASSERT_TRUE(pf);
  EXPECT_EQ(pf->last_range_stamp_ns, 10 * kDt);
  EXPECT_TRUE(pf->last_range_accepted);  // the PF never rejects a valid range
  EXPECT_EQ(pf->last_range_reason, "");
  EXPECT_NEAR(pf->last_range_innovation_m, 200.0, 10.0);  // at its prior mean
  EXPECT_TRUE(std::isnan(pf->last_range_nis));
  EXPECT_EQ(pf->ranges_rejected, 0u);
  const auto dr = bank.estimate_at("dr", 10 * kDt);
  EXPECT_EQ(dr->last_range_stamp_ns, 0);
  EXPECT_FALSE(dr->last_range_accepted);

  bank.add_range(range_at(18 * kDt, {1.8, 0.0}, 50.0));
  const auto next = bank.estimate_at("ekf", 20 * kDt);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->last_range_stamp_ns, 18 * kDt);
  EXPECT_TRUE(next->last_range_accepted);
  EXPECT_EQ(next->last_range_reason, "");
  EXPECT_LT(std::fabs(next->last_range_innovation_m), 0.5);
  EXPECT_EQ(next->ranges_accepted, 2u);
  EXPECT_EQ(next->ranges_rejected, 1u);
  EXPECT_EQ(bank.counters().rejected.at("ekf").at("gate"), 1u);
}

// A range model of zero sigma makes R_k = 0: neither filter can use the range; both report it
// "invalid", with no innovation, and keep their state.
TEST(EstimatorBank, a_range_the_filters_cannot_weigh_is_reported_invalid_without_innovation) {
  PaperBank c = config();
  c.range_model.abs_sigma_m = 0.0;
  c.range_model.fraction = 0.0;
  c.pf_config.sigma_floor_m = 0.0;
  EstimatorBank bank(c);
  for (std::int64_t k = 0; k <= 10; ++k) bank.add_dr({k * kDt, 1.0, 0.0, 50.0});
  bank.add_range(range_at(5 * kDt, {0.5, 0.0}, 50.0));
  for (const std::string name : {"ekf", "pf"}) {
    const auto e = bank.estimate_at(name, 10 * kDt);
    ASSERT_TRUE(e) << name;
    EXPECT_EQ(e->last_range_stamp_ns, 5 * kDt) << name;
    EXPECT_FALSE(e->last_range_accepted) << name;
    EXPECT_EQ(e->last_range_reason, "invalid") << name;
    EXPECT_TRUE(std::isnan(e->last_range_innovation_m)) << name;
    EXPECT_TRUE(std::isnan(e->last_range_nis)) << name;
    EXPECT_EQ(e->ranges_rejected, 1u) << name;
  }
}

// The PF's first range places its ring: accepted, but there was no prior to innovate against.
TEST(EstimatorBank, the_range_that_places_the_pf_ring_is_accepted_without_innovation) {
  PaperBank c = config();
  c.pf_config.init = PfInit::kRing;
  EstimatorBank bank(c);
  for (std::int64_t k = 0; k <= 10; ++k) bank.add_dr({k * kDt, 1.0, 0.0, 50.0});
  bank.add_range(range_at(3 * kDt, {0.3, 0.0}, 50.0));
  const auto first = bank.estimate_at("pf", 5 * kDt);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->last_range_stamp_ns, 3 * kDt);
  EXPECT_TRUE(first->last_range_accepted);
  EXPECT_TRUE(std::isnan(first->last_range_innovation_m));
  bank.add_range(range_at(6 * kDt, {0.6, 0.0}, 50.0));
  const auto second = bank.estimate_at("pf", 10 * kDt);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->last_range_stamp_ns, 6 * kDt);
  EXPECT_TRUE(std::isfinite(second->last_range_innovation_m));
  EXPECT_TRUE(std::isnan(second->last_range_nis));
  EXPECT_EQ(second->ranges_accepted, 2u);
}

}  // namespace
