#pragma once
/// @file
/// Sound speed profiles: c versus depth, and the effective (harmonic-mean) speed of a straight
/// acoustic path between two depths.

#include <stdexcept>
#include <string>
#include <vector>

namespace sbnav::estimator {

/// A profile file or table that cannot be used; the message names the file and line.
class ProfileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// c(z) linear between the points, constant beyond the first and the last.
class SoundSpeedProfile {
 public:
  struct Point {
    double depth_m = 0.0;
    double c_mps = 0.0;
  };

  /// Throws std::invalid_argument when the points break `check_point` or there are none.
  explicit SoundSpeedProfile(std::vector<Point> points);

  /// What is wrong with a point: the key ("depth_m" or "c_mps") and why; an empty key when
  /// nothing is.
  struct Problem {
    std::string key;
    std::string message;
  };
  /// Checks that `p` can follow a point at `previous_depth_m` (NaN for the first point):
  /// depths finite, in [0, 11000] m and strictly increasing; speeds in [1300, 1800] m/s.
  static Problem check_point(const Point& p, double previous_depth_m);

  double c_at(double depth_m) const;
  /// Mean slowness (s/m) of a straight path between two depths: the integral of 1/c(z) over
  /// depth divided by the depth difference; 1/c(z0) when the depths are equal.
  double mean_slowness(double z0_m, double z1_m) const;
  /// The harmonic mean of c between two depths, 1 / mean_slowness.
  double effective_mps(double z0_m, double z1_m) const { return 1.0 / mean_slowness(z0_m, z1_m); }

  const std::vector<Point>& points() const { return points_; }

 private:
  /// The integral of 1/c from the first point's depth to `z_m` (negative above it).
  double slowness_integral(double z_m) const;

  std::vector<Point> points_;
  std::vector<double> integral_at_point_;
};

/// Reads a CSV profile: one `depth_m,c_mps` pair a line; blank lines, lines starting with '#'
/// and one header line of non-numbers are skipped. Errors name `source` and the line.
SoundSpeedProfile parse_profile_csv(const std::string& text, const std::string& source);
/// Same from the file at `path`.
SoundSpeedProfile load_profile_csv(const std::string& path);

}  // namespace sbnav::estimator
