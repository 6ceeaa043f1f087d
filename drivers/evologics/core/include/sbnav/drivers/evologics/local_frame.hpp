#pragma once
/// @file
/// Geodetic <-> local NED (x north, y east) about a datum, on the WGS-84 ellipsoid's tangent
/// plane at the datum (meridian and prime-vertical radii of curvature). Within the few
/// kilometres of an acoustic link the flattening error is below a decimetre; both modem roles
/// use these functions with the same datum, so a position the beacon encodes as latitude and
/// longitude comes back to the same local x, y to the packet's 1e-7 deg (about 1 cm).

#include <cmath>

namespace sbnav::drivers::evologics {

struct Datum {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
};

struct LocalFrame {
  explicit LocalFrame(Datum d) : datum(d) {
    constexpr double kA = 6378137.0;
    constexpr double kE2 = 6.69437999014e-3;
    const double s = std::sin(d.lat_deg * kDegToRad);
    const double w = 1.0 - kE2 * s * s;
    meridian_m = kA * (1.0 - kE2) / (w * std::sqrt(w));
    normal_m = kA / std::sqrt(w);
    cos_lat = std::cos(d.lat_deg * kDegToRad);
  }

  void to_local(double lat_deg, double lon_deg, double& x_m, double& y_m) const {
    x_m = (lat_deg - datum.lat_deg) * kDegToRad * meridian_m;
    double dlon = lon_deg - datum.lon_deg;
    if (dlon > 180.0) dlon -= 360.0;
    if (dlon < -180.0) dlon += 360.0;
    y_m = dlon * kDegToRad * normal_m * cos_lat;
  }

  void to_geodetic(double x_m, double y_m, double& lat_deg, double& lon_deg) const {
    lat_deg = datum.lat_deg + x_m / meridian_m / kDegToRad;
    lon_deg = datum.lon_deg + y_m / (normal_m * cos_lat) / kDegToRad;
    if (lon_deg > 180.0) lon_deg -= 360.0;
    if (lon_deg < -180.0) lon_deg += 360.0;
  }

  static constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  Datum datum;
  double meridian_m = 0.0;
  double normal_m = 0.0;
  double cos_lat = 1.0;
};

}  // namespace sbnav::drivers::evologics
