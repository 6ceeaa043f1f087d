#include "sbnav/estimator/ekf_aug.hpp"

#include <algorithm>
#include <cmath>

namespace sbnav::estimator {
namespace {

/// The scales divide (1 + s, and k in the range): keep them inside the range the `states:`
/// reader accepts for their initial values, where the model means something. A filter that
/// reaches a bound has diverged anyway; the clamp only keeps it finite and reporting.
constexpr double kSpeedScaleMin = -0.5, kSpeedScaleMax = 0.5;
constexpr double kRangeScaleMin = 0.5, kRangeScaleMax = 1.5;

/// Rounding makes F P F^T and the Joseph product drift from symmetric by an ulp or so per
/// step; over 10^4 cycles that would be visible in the eigen-decompositions downstream.
void symmetrise(AugMatrix& p) { p = (0.5 * (p + p.transpose())).eval(); }

}  // namespace

EkfAug::EkfAug(AugModelConfig states, const DrErrorModel& dr, double gate_nis)
    : model_(states), dr_(dr), gate_nis_(gate_nis) {
  init(Eigen::Vector2d::Zero(), 1.0);
}

void EkfAug::init(const Eigen::Vector2d& x0_m, double position_sigma_m) {
  x_ = model_.initial(x0_m);
  p_ = model_.initial_covariance(position_sigma_m);
}

void EkfAug::set(const AugVector& x, const AugMatrix& p) {
  x_ = x;
  p_ = p;
  symmetrise(p_);
  clamp_scales(x_);
}

void EkfAug::predicted(const Displacement& d, AugVector& x, AugMatrix& p) const {
  const AugMatrix f = model_.transition_jacobian(x, d);
  const AugMatrix q = model_.process_noise(x, d, dr_);
  x = model_.predict(x, d);
  p = f * p * f.transpose() + q;
  symmetrise(p);
  clamp_scales(x);
}

void EkfAug::predict(const Displacement& d) { predicted(d, x_, p_); }

UpdateResult EkfAug::correct(const RangeObs& obs, double z_m) {
  UpdateResult r;
  if (!std::isfinite(obs.range_m) || !(obs.sigma_m > 0.0) || !std::isfinite(z_m) ||
      !obs.beacon_m.allFinite()) {
    r.reason = "invalid";
    return r;
  }
  const double expected = model_.expected_range(x_, z_m, obs.beacon_m);
  const AugRow h = model_.range_jacobian(x_, z_m, obs.beacon_m);
  const double rk = obs.sigma_m * obs.sigma_m;
  const double s = (h * p_ * h.transpose())(0, 0) + rk;
  r.innovation_m = obs.range_m - expected;
  r.nis = r.innovation_m * r.innovation_m / s;
  if (!std::isfinite(r.nis)) {  // a state gone non-finite: never fold it into the filter
    r.reason = "invalid";
    return r;
  }
  if (gate_nis_ > 0.0 && r.nis > gate_nis_) {
    r.reason = "gate";
    return r;
  }
  const AugVector k = p_ * h.transpose() / s;
  x_ += k * r.innovation_m;
  // Joseph form: stays symmetric positive definite where the short form (I - K H) P loses it
  // with precise ranges (R small against H P H^T).
  AugMatrix ikh = AugMatrix::Identity(model_.dim(), model_.dim());
  ikh -= k * h;
  p_ = ikh * p_ * ikh.transpose() + rk * k * k.transpose();
  symmetrise(p_);
  clamp_scales(x_);
  r.accepted = true;
  return r;
}

void EkfAug::clamp_scales(AugVector& x) const {
  if (int i = model_.index(AugState::kSpeedScale); i >= 0)
    x(i) = std::clamp(x(i), kSpeedScaleMin, kSpeedScaleMax);
  if (int i = model_.index(AugState::kRangeScale); i >= 0)
    x(i) = std::clamp(x(i), kRangeScaleMin, kRangeScaleMax);
}

}  // namespace sbnav::estimator
