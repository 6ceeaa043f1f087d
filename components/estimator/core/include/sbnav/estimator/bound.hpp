#pragma once
/// @file
/// The posterior Cramer-Rao bound (Tichavsky, Muravchik & Nehorai 1998) of an AugModel along
/// one true trajectory: the smallest covariance any unbiased filter assuming that model could
/// reach with the ranges the trajectory gets. It answers "how well can this setup possibly do?"
/// before a sea trial, and it is what the filters are judged against.
///
/// **The recursion and its form.** With additive Gaussian noise and the Jacobians F (of the
/// prediction), H (of the range) evaluated along the truth, the information recursion
///
///     J_{k+1} = D22 - D21 (J_k + D11)^-1 D12,   D11 = F^T Q^-1 F, D12 = -F^T Q^-1,
///                                               D22 = Q^-1 + H^T R^-1 H
///
/// is the Riccati recursion of a Kalman filter run on the truth: P- = F P F^T + Q, then
/// P = (P-^-1 + H^T R^-1 H)^-1. The information form needs Q^-1, and Q is singular here: the
/// constant biases, the scale and the range scale have no random walk (zero rows), and the
/// position block alone is singular for a 2-state model between ranges of a short interval.
/// The covariance form needs neither Q nor P to be invertible (a prior sigma of 0 is fine too),
/// so this class keeps P = J^-1 and applies each range as the equivalent scalar update
/// P - P H^T (H P H^T + r)^-1 H P, written in Joseph form so that P stays symmetric and
/// positive semi-definite over tens of thousands of steps.
///
/// The class is pure (no clock, no randomness): the simulator feeds it what the truth did.

#include <Eigen/Core>

#include "sbnav/estimator/aug_model.hpp"
#include "sbnav/estimator/dead_reckoning.hpp"

namespace sbnav::estimator {

class PosteriorBound {
 public:
  /// `dr` is the DR error model of the estimator whose model is bounded (its bias sigmas are
  /// process noise for the biases the model does not carry); `p0_m2` the prior covariance,
  /// J0^-1 (AugModel::initial_covariance with the estimator's prior sigma).
  PosteriorBound(AugModel model, DrErrorModel dr, const AugMatrix& p0_m2);

  /// Over one interval: `d` the displacement a DR without white noise gives (its white_m2 from
  /// the estimator's DR model), `truth` the true state at the start of the interval (only the
  /// extra states matter: F and Q do not depend on the position).
  void predict(const Displacement& d, const AugVector& truth);
  /// One range: `truth` the true state at reception, `z_m` the true AUV depth, `beacon_m` the
  /// true beacon position, `sigma_m` the range sigma the estimator assumes. A non-positive or
  /// non-finite sigma carries no information and is ignored (returns false).
  bool update(const AugVector& truth, double z_m, const Eigen::Vector3d& beacon_m, double sigma_m);

  const AugModel& model() const { return model_; }
  /// The bound, J^-1.
  const AugMatrix& covariance() const { return p_; }
  /// Trace of the position block, m^2: its square root is the 1-sigma-equivalent horizontal
  /// bound the reports and errors.png show.
  double position_trace_m2() const { return p_(0, 0) + p_(1, 1); }

 private:
  AugModel model_;
  DrErrorModel dr_;
  AugMatrix p_;
};

}  // namespace sbnav::estimator
