#pragma once
/// @file
/// Particle filter of the horizontal AUV position, eqs. (9)-(11).
///
/// Resampler: systematic (one uniform draw, N evenly spaced pointers into the cumulative
/// weights). It is unbiased (particle i gets N w_i copies in expectation), O(N), and has the
/// lowest variance of the standard schemes. Regeneration: each copy is then jittered with a
/// Gaussian kernel of covariance (h^2 * jitter_scale^2) P, P from eq. (11) before resampling,
/// h = (4 / (N (d + 2)))^(1 / (d + 4)) with d = 2 (Silverman's rule, Musso et al. 2001's
/// regularised PF), its largest sigma capped at `jitter_max_m` because the rule assumes one
/// mode and a ring-initialised cloud has several. That is the paper's "new particles distributed
/// around the remaining particles with large weights in proportion to their weights", and keeps the
/// cloud from collapsing onto a few identical points when the range noise is small. The kernel draw
/// is made at the next propagation, together with the process noise (the sum of two independent
/// Gaussians is one Gaussian): the particles that meet the next range have exactly the
/// distribution of jitter-then-propagate, at half the random draws; in between, covariance()
/// reports the regenerated cloud's covariance.
///
/// Performance (see BENCHMARKS.md, kernels in src/pf_kernels.cpp): the process noise comes
/// from a NormalBatch, a block at a time; one pass over the cloud computes the likelihood, the
/// new weights, N_eff and the prior mean, without normalising the weights (the filter keeps
/// their scale, w_scale_); resampling is one pass that writes the copies directly and sums the
/// mean and covariance the kernel needs; after it the weights are known to be uniform and are
/// not stored. Every operation and summation order is fixed (SSE2, no -ffast-math, no glibc
/// exp/pow/sin/cos, which depend on the CPU): the same seed gives the same bits on every
/// x86-64 machine, and no accessor call changes what the filter computes next.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sbnav/common/rng.hpp"
#include "sbnav/estimator/dead_reckoning.hpp"
#include "sbnav/estimator/range_model.hpp"

namespace sbnav::estimator {

enum class PfInit { kDisc, kRing };
enum class PfEstimate { kMean, kMaxWeight };

struct PfConfig {
  int particles = 1000;
  double resample_threshold = 0.5;  ///< N_th as a fraction of N
  PfInit init = PfInit::kDisc;
  double disc_radius_m = 10.0;  ///< (b): radius of the disc around the dive point
  double ring_width_m = 0.0;    ///< (a): full width; 0 = 6 sigma of the first range
  PfEstimate estimate = PfEstimate::kMean;
  double max_weight_threshold = 0.05;  ///< kMaxWeight uses the best particle above this weight
  double jitter_scale = 1.0;           ///< multiplies Silverman's bandwidth
  double jitter_max_m = 5.0;           ///< cap on the kernel's largest sigma; 0 = no cap
  /// Likelihood: (1 - outlier_prob) N(D; d, sigma) + outlier_prob U(0, outlier_span_m).
  /// 0 gives the plain Gaussian of the paper.
  double outlier_prob = 0.0;
  double outlier_span_m = 2000.0;
  double sigma_floor_m = 0.0;  ///< lower bound on the range sigma the weights use
};

class ParticleFilter {
 public:
  struct Moments {
    double n_eff = 0.0;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  };

  ParticleFilter(PfConfig cfg, std::uint64_t seed);

  /// Initialisation (b): uniform in a disc of `radius_m` around `center_m`.
  void init_disc(const Eigen::Vector2d& center_m, double radius_m);
  /// Initialisation (a): uniform in a ring around the beacon whose mean radius is the horizontal
  /// range implied by `obs` at AUV depth `z_m`.
  void init_ring(const RangeObs& obs, double z_m);
  bool initialised() const { return !x_.empty(); }

  /// Propagation: every particle moves by the DR displacement plus a draw from N(0, N_k).
  /// Returns false (and does nothing) for a non-finite displacement.
  bool predict(const Displacement& d);
  /// Correction: weights times the range likelihood; then N_eff (eq. 9) and, below N_th,
  /// resampling.
  UpdateResult correct(const RangeObs& obs, double z_m);

  /// eq. (9).
  double n_eff() const;
  /// Systematic resampling + regularisation jitter (see file comment).
  void resample();

  /// eq. (10) (or the max-weight particle, see PfConfig::estimate).
  Eigen::Vector2d estimate() const;
  /// eq. (11).
  Eigen::Matrix2d covariance() const;

  int size() const { return static_cast<int>(x_.size()); }
  const std::vector<double>& xs() const { return x_; }
  const std::vector<double>& ys() const { return y_; }
  /// Normalised weights (a copy made when first asked after a change: the filter keeps them
  /// unnormalised, or not at all when they are uniform).
  const std::vector<double>& weights() const;
  /// For tests: set an arbitrary weighted cloud (weights are normalised).
  void set_particles(std::vector<double> x, std::vector<double> y, std::vector<double> w);
  /// Systematic resampling indices for the current weights with offset u0 in [0, 1).
  std::vector<int> systematic_indices(double u0) const;

  const PfConfig& config() const { return cfg_; }
  std::uint64_t resample_count() const { return resamples_; }
  std::uint64_t collapse_count() const { return collapses_; }

 private:
  Eigen::Vector2d mean() const;
  void normalise_with_moments(double scale);
  void update_moments() const;
  void set_uniform();

  PfConfig cfg_;
  Rng rng_;                    ///< initialisation and the resampling offsets
  NormalBatch normals_;        ///< process noise and regularisation kernel
  std::vector<double> noise_;  ///< one block of normals
  std::vector<double> x_, y_, w_;
  // The weights are w_[i] * w_scale_, or all 1 / N when uniform_ (then w_ is not kept).
  bool uniform_ = true;
  double w_scale_ = 1.0;
  mutable std::vector<double> w_view_;  ///< what weights() returns, made when first asked
  mutable bool w_view_valid_ = false;
  std::vector<double> tmp_x_, tmp_y_, tmp_w_;
  // Cached N_eff, mean and covariance of the current cloud (valid until the cloud changes).
  Eigen::Matrix2d pending_jitter_m2_ = Eigen::Matrix2d::Zero();
  mutable bool moments_valid_ = false;  ///< cache_ is complete
  mutable bool neff_valid_ = false;     ///< cache_.n_eff is (the weighting pass gives only it)
  mutable Moments cache_;
  std::uint64_t resamples_ = 0;
  std::uint64_t collapses_ = 0;
};

}  // namespace sbnav::estimator
