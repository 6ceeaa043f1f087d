#include "sbnav/estimator/bound.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace sbnav::estimator {

PosteriorBound::PosteriorBound(AugModel model, DrErrorModel dr, const AugMatrix& p0_m2)
    : model_(std::move(model)), dr_(dr), p_(p0_m2) {
  if (p_.rows() != model_.dim() || p_.cols() != model_.dim())
    throw std::invalid_argument("PosteriorBound: prior covariance does not match the model's dimension");
}

void PosteriorBound::predict(const Displacement& d, const AugVector& truth) {
  const AugMatrix f = model_.transition_jacobian(truth, d);
  const AugMatrix q = model_.process_noise(truth, d, dr_);
  AugMatrix next = f * p_ * f.transpose() + q;
  p_ = 0.5 * (next + next.transpose());
}

bool PosteriorBound::update(const AugVector& truth, double z_m, const Eigen::Vector3d& beacon_m,
                            double sigma_m) {
  if (!(sigma_m > 0.0) || !std::isfinite(sigma_m)) return false;
  const AugRow h = model_.range_jacobian(truth, z_m, beacon_m);
  const double r = sigma_m * sigma_m;
  const double s = (h * p_ * h.transpose())(0, 0) + r;
  const AugVector k = p_ * h.transpose() / s;
  const AugMatrix a = AugMatrix::Identity(model_.dim(), model_.dim()) - k * h;
  AugMatrix next = a * p_ * a.transpose() + r * k * k.transpose();
  p_ = 0.5 * (next + next.transpose());
  return true;
}

}  // namespace sbnav::estimator
