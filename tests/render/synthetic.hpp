#pragma once
// Synthetic scenes for the renderer's tests, benchmark and sample images. Deterministic on any
// standard library (sbnav::Rng).

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

#include "sbnav/common/rng.hpp"
#include "sbnav/render/render.hpp"

namespace sbnav::render::synth {

inline std::int64_t ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

struct Config {
  std::string mission = "synthetic";
  std::string vehicle = "auv1";
  double duration_s = 3600.0;
  double truth_period_s = 1.0;
  double dr_period_s = 1.0;
  double filter_period_s = 20.0;
  double cycle_s = 50.0;  // ranging cycle
  std::uint64_t seed = 1;
  bool straight = false;  // paper mission: straight north at 1 m/s; else a wobbly circle
  double filter_sigma_m = 1.5;
  double dr_drift_mps[2] = {0.03, 0.02};  // north, east
  double beacon_radius_m = 300.0;
};

struct Pos {
  double n = 0.0;
  double e = 0.0;
};

inline Pos truth_at(const Config& c, double t) {
  if (c.straight) return {1.0 * t, 0.0};
  const double w = 2.0 * M_PI / c.duration_s;  // one lap
  const double th = w * t;
  const double r = 800.0 + 90.0 * std::sin(3.0 * th);
  return {r * std::sin(th), 800.0 - r * std::cos(th)};
}

inline Pos beacon_at(const Config& c, double t) {
  const Pos p = truth_at(c, t);
  const double a = 2.0 * M_PI * t / (c.cycle_s * 18.0);  // 20 degrees per cycle
  return {p.n + c.beacon_radius_m * std::cos(a), p.e + c.beacon_radius_m * std::sin(a)};
}

inline Series sample(const std::string& name, double period_s, double duration_s,
                     const std::function<TrackPoint(double)>& f) {
  Series s{name, {}};
  const auto n = static_cast<std::size_t>(std::floor(duration_s / period_s + 1e-9)) + 1;
  s.pts.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * period_s;
    TrackPoint p = f(t);
    p.stamp_ns = ns(t);
    s.pts.push_back(p);
  }
  return s;
}

/// One AUV: truth, a drifting DR, noisy EKF and PF with covariances, ranges; one beacon.
inline VehicleData vehicle(const Config& c, Rng& rng) {
  VehicleData v;
  v.vehicle = c.vehicle;
  v.truth = sample("truth", c.truth_period_s, c.duration_s, [&](double t) {
    const Pos p = truth_at(c, t);
    TrackPoint q;
    q.x_m = p.n;
    q.y_m = p.e;
    return q;
  });
  // DR: a drift ramp plus a random walk, covariance growing with time.
  double wn = 0.0;
  double we = 0.0;
  v.estimates.push_back(sample("dr", c.dr_period_s, c.duration_s, [&](double t) {
    wn += rng.normal(0.0, 0.02 * std::sqrt(c.dr_period_s));
    we += rng.normal(0.0, 0.02 * std::sqrt(c.dr_period_s));
    const Pos p = truth_at(c, t);
    TrackPoint q;
    q.x_m = p.n + c.dr_drift_mps[0] * t + wn;
    q.y_m = p.e + c.dr_drift_mps[1] * t + we;
    q.has_cov = true;
    q.cov_xx_m2 = 1.0 + std::pow(0.03 * t, 2);
    q.cov_yy_m2 = 1.0 + std::pow(0.025 * t, 2);
    q.cov_xy_m2 = 0.2 * std::sqrt(q.cov_xx_m2 * q.cov_yy_m2);
    return q;
  }));
  // Filters: truth plus an AR(1) error of about filter_sigma_m, consistent covariances.
  for (const char* name : {"ekf", "pf"}) {
    double en = 0.0;
    double ee = 0.0;
    const double rho = 0.9;
    const double s = c.filter_sigma_m;
    v.estimates.push_back(sample(name, c.filter_period_s, c.duration_s, [&](double t) {
      en = rho * en + std::sqrt(1.0 - rho * rho) * rng.normal(0.0, s);
      ee = rho * ee + std::sqrt(1.0 - rho * rho) * rng.normal(0.0, s);
      const Pos p = truth_at(c, t);
      TrackPoint q;
      q.x_m = p.n + en;
      q.y_m = p.e + ee;
      q.has_cov = true;
      const double k = (name[0] == 'p' ? 1.15 : 1.0) * (1.0 + 0.3 * std::sin(t / 900.0));
      q.cov_xx_m2 = std::pow(s * k * 1.2, 2);
      q.cov_yy_m2 = std::pow(s * k * 0.8, 2);
      q.cov_xy_m2 = 0.4 * std::sqrt(q.cov_xx_m2 * q.cov_yy_m2);
      return q;
    }));
  }
  for (double t = c.cycle_s; t <= c.duration_s + 1e-9; t += c.cycle_s) {
    const Pos b = beacon_at(c, t);
    const Pos p = truth_at(c, t);
    RangeCycle r;
    r.stamp_ns = ns(t);
    r.beacon_x_m = b.n;
    r.beacon_y_m = b.e;
    r.horizontal_range_m = std::hypot(b.n - p.n, b.e - p.e) + rng.normal(0.0, 0.5);
    r.accepted = (v.ranges.size() % 7) != 3;
    v.ranges.push_back(r);
  }
  return v;
}

inline BeaconTrack beacon(const Config& c, const std::string& name, double period_s = 10.0) {
  BeaconTrack b;
  b.name = name;
  b.track = sample(name, period_s, c.duration_s, [&](double t) {
    const Pos p = beacon_at(c, t);
    TrackPoint q;
    q.x_m = p.n;
    q.y_m = p.e;
    return q;
  });
  return b;
}

/// A circle-ish mission of one AUV with one beacon.
inline Scene circle_scene(Config c = {}) {
  Rng rng(c.seed);
  Scene s;
  s.mission_name = c.mission;
  s.vehicles.push_back(vehicle(c, rng));
  s.beacons.push_back(beacon(c, "asv1"));
  return s;
}

/// The paper's mission shape: 6 h straight north at 1 m/s, truth 1 Hz, DR 10 Hz, filters every
/// 10 s, a beacon orbiting at 500 m.
inline Config paper_config() {
  Config c;
  c.mission = "paper_like";
  c.duration_s = 21600.0;
  c.truth_period_s = 1.0;
  c.dr_period_s = 0.1;
  c.filter_period_s = 10.0;
  c.straight = true;
  c.dr_drift_mps[0] = 0.0085;
  c.dr_drift_mps[1] = 0.0025;
  c.filter_sigma_m = 1.2;
  c.beacon_radius_m = 500.0;
  return c;
}

}  // namespace sbnav::render::synth
