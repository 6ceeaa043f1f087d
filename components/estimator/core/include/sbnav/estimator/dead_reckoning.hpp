#pragma once
/// @file
/// Dead reckoning, eq. (1) of Dubrovin & Scherbatyuk (2016), shared by the estimator and the
/// simulator's DR model. Local frame is NED: x north, y east, heading 0 = +x.

#include <Eigen/Core>
#include <cstdint>
#include <deque>

namespace sbnav::estimator {

/// One sample of the DR sensors (Doppler log speed, heading sensor, depth sensor).
struct DrSample {
  std::int64_t stamp_ns = 0;
  double speed_mps = 0.0;    ///< forward speed over ground
  double heading_rad = 0.0;  ///< heading, 0 = north, positive clockwise (towards east)
  double depth_m = 0.0;      ///< depth below the surface, positive down
  /// The speed is through the water (a DVL tracking the water layer, not the bottom): the DR
  /// then misses the water's current, which the augmented filters' current states model.
  bool water_track = false;
};

/// The DR error model the estimators assume: white noise of each sample plus a bias that is
/// unknown but constant. The bias is treated as independent from one correction interval to
/// the next, which turns the systematic drift into process noise a 2-state filter can follow.
struct DrErrorModel {
  double speed_sigma_mps = 0.05;
  double speed_bias_sigma_mps = 0.01;
  double heading_sigma_rad = 0.5 * 3.14159265358979323846 / 180.0;
  double heading_bias_sigma_rad = 0.1 * 3.14159265358979323846 / 180.0;
  /// Random walk for what the sensors do not see (currents, slip), m^2 per second.
  double random_walk_m2ps = 0.0;
};

/// A DR displacement over an interval and its covariance N_k.
struct Displacement {
  Eigen::Vector2d d_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov_m2 = Eigen::Matrix2d::Zero();
  double dt_s = 0.0;
  /// The parts of N_k, for filters that carry the biases as states (aug_model.hpp):
  /// `white_m2` is the white-noise part alone; `jac_bias` the sensitivity of `d_m` to an
  /// additive error of the measured speed (column 0, m per m/s: the integral of
  /// [cos phi, sin phi] dt, exact for the trapezoidal rule) and of the measured heading
  /// (column 1, m per rad).
  Eigen::Matrix2d white_m2 = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d jac_bias = Eigen::Matrix2d::Zero();
  /// The part of dt_s the speed was through the water (DrSample::water_track, trapezoidal
  /// like the speeds): the time over which a current moves the AUV unseen by its DR. Over
  /// ground the DVL measures the current's push too, so a current state has no effect there.
  double water_dt_s = 0.0;
};

/// Integrates DR samples by eq. (1) with the trapezoidal rule on the velocity vector and keeps
/// cumulative sums (position, Jacobian of position w.r.t. the biases, white-noise covariance),
/// so the displacement and N_k between any two covered instants are differences of the sums.
class DeadReckoner {
 public:
  explicit DeadReckoner(DrErrorModel model = {}) : model_(model) {}

  const DrErrorModel& model() const { return model_; }

  /// Adds the next sample. Returns false (and ignores it) if it is not later than the last one
  /// or not finite.
  bool add(const DrSample& s);

  bool empty() const { return records_.empty(); }
  /// Time of the newest sample; DR is known up to here.
  std::int64_t last_stamp_ns() const { return records_.empty() ? 0 : records_.back().t_ns; }
  /// Time of the first sample ever added (DR positions are relative to it).
  std::int64_t start_stamp_ns() const { return t0_ns_; }
  bool covers(std::int64_t t_ns) const {
    return !records_.empty() && t_ns >= records_.front().t_ns && t_ns <= records_.back().t_ns;
  }

  /// DR position at `t_ns` relative to the first sample (linear within a step).
  Eigen::Vector2d position_at(std::int64_t t_ns) const;
  /// Depth measured at `t_ns` (linear within a step).
  double depth_at(std::int64_t t_ns) const;
  /// Displacement and its covariance N_k from t0 to t1 (both covered, t0 <= t1).
  Displacement between(std::int64_t t0_ns, std::int64_t t1_ns) const;

  /// Covariance of the DR position at `t_ns` accumulated since the first sample, with the
  /// biases correlated over the whole run (what plain DR's error really is).
  Eigen::Matrix2d cumulative_covariance(std::int64_t t_ns) const;

  /// Drops history older than `t_ns`, keeping the sample at or before it.
  void forget_before(std::int64_t t_ns);

  const DrSample& last_sample() const { return last_; }

 private:
  struct Record {
    std::int64_t t_ns;
    Eigen::Vector2d pos;   // cumulative DR position
    Eigen::Matrix2d jac;   // cumulative d(pos)/d(speed bias, heading bias)
    Eigen::Matrix2d white; // cumulative white-noise covariance
    double depth_m;
    double water_s;        // cumulative time with the speed through the water
  };
  Record interpolate(std::int64_t t_ns) const;
  Eigen::Matrix2d covariance(const Eigen::Matrix2d& white, const Eigen::Matrix2d& jac,
                             double dt_s) const;

  DrErrorModel model_;
  std::deque<Record> records_;
  std::int64_t t0_ns_ = 0;
  DrSample last_{};
};

}  // namespace sbnav::estimator
