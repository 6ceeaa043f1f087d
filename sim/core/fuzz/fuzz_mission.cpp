// libFuzzer target of the mission loader on arbitrary bytes. Contract: parse_mission returns a
// Mission or throws MissionError whose message starts with "<source>:<line>:<column>: ". Any
// other exception, or a Mission that breaks a promise of the loader (every number finite and
// inside its declared range, the DR grid, unique names, a non-empty path and time table, ...)
// aborts, so a validation hole shows up as a crash.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <set>
#include <string>

#include "sbnav/common/units.hpp"
#include "sbnav/estimator/ekf.hpp"
#include "sbnav/estimator/particle_filter.hpp"
#include "sbnav/estimator/registry.hpp"
#include "sbnav/sim/mission_loader.hpp"

namespace {

using namespace sbnav::sim;

constexpr char kSource[] = "fuzz/mission.yaml";
constexpr std::int64_t kMaxDurationNs = 30LL * 86400 * sbnav::kNsPerS;
constexpr double kMaxCoord_m = 1e8;

void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "mission fuzz: broken promise: %s\n", what);
  std::abort();
}

bool finite(double v) { return std::isfinite(v); }
bool finite(const Eigen::Vector2d& v) { return finite(v.x()) && finite(v.y()); }
bool in(double v, double lo, double hi) { return finite(v) && v >= lo && v <= hi; }
bool open_in(double v, double lo, double hi) { return finite(v) && v > lo && v <= hi; }
bool non_negative(double v) { return finite(v) && v >= 0.0; }
bool positive(double v) { return finite(v) && v > 0.0; }
bool coord(const Eigen::Vector2d& v) {
  return in(v.x(), -kMaxCoord_m, kMaxCoord_m) && in(v.y(), -kMaxCoord_m, kMaxCoord_m);
}

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (const char c : s) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return true;
}

// "<source>:<digits>:<digits>: <something>"
bool names_source(const char* msg) {
  const std::size_t n = sizeof kSource - 1;
  if (std::strncmp(msg, kSource, n) != 0 || msg[n] != ':') return false;
  const char* p = msg + n + 1;
  for (int field = 0; field < 2; ++field) {
    const char* start = p;
    while (*p >= '0' && *p <= '9') ++p;
    if (p == start || *p != ':') return false;
    ++p;
  }
  return p[0] == ' ' && p[1] != '\0';
}

void check_auv(const AuvSpec& a) {
  const double max_rad = sbnav::deg_to_rad(360.0);
  require(valid_name(a.name), "auv name");
  require(coord(a.start_m), "auv start");
  require(in(a.start_heading_rad, -max_rad, max_rad), "auv start heading");
  require(in(a.start_depth_m, 0.0, 11000.0), "auv depth");
  require(open_in(a.start_speed_mps, 0.0, 20.0), "auv speed");
  require(open_in(a.turn_rate_rad_s, 0.0, sbnav::deg_to_rad(90.0)), "auv turn rate");
  require(open_in(a.depth_rate_mps, 0.0, 10.0), "auv depth rate");
  require(positive(a.accept_radius_m), "auv accept radius");
  require(!a.waypoints.empty(), "auv path is empty");
  require(a.waypoints.size() <= 2 * 10000, "auv path longer than 10000 legs");
  for (const Waypoint& w : a.waypoints) {
    require(finite(w.xy_m), "waypoint position");
    require(in(w.depth_m, 0.0, 11000.0), "waypoint depth");
    require(open_in(w.speed_mps, 0.0, 20.0), "waypoint speed");
  }
  const AuvSensors& s = a.sensors;
  require(in(s.speed_bias_mps, -5.0, 5.0), "speed bias");
  require(in(s.speed_sigma_mps, 0.0, 5.0), "speed sigma");
  require(in(s.heading_bias_rad, -sbnav::deg_to_rad(45.0), sbnav::deg_to_rad(45.0)),
          "heading bias");
  require(in(s.heading_sigma_rad, 0.0, sbnav::deg_to_rad(45.0)), "heading sigma");
  require(in(s.depth_sigma_m, 0.0, 100.0), "depth sigma");
  require(in(s.heading_bias_drift.sigma, 0.0, sbnav::deg_to_rad(45.0)), "heading bias drift sigma");
  require(positive(s.heading_bias_drift.tau_s), "heading bias drift tau");
  const DvlSpec& d = s.dvl;
  require(finite(d.scale_factor) && d.scale_factor > 0.5 && d.scale_factor < 1.5,
          "dvl scale factor");
  require(open_in(d.bottom_lock_range_m, 0.0, 11000.0), "dvl bottom lock range");
  if (d.switching == DvlSpec::Switching::kAltitude)
    require(positive(d.seabed_depth_m), "dvl seabed");
  if (d.switching == DvlSpec::Switching::kSchedule) {
    require(!d.schedule.empty() && d.schedule.front().t_ns == 0, "dvl schedule starts at 0");
    for (std::size_t i = 1; i < d.schedule.size(); ++i)
      require(d.schedule[i].t_ns > d.schedule[i - 1].t_ns, "dvl schedule times increase");
  } else {
    require(d.schedule.empty(), "dvl schedule without track: schedule");
  }
  require(a.guidance == Guidance::kTruth || a.guidance == Guidance::kDr, "guidance");
  require(coord(a.prior_offset_m), "prior offset");
  require(non_negative(a.prior_error_sigma_m), "prior error sigma");
  require(positive(a.prior_sigma_m), "prior sigma");
}

void check_beacon(const BeaconSpec& b, const Mission& m) {
  require(valid_name(b.name), "beacon name");
  require(in(b.depth_m, 0.0, 11000.0), "beacon depth");
  require(open_in(b.max_speed_mps, 0.0, 50.0), "beacon max speed");
  require(finite(b.start_m), "beacon start");
  if (b.adaptive) require(coord(b.start_m), "adaptive beacon start");
  require(non_negative(b.gnss_sigma_m), "beacon gnss sigma");
  for (const std::string& served : b.serves) {
    bool found = false;
    for (const AuvSpec& a : m.auvs) found = found || a.name == served;
    require(found, "beacon serves an unknown AUV");
  }
  if (b.adaptive) {
    require(b.planner.pattern == sbnav::beacon_planner::Pattern::kCircle ||
                b.planner.pattern == sbnav::beacon_planner::Pattern::kZigzag,
            "planner pattern");
    require(open_in(b.planner.radius_m, 0.0, kMaxCoord_m), "planner radius");
    require(open_in(b.planner.step_rad, 0.0, sbnav::kPi), "planner step");
    require(b.rigid.empty() && !b.orbit, "adaptive beacon with a rigid path");
    require(in(b.planner.lead_m, -kMaxCoord_m, kMaxCoord_m), "planner lead");
    return;
  }
  if (b.orbit) {
    const RigidOrbit& o = *b.orbit;
    require(b.rigid.empty(), "rigid beacon with an orbit and a time table");
    require(coord(o.center_m) && open_in(o.radius_m, 0.0, kMaxCoord_m), "orbit circle");
    require(positive(o.period_s) && in(o.phase_rad, -2 * sbnav::kPi, 2 * sbnav::kPi), "orbit");
    require(2.0 * sbnav::kPi * o.radius_m / o.period_s <= b.max_speed_mps, "orbit speed");
    const double end_s = sbnav::ns_to_s(m.duration_ns);
    require(o.last_t_s == std::floor(o.last_t_s) && o.last_t_s > end_s && o.last_t_s <= end_s + 1.0,
            "orbit samples cover the mission");
    require(b.start_m == o.sample(0.0), "orbiting beacon starts on its orbit");
    require(finite(o.sample(o.last_t_s)), "orbit position");
    return;
  }
  require(!b.rigid.empty(), "rigid beacon without a time table");
  double last_t = -1.0;
  for (const RigidPoint& p : b.rigid) {
    require(non_negative(p.t_s) && p.t_s > last_t, "rigid times must increase from >= 0");
    require(finite(p.xy_m), "rigid position");
    last_t = p.t_s;
  }
  require(b.start_m == b.rigid.front().xy_m, "rigid beacon starts on its table");
}

void check_estimator(const sbnav::estimator::EstimatorEntry& e, std::set<std::string>& names) {
  require(valid_name(e.name), "estimator name");
  require(names.insert(e.name).second, "duplicate estimator name");
  require(sbnav::estimator::find_estimator_type(e.type) != nullptr, "estimator type");
  if (const auto* k = dynamic_cast<const sbnav::estimator::SettingsOf<sbnav::estimator::EkfConfig>*>(e.settings.get()))
    require(non_negative(k->config.gate_nis), "gate nis");
  if (const auto* p = dynamic_cast<const sbnav::estimator::SettingsOf<sbnav::estimator::PfConfig>*>(e.settings.get())) {
    const auto& c = p->config;
    require(c.particles >= 1 && c.particles <= 10'000'000, "particles");
    require(c.init == sbnav::estimator::PfInit::kDisc || c.init == sbnav::estimator::PfInit::kRing, "pf init");
    require(c.estimate == sbnav::estimator::PfEstimate::kMean ||
                c.estimate == sbnav::estimator::PfEstimate::kMaxWeight,
            "pf estimate");
    require(non_negative(c.disc_radius_m) && non_negative(c.ring_width_m), "pf init sizes");
    require(open_in(c.resample_threshold, 0.0, 1.0), "resample threshold");
    require(open_in(c.max_weight_threshold, 0.0, 1.0), "max weight threshold");
    require(in(c.jitter_scale, 0.0, 100.0) && non_negative(c.jitter_max_m), "jitter");
    require(in(c.outlier_prob, 0.0, 0.999) && positive(c.outlier_span_m), "outliers");
    require(non_negative(c.sigma_floor_m), "sigma floor");
  }
  if (e.type == "ekf") require(dynamic_cast<const sbnav::estimator::SettingsOf<sbnav::estimator::EkfConfig>*>(e.settings.get()), "ekf settings");
  if (e.type == "pf") require(dynamic_cast<const sbnav::estimator::SettingsOf<sbnav::estimator::PfConfig>*>(e.settings.get()), "pf settings");
  if (e.dr_model) {
    const auto& d = *e.dr_model;
    require(non_negative(d.speed_sigma_mps) && non_negative(d.speed_bias_sigma_mps) &&
                in(d.heading_sigma_rad, 0.0, sbnav::deg_to_rad(45.0)) &&
                in(d.heading_bias_sigma_rad, 0.0, sbnav::deg_to_rad(45.0)) &&
                non_negative(d.random_walk_m2ps),
            "dr model");
  }
  if (e.range_model) {
    const auto& r = *e.range_model;
    require(non_negative(r.abs_sigma_m) && in(r.fraction, 0.0, 0.1), "range model");
    require(r.abs_sigma_m > 0.0 || r.fraction > 0.0, "range model > 0");
  }
}

void check(const Mission& m) {
  require(m.source == kSource, "source");
  require(valid_name(m.name), "mission name");
  require(m.seed <= static_cast<std::uint64_t>(INT64_MAX), "seed");
  require(m.duration_ns > 0 && m.duration_ns <= kMaxDurationNs, "duration");
  require(m.dr_period_ns >= 1'000'000 && m.dr_period_ns <= 10 * sbnav::kNsPerS, "dr period");
  require(m.duration_ns % m.dr_period_ns == 0, "duration on the DR grid");
  require(m.world_mode == WorldMode::kShared || m.world_mode == WorldMode::kPerEstimator, "world");
  require(!m.estimators.empty(), "no estimator");
  if (m.world_mode == WorldMode::kShared) {
    bool found = false;
    for (const auto& e : m.estimators) found = found || e.name == m.guide;
    require(found, "the guide is an estimator");
  }

  const AcousticSpec& ac = m.acoustic;
  require(ac.cycle_ns > 0 && ac.cycle_ns <= 3600 * sbnav::kNsPerS, "cycle");
  require(ac.cycle_ns % m.dr_period_ns == 0, "cycle on the DR grid");
  require(ac.slot_ns >= 0 && ac.slot_ns <= 3600 * sbnav::kNsPerS, "slot");
  require(ac.slot_ns % m.dr_period_ns == 0, "slot on the DR grid");
  require(in(ac.sound_speed_true_mps, 1300.0, 1800.0), "true sound speed");
  require(in(ac.sound_speed_assumed_mps, 1300.0, 1800.0), "assumed sound speed");
  require(non_negative(ac.noise.abs_sigma_m), "range sigma");
  require(in(ac.noise.fraction, 0.0, 0.1), "range sigma fraction");
  require(in(ac.lost_fraction, 0.0, 1.0) && in(ac.false_fraction, 0.0, 1.0) &&
              in(ac.multipath_fraction, 0.0, 1.0),
          "fractions");
  require(ac.lost_fraction + ac.false_fraction + ac.multipath_fraction <= 1.0, "fraction sum");
  require(non_negative(ac.multipath_min_m) && non_negative(ac.multipath_max_m) &&
              ac.multipath_min_m <= ac.multipath_max_m,
          "multipath extra");
  require(positive(ac.max_range_m), "max range");
  for (const auto& [t0, t1] : ac.blackouts_ns)
    require(t0 >= 0 && t1 > t0 && t1 <= kMaxDurationNs, "blackout interval");

  if (ac.sound_speed_profile) {
    const auto& pts = ac.sound_speed_profile->points();
    require(!pts.empty(), "empty sound speed profile");
    for (std::size_t i = 0; i < pts.size(); ++i) {
      require(in(pts[i].depth_m, 0.0, 11000.0) && in(pts[i].c_mps, 1300.0, 1800.0),
              "profile point");
      if (i > 0) require(pts[i].depth_m > pts[i - 1].depth_m, "profile depths increase");
    }
  }
  require(m.seabed_depth_m == 0.0 || open_in(m.seabed_depth_m, 0.0, 11000.0), "seabed depth");
  if (m.current.enabled) {
    require(finite(m.current.mean_mps) && in(m.current.drift.sigma, 0.0, 10.0) &&
                positive(m.current.drift.tau_s),
            "current");
    const double fastest = m.current.mean_mps.norm() + 3.0 * m.current.drift.sigma;
    for (const AuvSpec& a : m.auvs) {
      require(fastest < a.start_speed_mps, "current slower than the AUV");
      for (const Waypoint& w : a.waypoints)
        require(fastest < w.speed_mps, "current slower than the AUV");
    }
  }

  require(!m.auvs.empty(), "no AUV");
  std::set<std::string> names;
  for (const AuvSpec& a : m.auvs) {
    check_auv(a);
    require(names.insert(a.name).second, "duplicate name");
  }
  for (const BeaconSpec& b : m.beacons) {
    check_beacon(b, m);
    require(names.insert(b.name).second, "duplicate name");
  }

  std::set<std::string> estimator_names;
  for (const auto& e : m.estimators) check_estimator(e, estimator_names);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    check(parse_mission(text, kSource));
  } catch (const MissionError& e) {
    if (!names_source(e.what())) {
      std::fprintf(stderr, "mission fuzz: MissionError without '%s:line:column: ': %s\n", kSource,
                   e.what());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mission fuzz: not a MissionError: %s\n", e.what());
    std::abort();
  }
  return 0;
}
