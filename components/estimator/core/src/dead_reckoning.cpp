#include "sbnav/estimator/dead_reckoning.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sbnav::estimator {
namespace {
bool finite(const DrSample& s) {
  return std::isfinite(s.speed_mps) && std::isfinite(s.heading_rad) && std::isfinite(s.depth_m);
}
}  // namespace

bool DeadReckoner::add(const DrSample& s) {
  if (!finite(s)) return false;
  if (!records_.empty() && s.stamp_ns <= records_.back().t_ns) return false;
  if (records_.empty()) {
    t0_ns_ = s.stamp_ns;
    records_.push_back({s.stamp_ns, Eigen::Vector2d::Zero(), Eigen::Matrix2d::Zero(),
                        Eigen::Matrix2d::Zero(), s.depth_m, 0.0});
    last_ = s;
    return true;
  }
  const Record& prev = records_.back();
  const double dt = 1e-9 * static_cast<double>(s.stamp_ns - prev.t_ns);
  const double c0 = std::cos(last_.heading_rad), s0 = std::sin(last_.heading_rad);
  const double c1 = std::cos(s.heading_rad), s1 = std::sin(s.heading_rad);
  // eq. (1), trapezoidal rule on v(t) [cos phi(t), sin phi(t)]
  const Eigen::Vector2d step(0.5 * dt * (last_.speed_mps * c0 + s.speed_mps * c1),
                             0.5 * dt * (last_.speed_mps * s0 + s.speed_mps * s1));
  // Sensitivity of the step to a speed bias and a heading bias (mean of both ends).
  const double v = 0.5 * (last_.speed_mps + s.speed_mps);
  const double c = 0.5 * (c0 + c1), sn = 0.5 * (s0 + s1);
  Eigen::Matrix2d j;
  j << dt * c, -dt * v * sn, dt * sn, dt * v * c;
  const Eigen::Vector2d var(model_.speed_sigma_mps * model_.speed_sigma_mps,
                            model_.heading_sigma_rad * model_.heading_sigma_rad);
  // White noise of one sample moves the position by j * noise * dt_sample / dt: with one sample
  // per step the step covariance is j diag(var) j^T.
  const Eigen::Matrix2d w = j * var.asDiagonal() * j.transpose();
  const double water = 0.5 * dt * ((last_.water_track ? 1.0 : 0.0) + (s.water_track ? 1.0 : 0.0));
  records_.push_back({s.stamp_ns, prev.pos + step, prev.jac + j, prev.white + w, s.depth_m, prev.water_s + water});
  last_ = s;
  return true;
}

DeadReckoner::Record DeadReckoner::interpolate(std::int64_t t_ns) const {
  if (!covers(t_ns)) throw std::out_of_range("DeadReckoner: time not covered by DR samples");
  auto it = std::lower_bound(records_.begin(), records_.end(), t_ns,
                             [](const Record& r, std::int64_t t) { return r.t_ns < t; });
  if (it->t_ns == t_ns) return *it;
  const Record& b = *it;
  const Record& a = *(it - 1);
  const double f = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return {t_ns, a.pos + f * (b.pos - a.pos), a.jac + f * (b.jac - a.jac),
          a.white + f * (b.white - a.white), a.depth_m + f * (b.depth_m - a.depth_m),
          a.water_s + f * (b.water_s - a.water_s)};
}

Eigen::Vector2d DeadReckoner::position_at(std::int64_t t_ns) const {
  return interpolate(t_ns).pos;
}

double DeadReckoner::depth_at(std::int64_t t_ns) const { return interpolate(t_ns).depth_m; }

Displacement DeadReckoner::between(std::int64_t t0_ns, std::int64_t t1_ns) const {
  if (t1_ns < t0_ns) throw std::invalid_argument("DeadReckoner::between: t1 < t0");
  const Record a = interpolate(t0_ns);
  const Record b = interpolate(t1_ns);
  Displacement out;
  out.d_m = b.pos - a.pos;
  out.dt_s = 1e-9 * static_cast<double>(t1_ns - t0_ns);
  out.white_m2 = b.white - a.white;
  out.jac_bias = b.jac - a.jac;
  out.water_dt_s = b.water_s - a.water_s;
  out.cov_m2 = covariance(out.white_m2, out.jac_bias, out.dt_s);  // N_k
  return out;
}

Eigen::Matrix2d DeadReckoner::covariance(const Eigen::Matrix2d& white, const Eigen::Matrix2d& jac,
                                         double dt_s) const {
  const Eigen::Vector2d bias_var(model_.speed_bias_sigma_mps * model_.speed_bias_sigma_mps,
                                 model_.heading_bias_sigma_rad * model_.heading_bias_sigma_rad);
  // White noise + bias (fully correlated over the span of `jac`) + random walk.
  return white + jac * bias_var.asDiagonal() * jac.transpose() +
         model_.random_walk_m2ps * dt_s * Eigen::Matrix2d::Identity();
}

Eigen::Matrix2d DeadReckoner::cumulative_covariance(std::int64_t t_ns) const {
  const Record r = interpolate(t_ns);
  return covariance(r.white, r.jac, 1e-9 * static_cast<double>(t_ns - t0_ns_));
}

void DeadReckoner::forget_before(std::int64_t t_ns) {
  while (records_.size() > 1 && records_[1].t_ns <= t_ns) records_.pop_front();
}

}  // namespace sbnav::estimator
