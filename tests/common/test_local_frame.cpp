// The one local frame (common/local_frame.hpp): axes, round trips, against known geodesy, bad datums.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "sbnav/common/local_frame.hpp"

using sbnav::Geodetic;
using sbnav::LocalFrame;

namespace {
const Geodetic kDatum{43.0, 131.9, 10.0};  // Novik Bay, Vladivostok (the paper's sea trial)
}

TEST(LocalFrame, AxesAreNorthEastDown) {
  const LocalFrame f(kDatum);
  const Eigen::Vector3d north = f.to_ned({kDatum.lat_deg + 0.01, kDatum.lon_deg, kDatum.height_m});
  EXPECT_GT(north.x(), 1000.0);
  EXPECT_NEAR(north.y(), 0.0, 1e-6);
  const Eigen::Vector3d east = f.to_ned({kDatum.lat_deg, kDatum.lon_deg + 0.01, kDatum.height_m});
  EXPECT_GT(east.y(), 700.0);
  EXPECT_NEAR(east.x(), 0.0, 0.1);  // the parallel curves north of the tangent plane (5 cm at 800 m)
  const Eigen::Vector3d up = f.to_ned({kDatum.lat_deg, kDatum.lon_deg, kDatum.height_m + 5.0});
  EXPECT_NEAR(up.z(), -5.0, 1e-9);
  EXPECT_NEAR(f.to_ned(kDatum).norm(), 0.0, 1e-9);
}

TEST(LocalFrame, AgreesWithTheEllipsoidsRadiiOfCurvature) {
  // Near the datum, a small step in latitude is M dphi and in longitude N cos(phi) dlambda
  // (WGS-84 meridian and prime-vertical radii).
  const LocalFrame f(kDatum);
  constexpr double a = 6378137.0, e2 = 6.69437999014e-3, d2r = M_PI / 180.0;
  const double s = std::sin(kDatum.lat_deg * d2r), w = 1.0 - e2 * s * s;
  const double m = a * (1.0 - e2) / (w * std::sqrt(w)), n = a / std::sqrt(w);
  const double dlat = 1e-4, dlon = 1e-4;  // about 11 m and 8 m
  EXPECT_NEAR(f.to_ned({kDatum.lat_deg + dlat, kDatum.lon_deg, 0.0}).x(), (m + 0.0) * dlat * d2r, 0.01);
  EXPECT_NEAR(f.to_ned({kDatum.lat_deg, kDatum.lon_deg + dlon, kDatum.height_m}).y(),
              (n + kDatum.height_m) * std::cos(kDatum.lat_deg * d2r) * dlon * d2r, 0.001);
}

TEST(LocalFrame, RoundTripsIn3dAnd2d) {
  const LocalFrame f(kDatum);
  for (const Eigen::Vector3d p : {Eigen::Vector3d(1234.5, -987.6, 3.0), Eigen::Vector3d(-5000.0, 5000.0, 500.0),
                                  Eigen::Vector3d(0.1, 0.2, -1.0)}) {
    const Geodetic g = f.to_geodetic(p);
    EXPECT_NEAR((f.to_ned(g) - p).norm(), 0.0, 1e-6);
    const Eigen::Vector2d xy = p.head<2>();
    const Geodetic g2 = f.to_geodetic_2d(xy);
    EXPECT_NEAR(g2.height_m, kDatum.height_m, 1e-6);
    EXPECT_NEAR((f.to_local_2d(g2.lat_deg, g2.lon_deg) - xy).norm(), 0.0, 1e-6);
  }
}

TEST(LocalFrame, TheDateLineWraps) {
  const LocalFrame f({-17.0, 179.999, 0.0});
  const Eigen::Vector2d east = f.to_local_2d(-17.0, -179.999);  // 0.002 deg east, across the line
  EXPECT_NEAR(east.y(), 0.002 * M_PI / 180.0 * 6378137.0 * std::cos(17.0 * M_PI / 180.0), 1.0);
  const Geodetic back = f.to_geodetic_2d(east);
  EXPECT_NEAR(back.lon_deg, -179.999, 1e-9);
}

TEST(LocalFrame, RejectsABadDatum) {
  EXPECT_THROW(LocalFrame({91.0, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(LocalFrame({0.0, 181.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(LocalFrame({NAN, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(LocalFrame({0.0, 0.0, INFINITY}), std::invalid_argument);
}
