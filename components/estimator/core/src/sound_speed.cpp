#include "sbnav/estimator/sound_speed.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace sbnav::estimator {
namespace {

constexpr double kMinC_mps = 1300.0, kMaxC_mps = 1800.0, kMaxDepth_m = 11000.0;

std::string str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// The integral of 1/(c0 + g z) over [0, dz] with g = (c1 - c0) / dz: ln(c1 / c0) / g, written
// with log1p so that a nearly uniform layer keeps its precision.
double layer_integral(double dz, double c0, double c1) {
  const double x = (c1 - c0) / c0;
  if (std::fabs(x) < 1e-12) return dz / c0 * (1.0 - 0.5 * x);
  return dz / c0 * std::log1p(x) / x;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool parse_double(const std::string& field, double& v) {
  if (field.empty()) return false;
  char* end = nullptr;
  v = std::strtod(field.c_str(), &end);
  return end == field.c_str() + field.size();
}

}  // namespace

SoundSpeedProfile::Problem SoundSpeedProfile::check_point(const Point& p, double previous_depth_m) {
  if (std::isnan(p.depth_m)) return {"depth_m", "NaN is not a depth"};
  if (!std::isfinite(p.depth_m) || p.depth_m < 0.0 || p.depth_m > kMaxDepth_m)
    return {"depth_m", str(p.depth_m) + " is outside [0, 11000] m"};
  if (!std::isnan(previous_depth_m) && !(p.depth_m > previous_depth_m))
    return {"depth_m",
            "depths must increase: " + str(p.depth_m) + " after " + str(previous_depth_m)};
  if (std::isnan(p.c_mps)) return {"c_mps", "NaN is not a sound speed"};
  if (!(p.c_mps > 0.0)) return {"c_mps", "a sound speed must be positive, got " + str(p.c_mps)};
  if (!std::isfinite(p.c_mps) || p.c_mps < kMinC_mps || p.c_mps > kMaxC_mps)
    return {"c_mps", str(p.c_mps) + " m/s is outside sea water's [1300, 1800] m/s"};
  return {};
}

SoundSpeedProfile::SoundSpeedProfile(std::vector<Point> points) : points_(std::move(points)) {
  if (points_.empty())
    throw std::invalid_argument("a sound speed profile needs at least one point");
  double previous = std::numeric_limits<double>::quiet_NaN();
  for (const Point& p : points_) {
    const Problem why = check_point(p, previous);
    if (!why.key.empty()) throw std::invalid_argument(why.key + ": " + why.message);
    previous = p.depth_m;
  }
  integral_at_point_.assign(points_.size(), 0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) {
    const Point &a = points_[i - 1], &b = points_[i];
    integral_at_point_[i] =
        integral_at_point_[i - 1] + layer_integral(b.depth_m - a.depth_m, a.c_mps, b.c_mps);
  }
}

double SoundSpeedProfile::c_at(double z) const {
  if (z <= points_.front().depth_m) return points_.front().c_mps;
  if (z >= points_.back().depth_m) return points_.back().c_mps;
  const auto it = std::upper_bound(points_.begin(), points_.end(), z,
                                   [](double d, const Point& p) { return d < p.depth_m; });
  const Point &b = *it, &a = *(it - 1);
  return a.c_mps + (b.c_mps - a.c_mps) * (z - a.depth_m) / (b.depth_m - a.depth_m);
}

double SoundSpeedProfile::slowness_integral(double z) const {
  const Point& first = points_.front();
  if (z <= first.depth_m) return (z - first.depth_m) / first.c_mps;
  const Point& last = points_.back();
  if (z >= last.depth_m) return integral_at_point_.back() + (z - last.depth_m) / last.c_mps;
  const auto it = std::upper_bound(points_.begin(), points_.end(), z,
                                   [](double d, const Point& p) { return d < p.depth_m; });
  const std::size_t i = static_cast<std::size_t>(it - points_.begin()) - 1;
  const Point& a = points_[i];
  return integral_at_point_[i] + layer_integral(z - a.depth_m, a.c_mps, c_at(z));
}

double SoundSpeedProfile::mean_slowness(double z0, double z1) const {
  if (z0 == z1) return 1.0 / c_at(z0);
  return (slowness_integral(z1) - slowness_integral(z0)) / (z1 - z0);
}

SoundSpeedProfile parse_profile_csv(const std::string& text, const std::string& source) {
  std::vector<SoundSpeedProfile::Point> points;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  double previous = std::numeric_limits<double>::quiet_NaN();
  auto fail = [&](const std::string& msg) {
    throw ProfileError(source + ":" + std::to_string(line_no) + ": " + msg);
  };
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto comma = t.find(',');
    if (comma == std::string::npos || t.find(',', comma + 1) != std::string::npos)
      fail("expected two fields 'depth_m,c_mps', got '" + t + "'");
    const std::string f0 = trim(t.substr(0, comma)), f1 = trim(t.substr(comma + 1));
    SoundSpeedProfile::Point p;
    const bool n0 = parse_double(f0, p.depth_m), n1 = parse_double(f1, p.c_mps);
    if (!n0 && !n1 && points.empty() && !header_seen) {
      header_seen = true;
      continue;
    }
    if (!n0) fail("'depth_m': not a number: '" + f0 + "'");
    if (!n1) fail("'c_mps': not a number: '" + f1 + "'");
    const auto why = SoundSpeedProfile::check_point(p, previous);
    if (!why.key.empty()) fail("'" + why.key + "': " + why.message);
    previous = p.depth_m;
    points.push_back(p);
  }
  if (points.empty()) {
    line_no = std::max(line_no, 1);
    fail("no 'depth_m,c_mps' rows");
  }
  return SoundSpeedProfile(std::move(points));
}

SoundSpeedProfile load_profile_csv(const std::string& path) {
  // A profile is a small regular file: never a device or FIFO that would block or never end.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw ProfileError(path + ": cannot open sound speed profile (no such regular file)");
  if (std::filesystem::file_size(path, ec) > (1u << 20))
    throw ProfileError(path + ": a sound speed profile larger than 1 MiB is not plausible");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ProfileError(path + ": cannot open sound speed profile");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_profile_csv(ss.str(), path);
}

}  // namespace sbnav::estimator
