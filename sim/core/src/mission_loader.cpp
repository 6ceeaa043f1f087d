#include "sbnav/sim/mission_loader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "sbnav/common/units.hpp"
#include "sbnav/common/yaml_schema.hpp"
#include "sbnav/estimator/registry.hpp"
#include "sbnav/estimator/sound_speed_correction.hpp"
#include "mission_tree.hpp"

namespace sbnav::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using yaml::kFraction;
using yaml::kNonNegative;
using yaml::kPositive;
using yaml::Limits;
using yaml::Section;
using yaml::valid_name;

// Coordinates and lengths in the local frame: at most 1e8 m (2.5 times round the Earth), so
// every position computed from them (paths of up to 10000 legs, orbits) stays finite.
constexpr double kMaxCoord_m = 1e8;
constexpr Limits kCoord{-kMaxCoord_m, kMaxCoord_m, false};
constexpr Limits kLength{0.0, kMaxCoord_m, true};
constexpr double kMaxDuration_s = 30.0 * 86400.0;
// Every time converted to nanoseconds has a declared upper bound, far inside int64.
constexpr Limits kTime{0.0, kMaxDuration_s, false};

std::int64_t seconds_to_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

Eigen::Vector2d read_xy(Section& parent, const std::string& key, Eigen::Vector2d def) {
  Section s = parent.section(key);
  Eigen::Vector2d v(s.number("x_m", def.x(), kCoord), s.number("y_m", def.y(), kCoord));
  s.done();
  return v;
}

void read_path(Section& auv_sec, AuvSpec& a, double depth, double speed) {
  Section p = auv_sec.section("path");
  int kinds = p.has("straight") + p.has("waypoints") + p.has("lawnmower");
  if (kinds != 1) p.fail(p.node(), "give exactly one of straight, waypoints, lawnmower");
  if (p.has("straight")) {
    Section s = p.section("straight");
    const double h = deg_to_rad(s.number("heading_deg", rad_to_deg(a.start_heading_rad), {-360, 360}));
    const double len = s.number("length_m", 1e7, kLength);
    s.done();
    a.waypoints.push_back({a.start_m + len * Eigen::Vector2d(std::cos(h), std::sin(h)), depth, speed});
  } else if (p.has("waypoints")) {
    for (auto& w : p.sections("waypoints", true)) {
      Waypoint wp;
      wp.xy_m = {w.required("x_m", kCoord), w.required("y_m", kCoord)};
      wp.depth_m = w.number("depth_m", depth, {0.0, 11000.0});
      wp.speed_mps = w.number("speed_mps", speed, {0.0, 20.0, true});
      w.done();
      a.waypoints.push_back(wp);
    }
    if (a.waypoints.empty()) p.fail_key("waypoints", "needs at least one waypoint");
  } else {
    Section l = p.section("lawnmower");
    const double h = deg_to_rad(l.number("heading_deg", rad_to_deg(a.start_heading_rad), {-360, 360}));
    const double leg = l.required("leg_length_m", kLength);
    const double spacing = l.required("spacing_m", kLength);
    const auto legs = l.integer("legs", 4, 1, 10000);
    const std::string side = l.choice("side", "right", {"right", "left"});
    l.done();
    const Eigen::Vector2d along(std::cos(h), std::sin(h));
    // Right of the heading in NED is heading + 90 deg: (-sin h, cos h).
    const Eigen::Vector2d across =
        (side == "right" ? 1.0 : -1.0) * Eigen::Vector2d(-along.y(), along.x());
    Eigen::Vector2d pos = a.start_m;
    for (std::int64_t i = 0; i < legs; ++i) {
      pos += (i % 2 == 0 ? 1.0 : -1.0) * leg * along;
      a.waypoints.push_back({pos, depth, speed});
      if (i + 1 < legs) {
        pos += spacing * across;
        a.waypoints.push_back({pos, depth, speed});
      }
    }
  }
  p.done();
}

GaussMarkovSpec read_gauss_markov(Section& g, const std::string& sigma_key, double sigma_scale,
                                  Limits sigma_limits) {
  GaussMarkovSpec spec;
  spec.sigma = sigma_scale * g.required(sigma_key, sigma_limits);
  spec.tau_s = g.required("tau_s", {0.0, 1e9, true});
  g.done();
  return spec;
}

DvlTrack read_track(Section& s, const std::string& key) {
  return s.choice(key, "bottom", {"bottom", "water"}) == "bottom" ? DvlTrack::kBottom
                                                                  : DvlTrack::kWater;
}

DvlSpec read_dvl(Section& d, double seabed_depth_m) {
  DvlSpec v;
  const double scale = d.number("scale_factor", 1.0, kPositive);
  if (!(scale > 0.5 && scale < 1.5))
    d.fail_key("scale_factor", "must be in (0.5, 1.5), got " + d.node()["scale_factor"].Scalar());
  v.scale_factor = scale;
  const std::string track =
      d.choice("track", "bottom", {"bottom", "water", "altitude", "schedule"});
  v.bottom_lock_range_m = d.number("bottom_lock_range_m", 200.0, {0.0, 11000.0, true});
  v.seabed_depth_m = seabed_depth_m;
  if (track == "bottom" || track == "water") {
    v.switching = DvlSpec::Switching::kFixed;
    v.track = track == "bottom" ? DvlTrack::kBottom : DvlTrack::kWater;
  } else if (track == "altitude") {
    v.switching = DvlSpec::Switching::kAltitude;
    if (!(seabed_depth_m > 0.0))
      d.fail_key("track", "'altitude' needs the mission's seabed_depth_m");
  } else {
    v.switching = DvlSpec::Switching::kSchedule;
  }
  std::int64_t last_ns = -1;
  for (auto& c : d.sections("schedule", track == "schedule")) {
    DvlTrackChange change;
    change.t_ns = seconds_to_ns(c.required("t_s", kTime));
    if (last_ns < 0 && change.t_ns != 0) c.fail_key("t_s", "the first entry must be at t_s 0");
    if (last_ns >= 0 && change.t_ns <= last_ns) c.fail_key("t_s", "times must increase");
    last_ns = change.t_ns;
    if (!c.has("track")) c.fail_key("track", "required key is missing");
    change.track = read_track(c, "track");
    c.done();
    v.schedule.push_back(change);
  }
  if (track == "schedule" && v.schedule.empty()) d.fail_key("schedule", "needs at least one entry");
  if (track != "schedule" && !v.schedule.empty())
    d.fail_key("schedule", "only with track: schedule");
  d.done();
  return v;
}

AuvSpec read_auv(Section& s, const Mission& m) {
  AuvSpec a;
  a.name = s.string("name", "", true);
  if (!valid_name(a.name)) s.fail_key("name", "must be 1-64 letters, digits or '_'");
  {
    Section st = s.section("start");
    a.start_m = {st.number("x_m", 0.0, kCoord), st.number("y_m", 0.0, kCoord)};
    a.start_heading_rad = deg_to_rad(st.number("heading_deg", 0.0, {-360, 360}));
    st.done();
  }
  a.start_depth_m = s.required("depth_m", {0.0, 11000.0});
  a.start_speed_mps = s.required("speed_mps", {0.0, 20.0, true});
  a.turn_rate_rad_s = deg_to_rad(s.number("turn_rate_deg_s", 3.0, {0.0, 90.0, true}));
  a.depth_rate_mps = s.number("depth_rate_mps", 0.5, {0.0, 10.0, true});
  a.accept_radius_m = s.number("accept_radius_m", 5.0, kPositive);
  read_path(s, a, a.start_depth_m, a.start_speed_mps);
  {
    Section se = s.section("sensors");
    a.sensors.speed_bias_mps = se.number("speed_bias_mps", 0.0, {-5.0, 5.0});
    a.sensors.speed_sigma_mps = se.number("speed_sigma_mps", 0.0, {0.0, 5.0});
    a.sensors.heading_bias_rad = deg_to_rad(se.number("heading_bias_deg", 0.0, {-45.0, 45.0}));
    a.sensors.heading_sigma_rad = deg_to_rad(se.number("heading_sigma_deg", 0.0, {0.0, 45.0}));
    a.sensors.depth_sigma_m = se.number("depth_sigma_m", 0.0, {0.0, 100.0});
    if (se.has("heading_bias_drift")) {
      Section g = se.section("heading_bias_drift");
      a.sensors.heading_bias_drift =
          read_gauss_markov(g, "sigma_deg", deg_to_rad(1.0), {0.0, 45.0});
    } else {
      se.take("heading_bias_drift");
    }
    {
      Section d = se.section("dvl");
      a.sensors.dvl = read_dvl(d, m.seabed_depth_m);
    }
    se.done();
  }
  const std::string guidance =
      s.choice("guidance", m.current.enabled ? "dr" : "truth", {"truth", "dr"});
  a.guidance = guidance == "dr" ? Guidance::kDr : Guidance::kTruth;
  {
    Section pr = s.section("prior");
    a.prior_offset_m = read_xy(pr, "offset", Eigen::Vector2d::Zero());
    a.prior_error_sigma_m = pr.number("error_sigma_m", 0.0, kNonNegative);
    a.prior_sigma_m = pr.number("sigma_m", 5.0, kPositive);
    pr.done();
  }
  s.done();
  return a;
}

BeaconSpec read_beacon(Section& s, std::int64_t duration_ns) {
  BeaconSpec b;
  b.name = s.string("name", "", true);
  if (!valid_name(b.name)) s.fail_key("name", "must be 1-64 letters, digits or '_'");
  b.depth_m = s.number("depth_m", 1.0, {0.0, 11000.0});
  b.max_speed_mps = s.number("max_speed_mps", 4.0, {0.0, 50.0, true});
  b.start_m = read_xy(s, "start", Eigen::Vector2d::Zero());
  b.gnss_sigma_m = s.number("gnss_sigma_m", 0.0, kNonNegative);
  if (s.has("serves")) {
    const YAML::Node n = s.take("serves");
    if (!n.IsSequence()) s.fail_key("serves", "must be a list of AUV names");
    for (const auto& e : n) b.serves.push_back(e.as<std::string>());
  } else {
    s.take("serves");
  }
  const bool adaptive = s.has("adaptive"), rigid = s.has("rigid");
  if (adaptive == rigid) s.fail(s.node(), "give exactly one of adaptive, rigid");
  b.adaptive = adaptive;
  if (adaptive) {
    Section a = s.section("adaptive");
    const std::string pat = a.choice("pattern", "circle", {"circle", "zigzag"});
    b.planner.pattern = pat == "circle" ? beacon_planner::Pattern::kCircle : beacon_planner::Pattern::kZigzag;
    b.planner.radius_m = a.number("radius_m", 500.0, kLength);
    b.planner.step_rad = deg_to_rad(a.number("step_deg", 20.0, {0.0, 180.0, true}));
    b.planner.lead_m = a.number("lead_m", 0.0, kCoord);
    a.done();
  } else {
    Section r = s.section("rigid");
    if (r.has("points") == r.has("orbit")) r.fail(r.node(), "give exactly one of points, orbit");
    if (r.has("points")) {
      double last_t = -kInf;
      for (auto& p : r.sections("points", true)) {
        RigidPoint rp;
        rp.t_s = p.required("t_s", kNonNegative);
        if (!(rp.t_s > last_t)) p.fail_key("t_s", "times must increase");
        last_t = rp.t_s;
        rp.xy_m = {p.required("x_m", kCoord), p.required("y_m", kCoord)};
        p.done();
        b.rigid.push_back(rp);
      }
      if (b.rigid.empty()) r.fail_key("points", "needs at least one point");
    } else {
      Section o = r.section("orbit");
      const Eigen::Vector2d c(o.number("x_m", 0.0, kCoord), o.number("y_m", 0.0, kCoord));
      const double radius = o.required("radius_m", kLength);
      const double period = o.required("period_s", kPositive);
      const double phase = deg_to_rad(o.number("phase_deg", 0.0, {-360, 360}));
      o.done();
      if (2.0 * kPi * radius / period > b.max_speed_mps)
        o.fail(o.node(), "orbit is faster than the beacon's max_speed_mps");
      // Samples 1 s apart up to the first after the end: computed by BeaconMotion, not
      // stored (a table of 30 days was 62 MB, built in seconds, for a line of YAML).
      b.orbit = RigidOrbit{c, radius, period, phase, std::floor(ns_to_s(duration_ns) + 1.0)};
    }
    r.done();
    b.start_m = b.orbit ? b.orbit->sample(0.0) : b.rigid.front().xy_m;
  }
  s.done();
  return b;
}

Mission read(const YAML::Node& root, const std::string& source) {
  Section top(root, "", &source, "mission");
  Mission m;
  m.source = source;
  m.name = top.string("mission", "", true);
  if (!valid_name(m.name)) top.fail_key("mission", "must be 1-64 letters, digits or '_'");
  m.seed = static_cast<std::uint64_t>(top.integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
  m.duration_ns = seconds_to_ns(top.required("duration_s", {0.0, kMaxDuration_s, true}));
  m.dr_period_ns = seconds_to_ns(top.number("dr_period_s", 0.1, {0.001, 10.0}));
  if (m.duration_ns % m.dr_period_ns != 0)
    top.fail_key("duration_s", "must be a whole number of dr_period_s");
  m.world_mode = top.choice("world", "per_estimator", {"per_estimator", "shared"}) == "shared"
                     ? WorldMode::kShared
                     : WorldMode::kPerEstimator;
  const bool guide_given = top.has("guide");
  m.guide = top.string("guide", "ekf");
  {
    Section a = top.section("acoustic");
    auto& ac = m.acoustic;
    ac.cycle_ns = seconds_to_ns(a.required("cycle_s", {0.0, 3600.0, true}));
    if (ac.cycle_ns % m.dr_period_ns != 0) a.fail_key("cycle_s", "must be a whole number of dr_period_s");
    ac.slot_ns = seconds_to_ns(a.number("slot_s", 0.0, {0.0, 3600.0}));
    if (ac.slot_ns % m.dr_period_ns != 0) a.fail_key("slot_s", "must be a whole number of dr_period_s");
    ac.sound_speed_true_mps = a.number("sound_speed_true_mps", 1500.0, {1300.0, 1800.0});
    if (a.has("sound_speed_profile")) {
      if (a.has("sound_speed_true_mps"))
        a.fail_key("sound_speed_profile",
                   "give sound_speed_true_mps or sound_speed_profile, not both");
      ac.sound_speed_profile = estimator::read_profile(a, "sound_speed_profile");
    } else {
      a.take("sound_speed_profile");
    }
    ac.sound_speed_assumed_mps = a.number("sound_speed_assumed_mps", 1500.0, {1300.0, 1800.0});
    ac.noise.abs_sigma_m = a.number("range_sigma_m", 0.0, kNonNegative);
    ac.noise.fraction = a.number("range_sigma_fraction", 0.001, {0.0, 0.1});
    ac.lost_fraction = a.number("lost_fraction", 0.0, kFraction);
    ac.false_fraction = a.number("false_fraction", 0.0, kFraction);
    ac.multipath_fraction = a.number("multipath_fraction", 0.0, kFraction);
    if (ac.lost_fraction + ac.false_fraction + ac.multipath_fraction > 1.0)
      a.fail(a.node(), "lost_fraction + false_fraction + multipath_fraction must be <= 1");
    if (a.has("multipath_extra_m")) {
      const YAML::Node n = a.take("multipath_extra_m");
      if (!n.IsSequence() || n.size() != 2) a.fail_key("multipath_extra_m", "must be [min, max]");
      ac.multipath_min_m = a.check_number(n[0], a.join("multipath_extra_m[0]"), kNonNegative);
      ac.multipath_max_m = a.check_number(n[1], a.join("multipath_extra_m[1]"), kNonNegative);
      if (ac.multipath_max_m < ac.multipath_min_m) a.fail_key("multipath_extra_m", "max < min");
    } else {
      a.take("multipath_extra_m");
    }
    ac.max_range_m = a.number("max_range_m", 5000.0, kPositive);
    for (auto& b : a.sections("blackouts", false)) {
      const std::int64_t t0_ns = seconds_to_ns(b.required("start_s", kTime));
      const std::int64_t t1_ns = seconds_to_ns(b.required("end_s", kTime));
      if (t1_ns <= t0_ns) b.fail_key("end_s", "must be after start_s");
      b.done();
      ac.blackouts_ns.emplace_back(t0_ns, t1_ns);
    }
    a.done();
  }
  m.seabed_depth_m = top.number("seabed_depth_m", 0.0, {0.0, 11000.0, true});
  if (top.has("datum")) {
    Section d = top.section("datum");
    m.datum.lat_deg = d.number("lat_deg", m.datum.lat_deg, {-90.0, 90.0});
    m.datum.lon_deg = d.number("lon_deg", m.datum.lon_deg, {-180.0, 180.0});
    m.datum.alt_m = d.number("alt_m", m.datum.alt_m, {-1000.0, 10000.0});
    d.done();
  } else {
    top.take("datum");
  }
  if (top.has("current")) {
    Section c = top.section("current");
    m.current.enabled = true;
    m.current.mean_mps = {c.number("north_mps", 0.0, {-10.0, 10.0}),
                          c.number("east_mps", 0.0, {-10.0, 10.0})};
    if (c.has("drift")) {
      Section g = c.section("drift");
      m.current.drift = read_gauss_markov(g, "sigma_mps", 1.0, {0.0, 10.0});
    } else {
      c.take("drift");
    }
    c.done();
  } else {
    top.take("current");
  }
  std::set<std::string> names;
  for (auto& s : top.sections("auvs", true)) {
    m.auvs.push_back(read_auv(s, m));
    if (!names.insert(m.auvs.back().name).second) s.fail_key("name", "duplicate vehicle name");
  }
  if (m.auvs.empty()) top.fail_key("auvs", "needs at least one AUV");
  if (m.current.enabled) {
    // An AUV must be able to make way against the current at its slowest speed, also when the
    // current is 3 sigma above its mean.
    const double fastest = m.current.mean_mps.norm() + 3.0 * m.current.drift.sigma;
    for (const auto& a : m.auvs) {
      double slowest = a.start_speed_mps;
      for (const auto& w : a.waypoints) slowest = std::min(slowest, w.speed_mps);
      if (!(fastest < slowest)) {
        std::ostringstream os;
        os << "a current of " << fastest << " m/s (mean + 3 sigma) is not slower than " << a.name
           << "'s speed of " << slowest << " m/s";
        Section c = top.section("current");
        c.fail(c.node(), os.str());
      }
    }
  }
  for (auto& s : top.sections("beacons", false)) {
    m.beacons.push_back(read_beacon(s, m.duration_ns));
    if (!names.insert(m.beacons.back().name).second) s.fail_key("name", "duplicate vehicle name");
    for (const auto& served : m.beacons.back().serves) {
      bool found = false;
      for (const auto& a : m.auvs) found = found || a.name == served;
      if (!found) s.fail_key("serves", "no AUV named '" + served + "'");
    }
  }
  m.estimators = estimator::read_estimators(top, "estimators");
  if (top.has("estimators")) m.estimators_yaml = YAML::Dump(root["estimators"]);
  auto named = [&](const std::string& n) {
    for (const auto& e : m.estimators)
      if (e.name == n) return true;
    return false;
  };
  if (guide_given && !named(m.guide)) top.fail_key("guide", "no estimator named '" + m.guide + "'");
  if (m.world_mode == WorldMode::kShared) {
    // Without a guide: the EKF as before, else the first estimator that uses ranges.
    if (!guide_given && !named(m.guide)) {
      m.guide = m.estimators.front().name;
      for (const auto& e : m.estimators) {
        const auto* t = estimator::find_estimator_type(e.type);
        if (t && t->uses_ranges) {
          m.guide = e.name;
          break;
        }
      }
    }
  }
  top.done();
  return m;
}

}  // namespace

Mission detail::read_mission_tree(const YAML::Node& root, const std::string& source) {
  return read(root, source);
}

Mission parse_mission(const std::string& yaml_text, const std::string& source) {
  return yaml::read_document<MissionError>(yaml_text, source,
                                           [&](const YAML::Node& root) { return read(root, source); });
}

Mission load_mission(const std::string& path) {
  return parse_mission(yaml::read_file_or<MissionError>(path, "mission file"), path);
}

}  // namespace sbnav::sim
