#include "sbnav/common/local_frame.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sbnav {

struct LocalFrame::Impl {
  GeographicLib::LocalCartesian enu;  // east, north, up
};

LocalFrame::LocalFrame(const Geodetic& datum) : datum_(datum) {
  if (!(std::fabs(datum.lat_deg) <= 90.0) || !(std::fabs(datum.lon_deg) <= 180.0) ||
      !std::isfinite(datum.height_m))
    throw std::invalid_argument("local frame: datum latitude must be in -90..90 deg, longitude in "
                                "-180..180 deg, height finite (got " +
                                std::to_string(datum.lat_deg) + ", " + std::to_string(datum.lon_deg) +
                                ", " + std::to_string(datum.height_m) + ")");
  auto impl = std::make_shared<Impl>();
  impl->enu.Reset(datum.lat_deg, datum.lon_deg, datum.height_m);
  impl_ = std::move(impl);
}

Eigen::Vector3d LocalFrame::to_ned(const Geodetic& g) const {
  double e = 0.0, n = 0.0, u = 0.0;
  impl_->enu.Forward(g.lat_deg, g.lon_deg, g.height_m, e, n, u);
  return {n, e, -u};  // ENU -> NED: the one place this swap is written
}

Geodetic LocalFrame::to_geodetic(const Eigen::Vector3d& ned_m) const {
  Geodetic g;
  impl_->enu.Reverse(ned_m.y(), ned_m.x(), -ned_m.z(), g.lat_deg, g.lon_deg, g.height_m);
  return g;
}

Eigen::Vector2d LocalFrame::to_local_2d(double lat_deg, double lon_deg) const {
  return to_ned({lat_deg, lon_deg, datum_.height_m}).head<2>();
}

Geodetic LocalFrame::to_geodetic_2d(const Eigen::Vector2d& xy_m) const {
  // The point of the datum's height whose horizontal pair is xy lies below the tangent plane by
  // its drop z: find z by fixed-point iteration (z depends on x, y only to second order, so
  // three rounds reach GeographicLib's own precision within hundreds of kilometres).
  double z = 0.0;
  Geodetic g;
  for (int i = 0; i < 3; ++i) {
    g = to_geodetic({xy_m.x(), xy_m.y(), z});
    z = to_ned({g.lat_deg, g.lon_deg, datum_.height_m}).z();
  }
  g = to_geodetic({xy_m.x(), xy_m.y(), z});
  g.height_m = datum_.height_m;
  return g;
}

}  // namespace sbnav
