#include <gtest/gtest.h>

#include <cmath>

#include "sbnav/bridge/derived.hpp"

namespace {
using namespace sbnav::bridge;
using json = nlohmann::json;

const sbnav::Geodetic kDatum{43.0, 131.9, 0.0};

json nav(const std::string& est, double x, double y) {
  return {{"stamp_ns", 5'000'000'000}, {"estimator", est}, {"x_m", x}, {"y_m", y}, {"lat_deg", "NaN"},
          {"lon_deg", "NaN"}, {"depth_m", 10.0}, {"cov_xx_m2", 4.0}, {"cov_xy_m2", 1.0}, {"cov_yy_m2", 9.0},
          {"last_range_stamp_ns", 4'900'000'000}, {"last_range_accepted", false}, {"last_range_reason", "gate"}};
}

TEST(Derived, an_estimate_becomes_a_location_fix_that_round_trips_through_the_datum_within_a_millimetre) {
  Deriver d(kDatum);
  const auto out = d.on_message("rt/sbnav/ekf/auv1/nav", "sbnav::msg::NavEstimate", nav("ekf", 812.25, -1203.5));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].topic, "foxglove/ekf/auv1/ekf/fix");
  EXPECT_EQ(out[0].schema_name, "foxglove.LocationFix");
  const json& f = out[0].message;
  const Eigen::Vector2d back = sbnav::LocalFrame(kDatum).to_local_2d(f["latitude"], f["longitude"]);
  EXPECT_LT((back - Eigen::Vector2d(812.25, -1203.5)).norm(), 1e-3);
  EXPECT_DOUBLE_EQ(f["altitude"].get<double>(), -10.0);
  EXPECT_EQ(f["timestamp"]["sec"], 5);
  // ENU covariance, row-major: east-east is the local yy.
  EXPECT_EQ(f["position_covariance"][0], 9.0);
  EXPECT_EQ(f["position_covariance"][4], 4.0);
  EXPECT_EQ(f["position_covariance_type"], 3);
  EXPECT_EQ(out[1].topic, kSceneTopic);
}

TEST(Derived, the_95_percent_ellipse_has_the_chi_square_radius_along_each_axis) {
  Deriver d(kDatum);
  json m = nav("pf", 0.0, 0.0);
  m["cov_xy_m2"] = 0.0;
  const auto out = d.on_message("rt/sbnav/auv1/nav", "sbnav::msg::NavEstimate", m);
  const json& line = out.at(1).message["entities"][0]["lines"][0];
  EXPECT_EQ(line["type"], 1);  // LINE_LOOP
  const double k = std::sqrt(5.991464547107979);
  // The first point is along local x (north = the scene's y): sqrt(chi2) * sigma_x.
  EXPECT_NEAR(line["points"][0]["y"].get<double>(), k * 2.0, 1e-9);
  EXPECT_NEAR(line["points"][0]["z"].get<double>(), -10.0, 1e-9);  // z up
}

TEST(Derived, a_range_line_joins_the_beacon_to_the_estimate_and_shows_a_rejection) {
  Deriver d(kDatum);
  d.on_message("rt/sbnav/auv1/range", "sbnav::msg::AcousticRange",
               {{"stamp_ns", 4'900'000'000}, {"status", 0}, {"beacon_x_m", 100.0}, {"beacon_y_m", 50.0},
                {"beacon_z_m", 1.5}, {"range_m", 120.0}});
  const auto out = d.on_message("rt/sbnav/auv1/nav", "sbnav::msg::NavEstimate", nav("ekf", 0.0, 0.0));
  const json& e = out.at(1).message["entities"][0];
  ASSERT_EQ(e["lines"].size(), 2u);
  const json& l = e["lines"][1];
  EXPECT_EQ(l["type"], 2);
  EXPECT_EQ(l["points"][0], json({{"x", 50.0}, {"y", 100.0}, {"z", -1.5}}));
  EXPECT_GT(l["color"]["r"].get<double>(), 0.5);  // red: rejected
  EXPECT_EQ(e["metadata"][2]["value"], "rejected: gate");
}

TEST(Derived, health_becomes_a_log_line_on_each_transition_only) {
  Deriver d(kDatum);
  auto h = [&](int state, const std::string& err) {
    return d.on_message("rt/sbnav/health", "sbnav::msg::Health",
                        {{"stamp_ns", 1}, {"component_name", "estimator/auv1"}, {"state", state}, {"last_error", err}});
  };
  ASSERT_EQ(h(1, "").size(), 1u);
  EXPECT_TRUE(h(1, "").empty());
  const auto out = h(2, "3 ranges rejected");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].topic, kLogTopic);
  EXPECT_EQ(out[0].message["level"], 3);
  EXPECT_EQ(out[0].message["message"], "estimator/auv1: normal -> degraded (3 ranges rejected)");
}

TEST(Derived, gnss_without_latitude_and_truth_are_placed_through_the_datum_and_bad_fields_are_counted) {
  Deriver d(kDatum);
  auto out = d.on_message("rt/sbnav/asv1/gnss", "sbnav::msg::GnssFix",
                          {{"stamp_ns", 0}, {"lat_deg", "NaN"}, {"lon_deg", "NaN"}, {"alt_m", 0.0}, {"x_m", 0.0},
                           {"y_m", 0.0}, {"sigma_h_m", 0.02}});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].message["latitude"].get<double>(), 43.0, 1e-12);
  EXPECT_EQ(out[0].message["position_covariance_type"], 2);
  out = d.on_message("rt/sbnav/asv1/truth", "sbnav::msg::GroundTruth", {{"stamp_ns", 0}, {"x_m", 1.0}, {"y_m", 2.0}, {"depth_m", 0.0}});
  EXPECT_EQ(out.at(0).topic, "foxglove/asv1/truth/fix");
  EXPECT_TRUE(d.on_message("rt/sbnav/auv1/nav", "sbnav::msg::NavEstimate", {{"x_m", "oops"}}).empty());
  EXPECT_EQ(d.rejected(), 1u);
}

TEST(Derived, every_derived_schema_is_json) {
  for (const char* n : {"foxglove.LocationFix", "foxglove.SceneUpdate", "foxglove.Log"}) {
    const auto s = derived_schema(n);
    ASSERT_TRUE(s.has_value()) << n;
    EXPECT_TRUE(json::parse(*s).is_object()) << n;
  }
}

}  // namespace
