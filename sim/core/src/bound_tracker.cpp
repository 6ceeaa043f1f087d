#include "sbnav/sim/bound_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "sbnav/estimator/bound.hpp"
#include "sbnav/estimator/dead_reckoning.hpp"
#include "sbnav/estimator/range_model.hpp"
#include "sbnav/estimator/registry.hpp"
#include "sbnav/sim/world.hpp"

namespace sbnav::sim {

std::optional<estimator::AugModelConfig> bound_model(const BoundModelFn& models, const estimator::EstimatorConfig& c) {
  if (models) return models(c);
  const estimator::EstimatorType* t = estimator::find_estimator_type(c.type);
  if (!t || !t->model) return std::nullopt;
  return t->model(c);
}

std::vector<std::string> bound_state_names(const estimator::AugModel& model) {
  std::vector<std::string> out{"x_m", "y_m"};
  for (estimator::AugState s : model.extras()) out.emplace_back(estimator::aug_state_name(s));
  return out;
}

namespace {

/// What the dead reckoning of the clean samples adds over part of the mission: the sums a
/// DeadReckoner keeps (displacement, its sensitivities to a speed and a heading error, and the
/// white-noise covariance split by sensor, so that one integration serves every DR model).
struct Increment {
  Eigen::Vector2d d_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d u_m = Eigen::Vector2d::Zero();        // per m/s of speed error
  Eigen::Vector2d j_heading_m = Eigen::Vector2d::Zero();  // per rad of heading error
  Eigen::Matrix2d speed_m2 = Eigen::Matrix2d::Zero();    // per (m/s)^2 of white speed noise
  Eigen::Matrix2d heading_m2 = Eigen::Matrix2d::Zero();  // per rad^2 of white heading noise
  double dt_s = 0.0;
  double water_dt_s = 0.0;  // with the DVL tracking the water

  void add(const Increment& o, double f) {
    d_m += f * o.d_m;
    u_m += f * o.u_m;
    j_heading_m += f * o.j_heading_m;
    speed_m2 += f * o.speed_m2;
    heading_m2 += f * o.heading_m2;
    dt_s += f * o.dt_s;
    water_dt_s += f * o.water_dt_s;
  }
  /// As DeadReckoner::between gives it for the DR model `dr`.
  estimator::Displacement displacement(const estimator::DrErrorModel& dr) const {
    estimator::Displacement d;
    d.d_m = d_m;
    d.dt_s = dt_s;
    d.water_dt_s = water_dt_s;
    d.jac_bias.col(0) = u_m;
    d.jac_bias.col(1) = j_heading_m;
    d.white_m2 = dr.speed_sigma_mps * dr.speed_sigma_mps * speed_m2 +
                 dr.heading_sigma_rad * dr.heading_sigma_rad * heading_m2;
    return d;
  }
};

}  // namespace

struct BoundTracker::Entry {
  std::string name;
  estimator::PosteriorBound bound;
  estimator::DrErrorModel dr_model;
  estimator::RangeErrorModel range_model;
  /// The estimator's sound speed correction: with a profile, the ranges it sees are scaled by
  /// c_eff(profile) / assumed, and so are their sigmas (sound_speed_correction.hpp).
  std::optional<estimator::SoundSpeedConfig> sound_speed;

  /// The factor the estimator multiplies a range from depth `beacon_z_m` to `auv_z_m` by.
  double correction(double beacon_z_m, double auv_z_m) const {
    if (!sound_speed || !sound_speed->profile) return 1.0;
    return sound_speed->profile->effective_mps(beacon_z_m, auv_z_m) / sound_speed->assumed_mps;
  }
};

struct BoundTracker::Auv {
  struct Pending {
    std::int64_t stamp_ns;
    Eigen::Vector3d beacon_m;
    double range_scale;
  };
  std::vector<Entry> entries;
  std::vector<Pending> pending;  // sorted by stamp
  bool started = false;
  std::int64_t last_ns = 0;  // the instant the bounds refer to
  Increment since_last;      // DR from last_ns to the newest sample
  // The newest clean sample: the trapezoidal rule of DeadReckoner::add on the clean samples.
  double speed_mps = 0.0, course_rad = 0.0, cos_course = 1.0, sin_course = 0.0;
  bool water_track = false;  // of the newest sample
  // The truth at the last two steps, for the AUV's position at a range's reception stamp.
  std::int64_t prev_ns = 0, cur_ns = 0;
  Eigen::Vector3d prev_m = Eigen::Vector3d::Zero(), cur_m = Eigen::Vector3d::Zero();
  // The true values of the extra states.
  double speed_bias_mps = 0.0, speed_scale = 0.0, heading_bias_rad = 0.0;
  Eigen::Vector2d current_mps = Eigen::Vector2d::Zero();

  estimator::AugVector truth(const estimator::AugModel& model, const Eigen::Vector2d& xy_m, double range_scale) const {
    estimator::AugVector x = estimator::AugVector::Zero(model.dim());
    x.head<2>() = xy_m;
    auto set = [&](estimator::AugState s, double v) {
      if (model.has(s)) x(model.index(s)) = v;
    };
    set(estimator::AugState::kSpeedBias, speed_bias_mps);
    set(estimator::AugState::kSpeedScale, speed_scale);
    set(estimator::AugState::kHeadingBias, heading_bias_rad);
    set(estimator::AugState::kCurrentN, current_mps.x());
    set(estimator::AugState::kCurrentE, current_mps.y());
    set(estimator::AugState::kRangeScale, range_scale);
    return x;
  }

  /// Carries every bound to `t_ns`, the end of since_last.
  void advance(std::int64_t t_ns) {
    if (t_ns <= last_ns) return;
    for (Entry& e : entries)
      e.bound.predict(since_last.displacement(e.dr_model), truth(e.bound.model(), cur_m.head<2>(), 1.0));
    since_last = Increment{};
    last_ns = t_ns;
  }
};

BoundTracker::BoundTracker(const Mission& m, std::uint64_t seed, const std::set<std::string>& enabled,
                           const std::vector<std::vector<std::string>>& estimators,
                           const BoundModelFn& models) {
  for (std::size_t i = 0; i < m.auvs.size(); ++i) {
    auto a = std::make_unique<Auv>();
    const estimator::BankConfig bank = bank_config(m, m.auvs[i], seed, enabled);
    for (const std::string& name : i < estimators.size() ? estimators[i] : std::vector<std::string>{}) {
      const auto c = std::find_if(bank.estimators.begin(), bank.estimators.end(),
                                  [&](const estimator::EstimatorConfig& x) { return x.name == name; });
      if (c == bank.estimators.end()) continue;
      const auto cfg = bound_model(models, *c);
      if (!cfg) continue;
      const estimator::AugModel model(*cfg);
      a->entries.push_back({name, estimator::PosteriorBound(model, c->dr_model, model.initial_covariance(bank.initial_sigma_m)),
                            c->dr_model, c->range_model, c->sound_speed});
    }
    const AuvSensors& s = m.auvs[i].sensors;
    a->speed_bias_mps = s.speed_bias_mps;
    a->speed_scale = s.dvl.scale_factor - 1.0;
    auvs_.push_back(std::move(a));
  }
}

BoundTracker::~BoundTracker() = default;

void BoundTracker::dr(std::size_t auv, std::int64_t t_ns, const AuvState& truth, const DrSensorModel& sensors) {
  Auv& a = *auvs_[auv];
  if (a.entries.empty()) return;
  a.heading_bias_rad = sensors.spec().heading_bias_rad + sensors.heading_bias_drift_rad();
  a.current_mps = truth.current_mps;
  const bool water = sensors.last_track() == DvlTrack::kWater;
  const double v1 = sensors.last_clean_speed_mps();
  // Clean samples keep their course between turns: no trigonometry for a repeated one.
  const double course = sensors.last_course_rad();
  const bool same = a.started && course == a.course_rad;
  const double c1 = same ? a.cos_course : std::cos(course), s1 = same ? a.sin_course : std::sin(course);
  a.course_rad = course;
  const Eigen::Vector3d now(truth.xy_m.x(), truth.xy_m.y(), truth.depth_m);
  if (!a.started || t_ns <= a.cur_ns) {
    if (a.started) return;  // not later than the last sample: DeadReckoner ignores it too
    a.started = true;
    a.last_ns = a.prev_ns = a.cur_ns = t_ns;
    a.prev_m = a.cur_m = now;
    a.water_track = water;
    a.speed_mps = v1;
    a.cos_course = c1;
    a.sin_course = s1;
    return;
  }
  a.prev_ns = a.cur_ns;
  a.prev_m = a.cur_m;
  a.cur_ns = t_ns;
  a.cur_m = now;
  // eq. (1) on the clean samples, as DeadReckoner::add does it.
  Increment step;
  step.dt_s = 1e-9 * static_cast<double>(t_ns - a.prev_ns);
  const double dt = step.dt_s, v0 = a.speed_mps, c0 = a.cos_course, s0 = a.sin_course;
  step.d_m = Eigen::Vector2d(0.5 * dt * (v0 * c0 + v1 * c1), 0.5 * dt * (v0 * s0 + v1 * s1));
  const double v = 0.5 * (v0 + v1), c = 0.5 * (c0 + c1), sn = 0.5 * (s0 + s1);
  step.u_m = Eigen::Vector2d(dt * c, dt * sn);
  step.j_heading_m = Eigen::Vector2d(-dt * v * sn, dt * v * c);
  step.speed_m2 = step.u_m * step.u_m.transpose();
  step.heading_m2 = step.j_heading_m * step.j_heading_m.transpose();
  step.water_dt_s = 0.5 * dt * ((a.water_track ? 1.0 : 0.0) + (water ? 1.0 : 0.0));
  a.water_track = water;
  a.speed_mps = v1;
  a.cos_course = c1;
  a.sin_course = s1;
  // The ranges received within this step, at their stamps (linear within the step, as
  // DeadReckoner::between interpolates).
  const double span = static_cast<double>(a.cur_ns - a.prev_ns);
  double done = 0.0;
  std::size_t used = 0;
  for (; used < a.pending.size() && a.pending[used].stamp_ns <= t_ns; ++used) {
    const Auv::Pending& r = a.pending[used];
    const double f = std::clamp(static_cast<double>(r.stamp_ns - a.prev_ns) / span, done, 1.0);
    a.since_last.add(step, f - done);
    done = f;
    const std::int64_t at = std::max(r.stamp_ns, a.last_ns);
    const Eigen::Vector3d p = a.prev_m + f * (a.cur_m - a.prev_m);
    a.advance(at);
    const double rho = estimator::expected_range(p.head<2>(), p.z(), r.beacon_m);
    for (Entry& e : a.entries) {
      // The sigma the estimator gives a range: its model at the range it would measure, scaled
      // as the range is by its sound speed correction; the range scale left is the truth's
      // over that correction.
      const double corr = e.correction(r.beacon_m.z(), p.z());
      e.bound.update(a.truth(e.bound.model(), p.head<2>(), r.range_scale / corr), p.z(), r.beacon_m,
                     corr * e.range_model.sigma_at(rho / r.range_scale));
    }
  }
  a.pending.erase(a.pending.begin(), a.pending.begin() + static_cast<std::ptrdiff_t>(used));
  a.since_last.add(step, 1.0 - done);
}

void BoundTracker::range(std::size_t auv, std::int64_t stamp_ns, const Eigen::Vector3d& beacon_true_m,
                         double range_scale) {
  Auv& a = *auvs_[auv];
  if (a.entries.empty()) return;
  const Auv::Pending p{stamp_ns, beacon_true_m, range_scale};
  const auto it = std::upper_bound(a.pending.begin(), a.pending.end(), stamp_ns,
                                   [](std::int64_t t, const Auv::Pending& x) { return t < x.stamp_ns; });
  a.pending.insert(it, p);
}

std::optional<double> BoundTracker::trace_at(std::size_t auv, const std::string& estimator, std::int64_t t_ns) {
  Auv& a = *auvs_[auv];
  for (Entry& e : a.entries) {
    if (e.name != estimator) continue;
    if (t_ns == a.cur_ns) a.advance(t_ns);  // every bound of the AUV, once per instant
    return e.bound.position_trace_m2();
  }
  return std::nullopt;
}

std::vector<std::string> BoundTracker::states(std::size_t auv, const std::string& estimator) const {
  for (const Entry& e : auvs_[auv]->entries)
    if (e.name == estimator) return bound_state_names(e.bound.model());
  return {};
}

}  // namespace sbnav::sim
