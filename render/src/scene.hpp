#pragma once
// The scene as the plots use it: finite points sorted by stamp, usable covariances only,
// labels, colours, folder names, and the errors and statistics of every estimate.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sbnav/render/render.hpp"

namespace sbnav::render::detail {

struct CleanSeries {
  std::string name;   // as given
  std::string label;  // for legends and titles
  Rgb colour;
  std::vector<TrackPoint> pts;  // finite, sorted by stamp; has_cov only where usable
};

struct CleanVehicle {
  std::string name;
  std::string folder;
  std::optional<CleanSeries> truth;
  std::vector<CleanSeries> estimates;  // drawing order: dr first, ekf and pf last
  std::vector<TrackPoint> gnss;
  std::vector<RangeCycle> ranges;
  std::vector<std::vector<ErrorSample>> errors;  // per estimate; empty without truth
  std::vector<SeriesStats> stats;                // per estimate (same order)
  std::vector<StateSeries> states;        // as given: states_plot cleans them
  std::vector<StateSeries> state_truths;
  std::vector<BoundCurve> bounds;  // of drawn estimates only: finite, sorted by stamp
};

struct CleanScene {
  std::string mission;
  std::vector<CleanVehicle> vehicles;
  std::vector<CleanSeries> beacons;
};

/// Positions farther than this from the origin of the local frame are treated as invalid.
inline constexpr double kMaxCoordinateM = 1e7;

bool usable_cov(const TrackPoint& p);

CleanScene clean_scene(const Scene& scene, const Options& opt, std::vector<std::string>& warnings);

/// b - a in nanoseconds for b >= a, exact for any two int64 stamps (no signed overflow).
inline std::uint64_t stamp_diff(std::int64_t a, std::int64_t b) {
  return static_cast<std::uint64_t>(b) - static_cast<std::uint64_t>(a);
}

/// Fraction of the way from a to b at t (a <= t <= b, a < b).
inline double stamp_fraction(std::int64_t a, std::int64_t t, std::int64_t b) {
  return static_cast<double>(stamp_diff(a, t)) / static_cast<double>(stamp_diff(a, b));
}

/// Mission time of a stamp, in seconds.
inline double seconds(std::int64_t stamp_ns) { return static_cast<double>(stamp_ns) * 1e-9; }

}  // namespace sbnav::render::detail
