#pragma once
/// @file
/// The one local frame of sbnav (docs/architecture.md, "Frames, time, units"): x north, y east,
/// z down, in metres, about a datum on the WGS-84 ellipsoid. Every conversion between latitude,
/// longitude and the local frame goes through this class: the drivers (modem, GNSS), the
/// emulators, the renderer and the live view, so that one datum gives one projection everywhere.
///
/// It is GeographicLib's LocalCartesian (exact: geodetic -> ECEF -> the tangent plane at the
/// datum, no flat-earth approximation), whose axes are east, north, up; the swap to north, east,
/// down is written here once. GeographicLib stays out of this header.

#include <Eigen/Core>
#include <memory>

namespace sbnav {

/// A position on WGS-84: latitude and longitude in degrees, height above the ellipsoid in metres.
struct Geodetic {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double height_m = 0.0;
};

class LocalFrame {
 public:
  /// Throws std::invalid_argument for a latitude outside -90..90, a longitude outside
  /// -180..180 or a non-finite value.
  explicit LocalFrame(const Geodetic& datum);

  const Geodetic& datum() const { return datum_; }

  /// x north, y east, z down of a geodetic position.
  Eigen::Vector3d to_ned(const Geodetic& g) const;
  /// The inverse of to_ned (longitude in -180..180).
  Geodetic to_geodetic(const Eigen::Vector3d& ned_m) const;

  /// The horizontal pair of to_ned for a point at the datum's height; to_geodetic_2d is its
  /// inverse on the same surface (the round trip is exact to GeographicLib's precision, and a
  /// point of the tangent plane differs from the ellipsoid's by under 1 mm within 5 km).
  Eigen::Vector2d to_local_2d(double lat_deg, double lon_deg) const;
  Geodetic to_geodetic_2d(const Eigen::Vector2d& xy_m) const;

 private:
  struct Impl;
  Geodetic datum_;
  std::shared_ptr<const Impl> impl_;  ///< immutable: copies share it
};

}  // namespace sbnav
