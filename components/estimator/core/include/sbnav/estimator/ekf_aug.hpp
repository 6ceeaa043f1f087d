#pragma once
/// @file
/// Extended Kalman filter over the augmented state of aug_model.hpp (x, y plus any of speed
/// bias, speed scale, heading bias, current, range scale): the `ekf_aug` estimator type. Where
/// the paper's EKF (ekf.hpp) must treat a constant bias as noise that is new every cycle, this
/// one carries it as a state: ranges from a moving beacon pin it down, and the DR ramp it
/// causes is removed instead of absorbed, with the sensors' true sigmas and no inflation.

#include "sbnav/estimator/aug_model.hpp"
#include "sbnav/estimator/dead_reckoning.hpp"
#include "sbnav/estimator/range_model.hpp"

namespace sbnav::estimator {

struct EkfAugConfig {
  /// Innovation gate on the normalised innovation squared (chi-square, 1 dof); 0 disables it.
  double gate_nis = 25.0;
  /// False: the `states:` section was absent, and the states are read_aug_model's default (speed
  /// and heading bias) with the priors of the DR model the entry ends up with, which is known
  /// only once the bank resolves it (an entry without `dr_model:` takes the vehicle's).
  bool states_given = false;
  AugModelConfig states;
};

class EkfAug {
 public:
  /// `dr` is the DR model the filter assumes (its bias sigmas count for biases not carried).
  EkfAug(AugModelConfig states, const DrErrorModel& dr, double gate_nis = 25.0);

  /// Prior: position x0 with `position_sigma_m` per axis, each extra state its own prior.
  void init(const Eigen::Vector2d& x0_m, double position_sigma_m);
  /// Any state and covariance of dimension model().dim() (e.g. a resumed checkpoint).
  void set(const AugVector& x, const AugMatrix& p);

  /// x' = f(x, D), P' = F P F^T + Q (AugModel::predict, transition_jacobian, process_noise).
  void predict(const Displacement& d);
  /// The same on copies: the state carried over `d` without changing the filter.
  void predicted(const Displacement& d, AugVector& x, AugMatrix& p) const;

  /// Range update, Joseph form, gated on the NIS; rejections say "gate" or "invalid".
  UpdateResult correct(const RangeObs& obs, double z_m);

  const AugModel& model() const { return model_; }
  const AugVector& x() const { return x_; }
  const AugMatrix& p() const { return p_; }

 private:
  void clamp_scales(AugVector& x) const;

  AugModel model_;
  DrErrorModel dr_;
  double gate_nis_;
  AugVector x_;
  AugMatrix p_;
};

}  // namespace sbnav::estimator
