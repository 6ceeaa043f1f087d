#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace sbnav::render {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool finite_position(const TrackPoint& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) &&
         std::fabs(p.x_m) <= detail::kMaxCoordinateM && std::fabs(p.y_m) <= detail::kMaxCoordinateM;
}

bool by_stamp(const TrackPoint& a, const TrackPoint& b) { return a.stamp_ns < b.stamp_ns; }

}  // namespace

std::string series_label(const std::string& name) {
  if (name == "dr") return "DR";
  if (name == "ekf") return "EKF";
  if (name == "pf") return "PF";
  if (name == "gnss") return "GNSS fixes";
  return name;
}

Rgb series_colour(const std::string& name, std::size_t fallback_index) {
  if (name == "truth") return {0, 0, 0};
  if (name == "dr") return {213, 94, 0};      // vermillion
  if (name == "ekf") return {0, 114, 178};    // blue
  if (name == "pf") return {0, 158, 115};     // bluish green
  if (name == "gnss") return {86, 180, 233};  // sky blue
  static const Rgb others[] = {{204, 121, 167}, {120, 120, 120}, {170, 140, 0}, {86, 180, 233}};
  return others[fallback_index % (sizeof others / sizeof others[0])];
}

std::vector<ErrorSample> errors_against_truth(const Series& truth, const Series& estimate) {
  std::vector<TrackPoint> t;
  t.reserve(truth.pts.size());
  for (const auto& p : truth.pts) {
    if (finite_position(p)) t.push_back(p);
  }
  if (!std::is_sorted(t.begin(), t.end(), by_stamp)) std::stable_sort(t.begin(), t.end(), by_stamp);
  std::vector<ErrorSample> out;
  if (t.empty()) return out;
  out.reserve(estimate.pts.size());
  for (const auto& e : estimate.pts) {
    if (!finite_position(e)) continue;
    if (e.stamp_ns < t.front().stamp_ns || e.stamp_ns > t.back().stamp_ns) continue;
    // First truth point after the stamp; the one before it brackets the stamp from below.
    auto hi = std::upper_bound(t.begin(), t.end(), e, by_stamp);
    double tx = 0.0;
    double ty = 0.0;
    if (hi == t.end()) {
      tx = t.back().x_m;
      ty = t.back().y_m;
    } else {
      const TrackPoint& b = *hi;
      const TrackPoint& a = *(hi - 1);
      const double w = detail::stamp_fraction(a.stamp_ns, e.stamp_ns, b.stamp_ns);
      tx = a.x_m + w * (b.x_m - a.x_m);
      ty = a.y_m + w * (b.y_m - a.y_m);
    }
    ErrorSample s;
    s.stamp_ns = e.stamp_ns;
    s.dx_m = e.x_m - tx;
    s.dy_m = e.y_m - ty;
    s.horizontal_m = std::hypot(s.dx_m, s.dy_m);
    s.nis = kNaN;
    if (detail::usable_cov(e)) {
      const double a = e.cov_xx_m2;
      const double b = e.cov_xy_m2;
      const double d = e.cov_yy_m2;
      s.has_cov = true;
      s.sigma_x_m = std::sqrt(a);
      s.sigma_y_m = std::sqrt(d);
      const double half = 0.5 * (a - d);
      s.sigma_major_m = std::sqrt(std::max(0.0, 0.5 * (a + d) + std::hypot(half, b)));
      const double det = a * d - b * b;
      if (det > 1e-12 * std::max(1e-300, a * d)) {
        s.nis = (s.dx_m * s.dx_m * d - 2.0 * s.dx_m * s.dy_m * b + s.dy_m * s.dy_m * a) / det;
      }
    }
    out.push_back(s);
  }
  return out;
}

namespace detail {

bool usable_cov(const TrackPoint& p) {
  if (!p.has_cov) return false;
  const double a = p.cov_xx_m2;
  const double b = p.cov_xy_m2;
  const double d = p.cov_yy_m2;
  if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(d)) return false;
  if (a < 0.0 || d < 0.0) return false;
  if (a > 1e14 || d > 1e14) return false;  // a 10 000 km sigma says nothing
  return a * d - b * b >= -1e-9 * std::max(a * d, 1e-300);
}

namespace {

std::string plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// Finite points, sorted, unusable covariances dropped; warnings name what was changed.
std::vector<TrackPoint> clean_points(const std::vector<TrackPoint>& in, const std::string& what,
                                     std::vector<std::string>& warnings) {
  std::vector<TrackPoint> out;
  out.reserve(in.size());
  std::size_t bad_pos = 0;
  std::size_t bad_cov = 0;
  for (TrackPoint p : in) {
    if (!finite_position(p)) {
      ++bad_pos;
      continue;
    }
    if (p.has_cov && !usable_cov(p)) {
      ++bad_cov;
      p.has_cov = false;
    }
    out.push_back(p);
  }
  if (bad_pos > 0) {
    warnings.push_back(what + ": " + std::to_string(bad_pos) + " of " +
                       plural(in.size(), "point", "points") +
                       " skipped (non-finite, or farther than 10000 km from the origin)");
  }
  if (bad_cov > 0) {
    warnings.push_back(what + ": " + plural(bad_cov, "covariance", "covariances") +
                       " not finite or not positive semi-definite; those points drawn without");
  }
  if (!std::is_sorted(out.begin(), out.end(), by_stamp)) {
    std::stable_sort(out.begin(), out.end(), by_stamp);
    warnings.push_back(what + ": stamps not in time order; sorted");
  }
  // A publisher that was restarted and resumed (the simulator after kill -9) sends its last
  // samples again: the same stamp with the same values is one point.
  auto same = [](const TrackPoint& a, const TrackPoint& b) {
    return a.stamp_ns == b.stamp_ns && a.x_m == b.x_m && a.y_m == b.y_m && a.has_cov == b.has_cov &&
           (!a.has_cov || (a.cov_xx_m2 == b.cov_xx_m2 && a.cov_xy_m2 == b.cov_xy_m2 && a.cov_yy_m2 == b.cov_yy_m2));
  };
  const std::size_t before = out.size();
  out.erase(std::unique(out.begin(), out.end(), same), out.end());
  if (out.size() < before)
    warnings.push_back(what + ": " + plural(before - out.size(), "repeated point", "repeated points") +
                       " (same stamp, same values: a restarted publisher) drawn once");
  return out;
}

std::string folder_name(const std::string& vehicle) {
  std::string f;
  for (char c : vehicle) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    f += ok ? c : '_';
  }
  if (f.find_first_not_of('.') == std::string::npos) f.clear();  // "", ".", ".."
  return f;
}

int draw_rank(const std::string& name) {
  if (name == "dr") return 0;
  if (name == "ekf") return 2;
  if (name == "pf") return 3;
  return 1;
}

// Distance of an estimate track from the last GNSS fix: interpolated at the fix's stamp, or its
// last point when the fix comes at most 30 s after it; NaN otherwise.
double gnss_offset(const std::vector<TrackPoint>& p, const std::vector<TrackPoint>& gnss) {
  if (p.empty() || gnss.empty()) return kNaN;
  const TrackPoint& fix = gnss.back();
  constexpr std::uint64_t kAfterNs = 30'000'000'000;
  if (fix.stamp_ns < p.front().stamp_ns) return kNaN;
  if (fix.stamp_ns > p.back().stamp_ns) {
    if (stamp_diff(p.back().stamp_ns, fix.stamp_ns) > kAfterNs) return kNaN;
    return std::hypot(p.back().x_m - fix.x_m, p.back().y_m - fix.y_m);
  }
  auto hi = std::upper_bound(p.begin(), p.end(), fix, by_stamp);
  if (hi == p.end()) return std::hypot(p.back().x_m - fix.x_m, p.back().y_m - fix.y_m);
  const TrackPoint& b = *hi;
  const TrackPoint& a = *(hi - 1);
  const double w = stamp_fraction(a.stamp_ns, fix.stamp_ns, b.stamp_ns);
  return std::hypot(a.x_m + w * (b.x_m - a.x_m) - fix.x_m, a.y_m + w * (b.y_m - a.y_m) - fix.y_m);
}

SeriesStats stats_of(const std::string& vehicle, const Series& given, const CleanSeries* clean,
                     const std::vector<ErrorSample>& err, bool has_truth,
                     const std::vector<TrackPoint>& gnss) {
  SeriesStats st;
  st.vehicle = vehicle;
  st.series = given.name;
  st.points = given.pts.size();
  st.valid_points = clean ? clean->pts.size() : 0;
  st.compared = err.size();
  st.rms_m = st.max_m = st.end_m = st.end_dx_m = st.end_dy_m = kNaN;
  st.inside_95_fraction = kNaN;
  st.gnss_end_offset_m = kNaN;
  if (!err.empty()) {
    double sum2 = 0.0;
    double mx = 0.0;
    std::size_t with_cov = 0;
    std::size_t inside = 0;
    for (const auto& e : err) {
      sum2 += e.horizontal_m * e.horizontal_m;
      mx = std::max(mx, e.horizontal_m);
      if (std::isfinite(e.nis)) {
        ++with_cov;
        if (e.nis <= kChi2Dof2P95) ++inside;
      }
    }
    st.rms_m = std::sqrt(sum2 / static_cast<double>(err.size()));
    st.max_m = mx;
    st.end_m = err.back().horizontal_m;
    st.end_dx_m = err.back().dx_m;
    st.end_dy_m = err.back().dy_m;
    st.end_stamp_ns = err.back().stamp_ns;
    if (with_cov > 0) {
      st.inside_95_fraction = static_cast<double>(inside) / static_cast<double>(with_cov);
    }
  }
  if (!has_truth && clean) st.gnss_end_offset_m = gnss_offset(clean->pts, gnss);
  return st;
}

}  // namespace

CleanScene clean_scene(const Scene& scene, const Options& opt, std::vector<std::string>& warnings) {
  CleanScene out;
  out.mission = scene.mission_name.empty() ? "mission" : scene.mission_name;
  std::set<std::string> folders;
  for (std::size_t vi = 0; vi < scene.vehicles.size(); ++vi) {
    const VehicleData& v = scene.vehicles[vi];
    if (!opt.vehicle.empty() && v.vehicle != opt.vehicle) continue;
    CleanVehicle cv;
    cv.name = v.vehicle.empty() ? "vehicle" + std::to_string(vi + 1) : v.vehicle;
    if (v.vehicle.empty())
      warnings.push_back("vehicle " + std::to_string(vi + 1) + " has no name; called " + cv.name);
    cv.folder = folder_name(cv.name);
    if (cv.folder.empty()) cv.folder = "vehicle" + std::to_string(vi + 1);
    if (folders.count(cv.folder)) {
      std::string f;
      for (int k = 2;; ++k) {
        f = cv.folder + "_" + std::to_string(k);
        if (!folders.count(f)) break;
      }
      warnings.push_back(cv.name + ": another vehicle has the same folder name; written to " + f);
      cv.folder = f;
    } else if (cv.folder != cv.name) {
      warnings.push_back(cv.name + ": not a plain file name; written to folder " + cv.folder);
    }
    folders.insert(cv.folder);

    if (v.truth) {
      CleanSeries t{"truth", "truth", series_colour("truth"),
                    clean_points(v.truth->pts, cv.name + "/truth", warnings)};
      if (t.pts.empty()) {
        warnings.push_back(cv.name + ": truth has no valid points; treated as no ground truth");
      } else {
        cv.truth = std::move(t);
      }
    }

    cv.states = v.states;
    cv.state_truths = v.state_truths;
    cv.gnss = clean_points(v.gnss_fixes, cv.name + "/gnss", warnings);
    for (auto& p : cv.gnss) p.has_cov = false;

    // Estimates in drawing order; labels made unique.
    std::vector<std::size_t> order(v.estimates.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return draw_rank(v.estimates[a].name) < draw_rank(v.estimates[b].name);
    });
    std::set<std::string> labels;
    std::size_t fallback = 0;
    for (std::size_t i : order) {
      const Series& s = v.estimates[i];
      std::string name = s.name.empty() ? "estimate" + std::to_string(i + 1) : s.name;
      if (s.name.empty())
        warnings.push_back(cv.name + ": estimate " + std::to_string(i + 1) +
                           " has no name; called " + name);
      const std::string what = cv.name + "/" + name;
      CleanSeries c{name, series_label(name), series_colour(name, fallback),
                    clean_points(s.pts, what, warnings)};
      if (draw_rank(name) == 1 && name != "truth" && name != "gnss") ++fallback;
      if (labels.count(c.label)) {
        std::string l;
        for (int k = 2;; ++k) {
          l = c.label + " (" + std::to_string(k) + ")";
          if (!labels.count(l)) break;
        }
        warnings.push_back(what + ": a second series of that name; labelled " + l);
        c.label = l;
      }
      labels.insert(c.label);
      std::vector<ErrorSample> err;
      if (cv.truth) err = errors_against_truth(Series{"truth", cv.truth->pts}, Series{name, c.pts});
      if (c.pts.empty()) {
        warnings.push_back(what + (s.pts.empty() ? ": empty series" : ": no valid points") +
                           "; not drawn");
        cv.stats.push_back(stats_of(cv.name, s, nullptr, err, cv.truth.has_value(), cv.gnss));
        continue;
      }
      if (cv.truth && err.empty()) {
        warnings.push_back(what + ": no point inside the truth's time range; no errors");
      }
      cv.stats.push_back(stats_of(cv.name, s, &c, err, cv.truth.has_value(), cv.gnss));
      cv.errors.push_back(std::move(err));
      cv.estimates.push_back(std::move(c));
    }

    for (const BoundCurve& b : v.bounds) {
      const bool drawn = std::any_of(cv.estimates.begin(), cv.estimates.end(),
                                     [&](const CleanSeries& c) { return c.name == b.estimator; });
      if (!drawn) {
        warnings.push_back(cv.name + ": a bound of " + b.estimator + ", which is not drawn; left out");
        continue;
      }
      BoundCurve c{b.estimator, {}};
      for (const BoundPoint& p : b.pts)
        if (std::isfinite(p.sigma_m) && p.sigma_m >= 0.0 && p.sigma_m < kMaxCoordinateM) c.pts.push_back(p);
      std::stable_sort(c.pts.begin(), c.pts.end(),
                       [](const BoundPoint& x, const BoundPoint& y) { return x.stamp_ns < y.stamp_ns; });
      if (!c.pts.empty()) cv.bounds.push_back(std::move(c));
    }

    std::size_t bad_ranges = 0;
    for (const RangeCycle& r : v.ranges) {
      if (std::isfinite(r.beacon_x_m) && std::isfinite(r.beacon_y_m) &&
          std::isfinite(r.horizontal_range_m) && r.horizontal_range_m >= 0.0 &&
          r.horizontal_range_m < kMaxCoordinateM && std::fabs(r.beacon_x_m) <= kMaxCoordinateM &&
          std::fabs(r.beacon_y_m) <= kMaxCoordinateM) {
        cv.ranges.push_back(r);
      } else {
        ++bad_ranges;
      }
    }
    if (bad_ranges > 0) {
      warnings.push_back(cv.name + ": " + plural(bad_ranges, "ranging cycle", "ranging cycles") +
                         " with a non-finite or negative range or beacon position skipped");
    }
    std::stable_sort(
        cv.ranges.begin(), cv.ranges.end(),
        [](const RangeCycle& a, const RangeCycle& b) { return a.stamp_ns < b.stamp_ns; });

    if (!cv.truth) {
      warnings.push_back(cv.name + ": no ground truth; no errors.png, no error statistics");
    }
    out.vehicles.push_back(std::move(cv));
  }
  for (std::size_t bi = 0; bi < scene.beacons.size(); ++bi) {
    const BeaconTrack& b = scene.beacons[bi];
    const std::string name = b.name.empty() ? "beacon" + std::to_string(bi + 1) : b.name;
    static const Rgb beacon_colours[] = {{230, 159, 0}, {204, 121, 167}, {150, 150, 150}};
    CleanSeries c{name, name, beacon_colours[std::min<std::size_t>(bi, 2)],
                  clean_points(b.track.pts, "beacon " + name, warnings)};
    if (c.pts.empty()) {
      warnings.push_back("beacon " + name + ": no valid points; not drawn");
      continue;
    }
    out.beacons.push_back(std::move(c));
  }
  return out;
}

}  // namespace detail
}  // namespace sbnav::render
