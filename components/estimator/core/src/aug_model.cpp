#include "sbnav/estimator/aug_model.hpp"

#include <cmath>
#include <stdexcept>

#include "sbnav/common/units.hpp"

namespace sbnav::estimator {

const char* aug_state_name(AugState s) {
  switch (s) {
    case AugState::kSpeedBias: return "speed_bias_mps";
    case AugState::kSpeedScale: return "speed_scale";
    case AugState::kHeadingBias: return "heading_bias_rad";
    case AugState::kCurrentN: return "current_n_mps";
    case AugState::kCurrentE: return "current_e_mps";
    case AugState::kRangeScale: return "range_scale";
  }
  return "?";
}

namespace {

/// One state's section. `unit` names the unit of its keys in the file ("mps", "deg", or ""
/// for a ratio), `to_internal` converts it to the state's unit; `max` bounds sigma and random
/// walk and `[lo, hi]` the initial value, in the file's unit.
AugStateSpec read_spec(yaml::Section& states, const std::string& key, const std::string& unit,
                       double to_internal, double default_initial, double max, double lo, double hi) {
  AugStateSpec s;
  if (!states.has(key)) {
    states.take(key);
    return s;
  }
  yaml::Section t = states.section(key);
  const std::string u = unit.empty() ? "" : "_" + unit;
  s.enabled = true;
  s.sigma = to_internal * t.number("sigma" + u, 0.0, {0.0, max, false});
  s.random_walk = to_internal * t.number("random_walk" + u + "_per_sqrt_s", 0.0, {0.0, max, false});
  s.initial = to_internal * t.number("initial" + u, default_initial, {lo, hi, false});
  t.done();
  return s;
}

}  // namespace

AugModelConfig read_aug_model(yaml::Section& entry, const DrErrorModel& dr) {
  AugModelConfig c;
  if (!entry.has("states")) {
    entry.take("states");
    c.speed_bias = {true, 0.0, dr.speed_bias_sigma_mps, 0.0};
    c.heading_bias = {true, 0.0, dr.heading_bias_sigma_rad, 0.0};
    return c;
  }
  yaml::Section s = entry.section("states");
  c.speed_bias = read_spec(s, "speed_bias", "mps", 1.0, 0.0, 10.0, -10.0, 10.0);
  c.speed_scale = read_spec(s, "speed_scale", "", 1.0, 0.0, 0.5, -0.5, 0.5);
  c.heading_bias = read_spec(s, "heading_bias", "deg", deg_to_rad(1.0), 0.0, 45.0, -45.0, 45.0);
  c.current = read_spec(s, "current", "mps", 1.0, 0.0, 10.0, -10.0, 10.0);
  c.range_scale = read_spec(s, "range_scale", "", 1.0, 1.0, 0.5, 0.5, 1.5);
  s.done();
  return c;
}

AugModel::AugModel(AugModelConfig cfg) : cfg_(cfg) {
  index_.fill(-1);
  auto add = [&](AugState s) {
    index_[static_cast<int>(s)] = dim_++;
    extras_.push_back(s);
  };
  if (cfg_.speed_bias.enabled) add(AugState::kSpeedBias);
  if (cfg_.speed_scale.enabled) add(AugState::kSpeedScale);
  if (cfg_.heading_bias.enabled) add(AugState::kHeadingBias);
  if (cfg_.current.enabled) {
    add(AugState::kCurrentN);
    add(AugState::kCurrentE);
  }
  if (cfg_.range_scale.enabled) add(AugState::kRangeScale);
}

const AugStateSpec& AugModel::spec(AugState s) const {
  switch (s) {
    case AugState::kSpeedBias: return cfg_.speed_bias;
    case AugState::kSpeedScale: return cfg_.speed_scale;
    case AugState::kHeadingBias: return cfg_.heading_bias;
    case AugState::kCurrentN:
    case AugState::kCurrentE: return cfg_.current;
    case AugState::kRangeScale: return cfg_.range_scale;
  }
  throw std::logic_error("AugModel: unknown state");
}

double AugModel::value(const AugVector& x, AugState s) const {
  const int i = index(s);
  if (i >= 0) return x(i);
  return s == AugState::kRangeScale ? 1.0 : 0.0;
}

AugVector AugModel::initial(const Eigen::Vector2d& x0_m) const {
  AugVector x = AugVector::Zero(dim_);
  x.head<2>() = x0_m;
  for (AugState s : extras_) x(index(s)) = spec(s).initial;
  return x;
}

AugMatrix AugModel::initial_covariance(double position_sigma_m) const {
  AugMatrix p = AugMatrix::Zero(dim_, dim_);
  p(0, 0) = p(1, 1) = position_sigma_m * position_sigma_m;
  for (AugState s : extras_) p(index(s), index(s)) = spec(s).sigma * spec(s).sigma;
  return p;
}

Eigen::Vector2d AugModel::displacement(const Displacement& d, double speed_bias_mps, double speed_scale,
                                       double heading_bias_rad, double current_n_mps,
                                       double current_e_mps) {
  const Eigen::Vector2d g = d.d_m - speed_bias_mps * d.jac_bias.col(0);
  const double c = std::cos(heading_bias_rad), s = std::sin(heading_bias_rad);
  // R(-b) g: rotate by -b (towards north for a positive, clockwise bias).
  const Eigen::Vector2d r(c * g.x() + s * g.y(), -s * g.x() + c * g.y());
  return r / (1.0 + speed_scale) + d.water_dt_s * Eigen::Vector2d(current_n_mps, current_e_mps);
}

AugVector AugModel::predict(const AugVector& x, const Displacement& d) const {
  AugVector out = x;
  out.head<2>() += displacement(d, value(x, AugState::kSpeedBias), value(x, AugState::kSpeedScale),
                                value(x, AugState::kHeadingBias), value(x, AugState::kCurrentN),
                                value(x, AugState::kCurrentE));
  return out;
}

AugMatrix AugModel::transition_jacobian(const AugVector& x, const Displacement& d) const {
  AugMatrix f = AugMatrix::Identity(dim_, dim_);
  const double bv = value(x, AugState::kSpeedBias), sc = value(x, AugState::kSpeedScale);
  const double b = value(x, AugState::kHeadingBias);
  const double inv = 1.0 / (1.0 + sc);
  const double c = std::cos(b), s = std::sin(b);
  Eigen::Matrix2d rot;
  rot << c, s, -s, c;  // R(-b)
  Eigen::Matrix2d drot;
  drot << -s, c, -c, -s;  // d R(-b) / d b
  const Eigen::Vector2d u = d.jac_bias.col(0);
  const Eigen::Vector2d g = d.d_m - bv * u;
  if (int i = index(AugState::kSpeedBias); i >= 0) f.block<2, 1>(0, i) = -inv * rot * u;
  if (int i = index(AugState::kSpeedScale); i >= 0) f.block<2, 1>(0, i) = -inv * inv * rot * g;
  if (int i = index(AugState::kHeadingBias); i >= 0) f.block<2, 1>(0, i) = inv * drot * g;
  if (int i = index(AugState::kCurrentN); i >= 0) f(0, i) = d.water_dt_s;
  if (int i = index(AugState::kCurrentE); i >= 0) f(1, i) = d.water_dt_s;
  return f;
}

AugMatrix AugModel::process_noise(const AugVector& x, const Displacement& d,
                                  const DrErrorModel& dr) const {
  AugMatrix q = AugMatrix::Zero(dim_, dim_);
  const double sc = value(x, AugState::kSpeedScale), b = value(x, AugState::kHeadingBias);
  const double inv = 1.0 / (1.0 + sc);
  const double c = std::cos(b), s = std::sin(b);
  Eigen::Matrix2d rot;
  rot << c, s, -s, c;
  Eigen::Matrix2d pos = inv * inv * rot * d.white_m2 * rot.transpose();
  // The biases that are not states stay noise, fully correlated over the interval (as N_k).
  if (!has(AugState::kSpeedBias)) {
    const Eigen::Vector2d j = d.jac_bias.col(0);
    pos += dr.speed_bias_sigma_mps * dr.speed_bias_sigma_mps * j * j.transpose();
  }
  if (!has(AugState::kHeadingBias)) {
    const Eigen::Vector2d j = d.jac_bias.col(1);
    pos += dr.heading_bias_sigma_rad * dr.heading_bias_sigma_rad * j * j.transpose();
  }
  pos += dr.random_walk_m2ps * d.dt_s * Eigen::Matrix2d::Identity();
  q.topLeftCorner<2, 2>() = pos;
  for (AugState st : extras_) {
    const double rw = spec(st).random_walk;
    q(index(st), index(st)) = rw * rw * d.dt_s;
  }
  return q;
}

double AugModel::expected_range(const AugVector& x, double z_m, const Eigen::Vector3d& beacon_m) const {
  return estimator::expected_range(x.head<2>(), z_m, beacon_m) / value(x, AugState::kRangeScale);
}

AugRow AugModel::range_jacobian(const AugVector& x, double z_m, const Eigen::Vector3d& beacon_m) const {
  AugRow h = AugRow::Zero(dim_);
  const double k = value(x, AugState::kRangeScale);
  h.head<2>() = estimator::range_jacobian(x.head<2>(), z_m, beacon_m) / k;
  if (int i = index(AugState::kRangeScale); i >= 0)
    h(i) = -estimator::expected_range(x.head<2>(), z_m, beacon_m) / (k * k);
  return h;
}

}  // namespace sbnav::estimator
