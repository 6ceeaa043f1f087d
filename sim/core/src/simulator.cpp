#include "sbnav/sim/simulator.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <numeric>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "sbnav/common/rng.hpp"
#include "sbnav/common/units.hpp"
#include "sbnav/estimator/registry.hpp"
#include "sbnav/sim/world.hpp"

namespace sbnav::sim {
estimator::VehicleEstimators vehicle_estimators(const Mission& m, const AuvSpec& a, std::uint64_t seed,
                                          const std::set<std::string>& run) {
  estimator::VehicleEstimators v;
  v.vehicle = a.name;
  v.seed = seed;
  v.output_period_ns = output_period_ns(m);
  // What an estimator without a DR model of its own assumes: the AUV's own sensor errors.
  v.dr_model.speed_sigma_mps = a.sensors.speed_sigma_mps;
  v.dr_model.speed_bias_sigma_mps = std::fabs(a.sensors.speed_bias_mps);
  v.dr_model.heading_sigma_rad = a.sensors.heading_sigma_rad;
  v.dr_model.heading_bias_sigma_rad = std::fabs(a.sensors.heading_bias_rad);
  v.dr_model.random_walk_m2ps = 0.0;
  v.range_model = m.acoustic.noise;
  // The prior: the dive point from GNSS, with its error and any deliberate offset.
  Rng prior_rng(stream_seed(seed, "auv/" + a.name + "/prior"));
  const double ex = prior_rng.normal(), ey = prior_rng.normal();
  v.prior.x_m = a.start_m + a.prior_offset_m + a.prior_error_sigma_m * Eigen::Vector2d(ex, ey);
  v.prior.sigma_m = a.prior_sigma_m;
  v.run = run;
  v.estimators = m.estimators;
  return v;
}

estimator::BankConfig bank_config(const Mission& m, const AuvSpec& a, std::uint64_t seed,
                            const std::set<std::string>& enabled) {
  return vehicle_estimators(m, a, seed, enabled).bank();
}

namespace {
/// Degrees that convert back to exactly `rad` (deg_to_rad(rad_to_deg(x)) may be 1 ulp off).
double exact_degrees(double rad) {
  const double d = rad_to_deg(rad);
  double up = d, down = d;
  for (int i = 0; i < 16; ++i) {
    if (deg_to_rad(up) == rad) return up;
    if (deg_to_rad(down) == rad) return down;
    up = std::nextafter(up, INFINITY);
    down = std::nextafter(down, -INFINITY);
  }
  return d;
}
}  // namespace

namespace {
/// The entries' sound speed profile files as lists (max_digits10: the same bits): a vehicle's
/// estimators file is read from another folder than the mission's.
YAML::Node inline_profiles(const Mission& m, YAML::Node list) {
  if (!list.IsSequence()) return list;
  for (std::size_t i = 0; i < list.size() && i < m.estimators.size(); ++i) {
    const auto& ss = m.estimators[i].sound_speed;
    YAML::Node r = list[i]["range_model"];
    if (!ss || !ss->profile || !r.IsMap() || !r["sound_speed_profile"].IsScalar()) continue;
    YAML::Node points(YAML::NodeType::Sequence);
    for (const auto& p : ss->profile->points()) {
      YAML::Node q(YAML::NodeType::Map);
      q.SetStyle(YAML::EmitterStyle::Flow);
      q["depth_m"] = p.depth_m;
      q["c_mps"] = p.c_mps;
      points.push_back(q);
    }
    r["sound_speed_profile"] = points;
  }
  return list;
}
}  // namespace

std::string vehicle_estimators_yaml(const Mission& m, const estimator::VehicleEstimators& v) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);  // every double reads back bit for bit
  out << YAML::BeginMap;
  out << YAML::Key << "vehicle" << YAML::Value << v.vehicle;
  out << YAML::Key << "seed" << YAML::Value << v.seed;
  out << YAML::Key << "output_period_s" << YAML::Value << ns_to_s(v.output_period_ns);
  out << YAML::Key << "prior" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x_m"
      << YAML::Value << v.prior.x_m.x() << YAML::Key << "y_m" << YAML::Value << v.prior.x_m.y()
      << YAML::Key << "sigma_m" << YAML::Value << v.prior.sigma_m << YAML::EndMap;
  const auto& d = v.dr_model;
  out << YAML::Key << "dr_model" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
      << "speed_sigma_mps" << YAML::Value << d.speed_sigma_mps << YAML::Key << "speed_bias_sigma_mps"
      << YAML::Value << d.speed_bias_sigma_mps << YAML::Key << "heading_sigma_deg" << YAML::Value
      << exact_degrees(d.heading_sigma_rad) << YAML::Key << "heading_bias_sigma_deg" << YAML::Value
      << exact_degrees(d.heading_bias_sigma_rad) << YAML::Key << "random_walk_m2ps" << YAML::Value
      << d.random_walk_m2ps << YAML::EndMap;
  out << YAML::Key << "range_model" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
      << "sigma_m" << YAML::Value << v.range_model.abs_sigma_m << YAML::Key << "fraction"
      << YAML::Value << v.range_model.fraction << YAML::EndMap;
  out << YAML::Key << "run" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const auto& e : m.estimators)  // in the mission's order
    if (v.run.count(e.name)) out << e.name;
  out << YAML::EndSeq;
  if (!m.estimators_yaml.empty())
    out << YAML::Key << "estimators" << YAML::Value << inline_profiles(m, YAML::Load(m.estimators_yaml));
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

BankLink::BankLink(const Mission& m, std::uint64_t seed, const std::set<std::string>& enabled) {
  for (const auto& a : m.auvs) banks_.emplace_back(bank_config(m, a, seed, enabled));
}

void BankLink::dr_sample(std::size_t auv, const estimator::DrSample& s) { banks_[auv].add_dr(s); }

void BankLink::ping(std::size_t auv, int, std::int64_t, std::int64_t,
                    const std::optional<estimator::RangeObs>& obs) {
  if (obs) banks_[auv].add_range(*obs);
}

std::optional<estimator::Estimate> BankLink::estimate(std::size_t auv, const std::string& estimator,
                                                std::int64_t t_ns) {
  return banks_[auv].estimate_at(estimator, t_ns);
}

estimator::BankCounters BankLink::counters(std::size_t auv) const { return banks_[auv].counters(); }

std::vector<WorldPlan> plan_worlds(const Mission& m) {
  std::vector<WorldPlan> out;
  std::set<std::string> all;
  for (const auto& e : m.estimators) all.insert(e.name);
  if (m.world_mode == WorldMode::kShared) {
    out.push_back({"shared", all, all, m.guide});
    return out;
  }
  // One world per estimator that uses ranges; those that do not (plain DR) are the same in
  // every world: they run in each and are reported from the first.
  std::vector<std::string> filters, others;
  for (const auto& e : m.estimators) {
    const auto* t = estimator::find_estimator_type(e.type);
    (t && !t->uses_ranges ? others : filters).push_back(e.name);
  }
  if (filters.empty()) {
    out.push_back({others.front(), all, all, others.front()});
    return out;
  }
  for (std::size_t i = 0; i < filters.size(); ++i) {
    WorldPlan p{filters[i], {filters[i]}, {filters[i]}, filters[i]};
    for (const auto& o : others) {
      p.enabled.insert(o);
      if (i == 0) p.recorded.insert(o);
    }
    out.push_back(p);
  }
  return out;
}

double ExtraTruth::value(const std::string& name, const std::optional<estimator::SoundSpeedConfig>& ss) const {
  using estimator::AugState;
  using estimator::aug_state_name;
  if (name == aug_state_name(AugState::kSpeedBias)) return speed_bias_mps;
  if (name == aug_state_name(AugState::kSpeedScale)) return speed_scale;
  if (name == aug_state_name(AugState::kHeadingBias)) return heading_bias_rad;
  if (name == aug_state_name(AugState::kCurrentN)) return current_n_mps;
  if (name == aug_state_name(AugState::kCurrentE)) return current_e_mps;
  if (name == aug_state_name(AugState::kRangeScale)) return range_scale_for(ss);
  return std::nan("");
}

double ExtraTruth::range_scale_for(const std::optional<estimator::SoundSpeedConfig>& ss) const {
  if (!ss || !ss->profile) return range_scale;
  // The estimator multiplies each measured range by c_eff(profile) / its assumed speed, so what
  // is left for its range-scale state is the true effective speed over the profile's.
  return range_scale * ss->assumed_mps / ss->profile->effective_mps(ping_beacon_depth_m, ping_auv_depth_m);
}

namespace {
/// k of a ping from a beacon at `beacon_depth_m` to an AUV at `auv_depth_m`: the effective
/// sound speed the acoustic channel converts with (AcousticChannel::ping) over the assumed one.
double true_range_scale(const AcousticSpec& a, double beacon_depth_m, double auv_depth_m) {
  const double c = a.sound_speed_profile ? a.sound_speed_profile->effective_mps(beacon_depth_m, auv_depth_m)
                                         : a.sound_speed_true_mps;
  return c / a.sound_speed_assumed_mps;
}
}  // namespace

struct World::Auv {
  AuvMotion motion;
  DrSensorModel sensors;
  estimator::DrSample last{};
  std::vector<std::size_t> series;
  bool steer_by_dr = false;
  NavBelief belief;  // its own DR, integrated like eq. (1), from the dive point
  Eigen::Vector2d dr_velocity_mps = Eigen::Vector2d::Zero();
  double range_scale = 1.0;  // true k of its last ping (before the first: its first beacon's)
  double ping_beacon_depth_m = 0.0, ping_auv_depth_m = 0.0;  // that ping's path

  void believe(double dt_s) {
    const Eigen::Vector2d v =
        last.speed_mps * Eigen::Vector2d(std::cos(last.heading_rad), std::sin(last.heading_rad));
    belief.xy_m += 0.5 * dt_s * (dr_velocity_mps + v);
    belief.course_rad = sensors.last_course_rad();
    dr_velocity_mps = v;
  }
};

struct World::Beacon {
  BeaconMotion motion;
  beacon_planner::BeaconPlanner planner;
  Rng gnss;      // the position sent with each ping
  Rng gnss_fix;  // the 1 Hz fixes of the ASV's receiver (a stream of its own)
  std::vector<std::size_t> served;
};

World::World(const Mission& m, std::uint64_t seed, WorldPlan plan,
             std::unique_ptr<NavigationLink> link, const BoundModelFn& models)
    : m_(m), plan_(std::move(plan)), link_(std::move(link)), current_(m.current, seed) {
  for (const auto& a : m.auvs) {
    auvs_.push_back({AuvMotion(a), DrSensorModel(a.sensors, seed, a.name), {}, {},
                     a.guidance == Guidance::kDr, NavBelief{a.start_m, a.start_heading_rad}, {}});
  }
  for (std::size_t b = 0; b < m.beacons.size(); ++b) {
    const auto& spec = m.beacons[b];
    beacons_.push_back({BeaconMotion(spec), beacon_planner::BeaconPlanner(spec.planner),
                        Rng(stream_seed(seed, "beacon/" + spec.name + "/gnss")),
                        Rng(stream_seed(seed, "beacon/" + spec.name + "/gnss_fix")), {}});
    for (std::size_t a = 0; a < m.auvs.size(); ++a) {
      const bool serves = spec.serves.empty() ||
                          std::find(spec.serves.begin(), spec.serves.end(), m.auvs[a].name) !=
                              spec.serves.end();
      if (!serves) continue;
      beacons_.back().served.push_back(a);
      channels_.emplace_back(m.acoustic, seed, spec.name + "/" + m.auvs[a].name);
      pings_.push_back({b, a, 0});
    }
  }
  const std::int64_t slot =
      m.acoustic.slot_ns > 0
          ? m.acoustic.slot_ns
          : (pings_.empty() ? 0 : m.acoustic.cycle_ns / static_cast<std::int64_t>(pings_.size()));
  for (std::size_t i = 0; i < pings_.size(); ++i) {
    const std::int64_t off = static_cast<std::int64_t>(i) * slot;
    pings_[i].offset_ns = off - off % m.dr_period_ns;  // keep slots on the DR grid
  }
  // Series in a fixed order: per AUV, the estimators in the mission's order.
  for (std::size_t i = 0; i < auvs_.size(); ++i) {
    for (const auto& est : m.estimators) {
      const std::string& e = est.name;
      if (plan_.recorded.count(e) && plan_.enabled.count(e)) {
        series_.push_back({m.auvs[i].name, e, plan_.name, {}, {}, {}});
        series_sound_speed_.push_back(est.sound_speed);
        auvs_[i].series.push_back(series_.size() - 1);
      }
    }
  }
  acoustic_.resize(auvs_.size());
  for (std::size_t i = 0; i < auvs_.size(); ++i) {
    for (const Ping& p : pings_) {
      if (p.auv != i) continue;
      auvs_[i].range_scale = true_range_scale(m.acoustic, m.beacons[p.beacon].depth_m, m.auvs[i].start_depth_m);
      auvs_[i].ping_beacon_depth_m = m.beacons[p.beacon].depth_m;
      auvs_[i].ping_auv_depth_m = m.auvs[i].start_depth_m;
      break;
    }
  }
  std::vector<std::vector<std::string>> bounded(auvs_.size());
  for (std::size_t i = 0; i < auvs_.size(); ++i)
    for (std::size_t s : auvs_[i].series) bounded[i].push_back(series_[s].estimator);
  bounds_ = std::make_unique<BoundTracker>(m, seed, plan_.enabled, bounded, models);
  for (std::size_t i = 0; i < auvs_.size(); ++i)
    for (std::size_t s : auvs_[i].series) series_[s].bound_states = bounds_->states(i, series_[s].estimator);
}

ExtraTruth World::extra_truth(std::size_t auv) const {
  const Auv& a = auvs_[auv];
  const AuvSensors& s = m_.auvs[auv].sensors;
  ExtraTruth x;
  x.speed_bias_mps = s.speed_bias_mps;
  x.speed_scale = s.dvl.scale_factor - 1.0;
  x.heading_bias_rad = s.heading_bias_rad + a.sensors.heading_bias_drift_rad();
  x.current_n_mps = a.motion.state().current_mps.x();
  x.current_e_mps = a.motion.state().current_mps.y();
  x.range_scale = a.range_scale;
  x.ping_beacon_depth_m = a.ping_beacon_depth_m;
  x.ping_auv_depth_m = a.ping_auv_depth_m;
  return x;
}

World::~World() = default;

void World::start() {
  for (std::size_t i = 0; i < auvs_.size(); ++i) {
    Auv& a = auvs_[i];
    a.last = a.sensors.sample(0, a.motion.state());
    bounds_->dr(i, 0, a.motion.state(), a.sensors);
    if (a.steer_by_dr) a.believe(0.0);
    link_->dr_sample(i, a.last);
  }
  for (const Ping& p : pings_)
    link_->schedule(p.auv, static_cast<int>(p.beacon), p.offset_ns + m_.acoustic.cycle_ns);
  for (std::size_t b = 0; b < beacons_.size(); ++b) plan_beacon(b, 0);
}

void World::step(std::int64_t n) {
  const std::int64_t t = n * m_.dr_period_ns;
  const double dt = ns_to_s(m_.dr_period_ns);
  const Eigen::Vector2d current = current_.velocity_mps();
  for (std::size_t i = 0; i < auvs_.size(); ++i) {
    Auv& a = auvs_[i];
    a.motion.step(dt, current, a.steer_by_dr ? &a.belief : nullptr);
    a.last = a.sensors.sample(t, a.motion.state());
    bounds_->dr(i, t, a.motion.state(), a.sensors);
    if (a.steer_by_dr) a.believe(dt);
    link_->truth(i, t, a.motion.state(), extra_truth(i));
    link_->dr_sample(i, a.last);
  }
  current_.step(dt);
  for (std::size_t b = 0; b < beacons_.size(); ++b) {
    Beacon& bc = beacons_[b];
    bc.motion.step(t, dt);
    link_->beacon_truth(b, t, bc.motion.xy_m());
    if (t % kNsPerS == 0) {
      const double sg = m_.beacons[b].gnss_sigma_m;
      const double gx = bc.gnss_fix.normal(), gy = bc.gnss_fix.normal();
      link_->beacon_fix(b, t, bc.motion.xy_m(), bc.motion.xy_m() + sg * Eigen::Vector2d(gx, gy), sg);
    }
  }
  const std::int64_t cycle = m_.acoustic.cycle_ns;
  for (std::size_t i = 0; i < pings_.size(); ++i) {
    const Ping& p = pings_[i];
    if (t - p.offset_ns < cycle || (t - p.offset_ns) % cycle != 0) continue;
    transmit(i, t);
    // The beacon plans once per cycle, after its first ping.
    if (i == 0 || pings_[i - 1].beacon != p.beacon) plan_beacon(p.beacon, t);
  }
  if (t % cycle == 0 || t % kNsPerHour == 0) evaluate(t);
}

std::vector<WorldReport> World::reports() const {
  std::vector<WorldReport> out;
  for (std::size_t i = 0; i < auvs_.size(); ++i)
    out.push_back({plan_.name, m_.auvs[i].name, acoustic_[i], link_->counters(i)});
  return out;
}

void World::plan_beacon(std::size_t b, std::int64_t t) {
  Beacon& bc = beacons_[b];
  if (!m_.beacons[b].adaptive || bc.served.empty()) return;
  // Target from the guide's estimate (the centroid, when it serves several AUVs), leading by
  // the DR velocity.
  Eigen::Vector2d est = Eigen::Vector2d::Zero(), vel = Eigen::Vector2d::Zero();
  for (std::size_t a : bc.served) {
    const auto e = link_->estimate(a, plan_.guide, t);
    const auto& last = auvs_[a].last;
    est += e ? e->x_m : auvs_[a].motion.state().xy_m;
    vel += last.speed_mps * Eigen::Vector2d(std::cos(last.heading_rad), std::sin(last.heading_rad));
  }
  const double k = 1.0 / static_cast<double>(bc.served.size());
  const double cycle_s = ns_to_s(m_.acoustic.cycle_ns);
  const Eigen::Vector2d target = bc.planner.next_target(bc.motion.xy_m(), k * est, k * vel, cycle_s);
  bc.motion.set_target(target, t + m_.acoustic.cycle_ns);
}

void World::transmit(std::size_t i, std::int64_t t) {
  const Ping& p = pings_[i];
  Beacon& bc = beacons_[p.beacon];
  const double depth = m_.beacons[p.beacon].depth_m;
  const double sg = m_.beacons[p.beacon].gnss_sigma_m;
  const double gx = bc.gnss.normal(), gy = bc.gnss.normal();
  const Eigen::Vector3d truth(bc.motion.xy_m().x(), bc.motion.xy_m().y(), depth);
  const Eigen::Vector3d reported(truth.x() + sg * gx, truth.y() + sg * gy, depth);
  const PingOutcome out =
      channels_[i].ping(t, truth, reported, auvs_[p.auv].motion.state(), static_cast<int>(p.beacon));
  auvs_[p.auv].range_scale = true_range_scale(m_.acoustic, depth, auvs_[p.auv].motion.state().depth_m);
  auvs_[p.auv].ping_beacon_depth_m = depth;
  auvs_[p.auv].ping_auv_depth_m = auvs_[p.auv].motion.state().depth_m;
  AcousticCounters& c = acoustic_[p.auv];
  ++c.pings;
  switch (out.kind) {
    case PingOutcome::Kind::kDelivered: ++c.delivered; break;
    case PingOutcome::Kind::kLost: ++c.lost; break;
    case PingOutcome::Kind::kFalse: ++c.false_responses; break;
    case PingOutcome::Kind::kMultipath: ++c.multipath; break;
    case PingOutcome::Kind::kBlackout: ++c.blackout; break;
    case PingOutcome::Kind::kOutOfRange: ++c.out_of_range; break;
  }
  // The bound learns from the clean ranges only, with the true range scale of this path.
  if (out.kind == PingOutcome::Kind::kDelivered && out.obs && out.travel_time_s > 0.0)
    bounds_->range(p.auv, out.obs->stamp_ns, truth,
                   out.true_slant_m / (m_.acoustic.sound_speed_assumed_mps * out.travel_time_s));
  link_->ping(p.auv, static_cast<int>(p.beacon), t, t + m_.acoustic.cycle_ns, out.obs);
}

void World::evaluate(std::int64_t t) {
  for (std::size_t i = 0; i < auvs_.size(); ++i) {
    for (std::size_t s : auvs_[i].series) {
      Series& se = series_[s];
      const auto e = link_->estimate(i, se.estimator, t);
      if (!e) continue;
      Sample smp{t, e->x_m, auvs_[i].motion.state().xy_m, e->p_m2, e->n_eff, e->extra, {}};
      if (!smp.extra.empty()) {
        const ExtraTruth x = extra_truth(i);
        for (const auto& st : smp.extra) smp.extra_truth.push_back(x.value(st.name, series_sound_speed_[s]));
      }
      se.samples.push_back(std::move(smp));
      if (const auto b = bounds_->trace_at(i, se.estimator, t)) se.bound_trace_m2.push_back(*b);
    }
  }
}

std::vector<std::int64_t> evaluation_times(const Mission& m) {
  std::vector<std::int64_t> out;
  for (std::int64_t t = m.dr_period_ns; t <= m.duration_ns; t += m.dr_period_ns) {
    if (t % m.acoustic.cycle_ns == 0 || t % kNsPerHour == 0) out.push_back(t);
  }
  return out;
}

std::int64_t output_period_ns(const Mission& m) {
  return std::gcd(m.acoustic.cycle_ns, kNsPerHour);
}

MissionResult run_with_links(const Mission& m, std::uint64_t seed, const LinkFactory& make_link,
                             const std::function<void(double)>& progress, int threads,
                             const BoundModelFn& models) {
  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<World>> worlds;
  for (auto& plan : plan_worlds(m)) worlds.push_back(std::make_unique<World>(m, seed, plan, make_link(plan), models));
  const std::int64_t steps = m.duration_ns / m.dr_period_ns;
  const std::int64_t total = steps * static_cast<std::int64_t>(worlds.size());
  const std::int64_t report_every = std::max<std::int64_t>(total / 100, 1);
  std::atomic<std::int64_t> done{0};
  std::mutex progress_mutex;
  auto run_world = [&](World& w) {
    w.start();
    for (std::int64_t n = 1; n <= steps; ++n) {
      w.step(n);
      if (progress && (++done % report_every == 0)) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(static_cast<double>(done.load()) / static_cast<double>(total));
      }
    }
  };
  if (threads > 1 && worlds.size() > 1) {
    std::vector<std::thread> pool;
    std::exception_ptr error;
    std::mutex error_mutex;
    for (auto& w : worlds) {
      pool.emplace_back([&, wp = w.get()] {
        try {
          run_world(*wp);
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
        }
      });
    }
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
  } else {
    for (auto& w : worlds) run_world(*w);
  }
  MissionResult r;
  r.mission = m.name;
  r.seed = seed;
  r.duration_ns = m.duration_ns;
  for (auto& w : worlds) {
    for (auto& s : w->take_series()) r.series.push_back(std::move(s));
    for (auto& rep : w->reports()) r.reports.push_back(std::move(rep));
  }
  // Report series in a fixed order: vehicle, then estimator, as in the mission.
  auto rank = [&](const Series& s) {
    std::size_t v = 0;
    while (v < m.auvs.size() && m.auvs[v].name != s.vehicle) ++v;
    std::size_t est = 0;
    while (est < m.estimators.size() && m.estimators[est].name != s.estimator) ++est;
    return std::make_pair(v, est);
  };
  std::stable_sort(r.series.begin(), r.series.end(),
                   [&](const Series& a, const Series& b) { return rank(a) < rank(b); });
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (progress) progress(1.0);
  return r;
}

MissionResult run_mission(const Mission& m, std::uint64_t seed,
                          const std::function<void(double)>& progress) {
  return run_with_links(
      m, seed,
      [&](const WorldPlan& plan) { return std::make_unique<BankLink>(m, seed, plan.enabled); },
      progress);
}

}  // namespace sbnav::sim

namespace sbnav::sim {
MissionResult run_mission(const Mission& m, std::uint64_t seed, const BoundModelFn& models) {
  return run_with_links(
      m, seed,
      [&](const WorldPlan& plan) { return std::make_unique<BankLink>(m, seed, plan.enabled); }, {}, 1,
      models);
}
}  // namespace sbnav::sim
