#pragma once
/// @file
/// The augmented state shared by the filters that estimate what the paper's filters treat as
/// noise (the `ekf_aug` and `pf_aug` estimator types) and by the posterior Cramer-Rao bound:
/// the horizontal position x, y plus any of
///
/// | state            | name               | unit  | what it is                                              |
/// |------------------|--------------------|-------|---------------------------------------------------------|
/// | speed bias       | `speed_bias_mps`   | m/s   | measured speed = (1 + s) true speed + b_v               |
/// | speed scale      | `speed_scale`      | 1     | s above (a DVL scale factor 1.002 is s = 0.002)         |
/// | heading bias     | `heading_bias_rad` | rad   | measured heading = true heading + b_phi                 |
/// | water current    | `current_n_mps`, `current_e_mps` | m/s | drift the DR sensors do not see (while the DVL tracks the water) |
/// | range scale      | `range_scale`      | 1     | k = true / assumed effective sound speed: true slant range = k * measured range |
///
/// in that order, each switched on in the estimator's `states:` section with its own prior and
/// random walk. The names (with their units) are what NavEstimate, summary.json and
/// estimates.csv report, and what the simulator's truth is matched by.
///
/// **Prediction, eq. (1) with corrected sensors.** The bank's dead reckoner integrates the
/// measured speed and heading. Over one interval it hands over the displacement D and the
/// integral U of [cos phi, sin phi] dt (Displacement::jac_bias column 0). Since the heading bias
/// is constant over the interval, rotating every velocity sample by -b_phi rotates their sum, and
///
///     p' = p + R(-b_phi) (D - b_v U) / (1 + s) + c dt_w,    the extra states unchanged,
///
/// is exactly the trapezoidal dead reckoning of the corrected samples; its Jacobians below are
/// exact too (a test checks them against finite differences). dt_w is the part of the interval
/// the DVL tracked the water (Displacement::water_dt_s): over ground it measures the current's
/// push as well, so the current moves the AUV unseen only through the water. A DVL reports
/// which it tracks, so a filter that knows it follows a switch to bottom lock at once, where a
/// current modelled over the whole interval would have to random-walk to 0 (issue 17: that
/// made the current_drift filters sit far below the bound of their own model).
///
/// **Process noise.** The white noise of the samples (Displacement::white_m2, rotated and scaled
/// as the displacement), the DR model's bias terms for the biases *not* carried as states (as
/// the paper's filters have them), the DR model's position random walk, and each state's own
/// random walk.
///
/// **Range.** The expected measured range is rho(p) / k, with rho the slant distance of eq. (6).

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "sbnav/common/yaml_schema.hpp"
#include "sbnav/estimator/dead_reckoning.hpp"
#include "sbnav/estimator/range_model.hpp"

namespace sbnav::estimator {

/// Up to 2 + 6 states; fixed-capacity Eigen types, so that no update allocates.
constexpr int kAugMaxDim = 8;
using AugVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kAugMaxDim, 1>;
using AugMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kAugMaxDim, kAugMaxDim>;
using AugRow = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kAugMaxDim>;

enum class AugState { kSpeedBias, kSpeedScale, kHeadingBias, kCurrentN, kCurrentE, kRangeScale };
constexpr int kAugStateCount = 6;

/// The name, with its unit, a state is reported under.
const char* aug_state_name(AugState s);

/// One extra state: off, or on with its prior and random walk.
struct AugStateSpec {
  bool enabled = false;
  double initial = 0.0;      ///< prior mean (the range scale's default is 1)
  double sigma = 0.0;        ///< prior 1-sigma, in the state's unit
  double random_walk = 0.0;  ///< 1-sigma growth, in the state's unit per sqrt(second)
};

/// Which states an augmented filter carries. The current's spec applies to both axes.
struct AugModelConfig {
  AugStateSpec speed_bias, speed_scale, heading_bias, current, range_scale;
};

/// Reads a `states:` section (degrees at the edge):
///
///     states:
///       speed_bias:   {sigma_mps: 0.01, random_walk_mps_per_sqrt_s: 0, initial_mps: 0}
///       speed_scale:  {sigma: 0.005, random_walk_per_sqrt_s: 0, initial: 0}
///       heading_bias: {sigma_deg: 0.1, random_walk_deg_per_sqrt_s: 0, initial_deg: 0}
///       current:      {sigma_mps: 0.2, random_walk_mps_per_sqrt_s: 1e-4}
///       range_scale:  {sigma: 0.01, random_walk_per_sqrt_s: 0, initial: 1}
///
/// A state is on when its key is present. An absent `states:` gives speed and heading bias,
/// with the DR model's bias sigmas as their priors (`dr`), the paper's sensor error model.
AugModelConfig read_aug_model(yaml::Section& entry, const DrErrorModel& dr);

class AugModel {
 public:
  explicit AugModel(AugModelConfig cfg = {});

  const AugModelConfig& config() const { return cfg_; }
  /// 2 + the number of states switched on.
  int dim() const { return dim_; }
  /// Index of a state in the state vector, -1 when it is off.
  int index(AugState s) const { return index_[static_cast<int>(s)]; }
  bool has(AugState s) const { return index(s) >= 0; }
  /// The states switched on, in state-vector order (after x, y).
  const std::vector<AugState>& extras() const { return extras_; }

  /// Prior mean and covariance: position x0 with `position_sigma_m` per axis, each state its own.
  AugVector initial(const Eigen::Vector2d& x0_m) const;
  AugMatrix initial_covariance(double position_sigma_m) const;

  /// The exact prediction above.
  AugVector predict(const AugVector& x, const Displacement& d) const;
  /// d predict(x, d) / d x, exact.
  AugMatrix transition_jacobian(const AugVector& x, const Displacement& d) const;
  /// Process noise over the interval at state x. `dr` is the estimator's DR model: its white
  /// sigmas are already in d.white_m2; its bias sigmas count for the biases that are not states.
  AugMatrix process_noise(const AugVector& x, const Displacement& d, const DrErrorModel& dr) const;

  /// The corrected displacement alone (for particle filters, which propagate one state at a
  /// time): R(-b_phi) (D - b_v U) / (1 + s) + c dt_w.
  static Eigen::Vector2d displacement(const Displacement& d, double speed_bias_mps, double speed_scale,
                                      double heading_bias_rad, double current_n_mps,
                                      double current_e_mps);

  /// Expected measured range rho(p) / k and its gradient with respect to the state.
  double expected_range(const AugVector& x, double z_m, const Eigen::Vector3d& beacon_m) const;
  AugRow range_jacobian(const AugVector& x, double z_m, const Eigen::Vector3d& beacon_m) const;

  /// A state's value in x, or its neutral value (0; 1 for the range scale) when it is off.
  double value(const AugVector& x, AugState s) const;

 private:
  AugModelConfig cfg_;
  int dim_ = 2;
  std::array<int, kAugStateCount> index_{};
  std::vector<AugState> extras_;
  const AugStateSpec& spec(AugState s) const;
};

}  // namespace sbnav::estimator
