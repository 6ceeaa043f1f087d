#pragma once
/// @file
/// Particle filter over the augmented state of aug_model.hpp (the `pf_aug` estimator type):
/// every particle carries x, y and each extra state switched on (speed bias, speed scale,
/// heading bias, current, range scale). Why full-state particles and not a marginalised
/// (Rao-Blackwellised) filter, and the measurements that decided it: docs/architecture.md,
/// "Augmented particle filter".
///
/// **Propagation.** Each particle moves by AugModel::displacement with its own states (the
/// heading-bias rotation by the polynomial sin/cos below, not glibc's), plus a draw of the
/// position process noise and each state's random walk. The position noise is
/// AugModel::process_noise at the cloud's mean state: the white sensor noise rotated by
/// -b_phi and scaled by 1 / (1 + s); across the cloud b_phi and s differ by far less than
/// 1e-3, which changes that covariance by less than 0.2 %.
///
/// **Static states.** A plain PF never moves a constant state: resampling only deletes values,
/// and the cloud of a bias collapses onto a few of them within hours. After every resampling
/// the copies are regenerated with Liu and West's (2001) shrunk kernel over the full state:
/// x <- m + a (x - m) + L z, L L' = h^2 P, a = sqrt(1 - h^2), with m and P the weighted mean and
/// covariance of the cloud before resampling and h Silverman's bandwidth for the state's
/// dimension d, (4 / (N (d + 2)))^(1 / (d + 4)) (times `jitter_scale`). Unlike the plain
/// regularised PF (the paper's, which adds h^2 P each time), the shrinkage keeps the cloud's
/// mean and covariance: no artificial growth of a bias's uncertainty, which would act as a
/// forgetting factor on the information about it. As in the paper's PF, the kernel's largest
/// position sigma is capped at `jitter_max_m` (a ring-initialised cloud has many modes; the cap
/// scales h^2 down, and with it the shrinkage).
///
/// **Determinism.** Draws from the filter's own Rng (initialisation, resampling offset) and
/// NormalBatch (process noise, kernel); exp and log are rng.hpp's, sin and cos polynomials;
/// no glibc transcendental in any particle loop; fixed summation order.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sbnav/common/rng.hpp"
#include "sbnav/estimator/aug_model.hpp"
#include "sbnav/estimator/dead_reckoning.hpp"
#include "sbnav/estimator/particle_filter.hpp"
#include "sbnav/estimator/range_model.hpp"

namespace sbnav::estimator {

/// sin and cos of a heading bias by their Taylor polynomials to degree 11 and 12: for
/// |b| <= pi / 4 the error is below 1e-11 (the first omitted terms, |b|^13 / 13! and
/// |b|^14 / 14!), 1.6e-10 at 1 rad; a heading bias is a few degrees at most.
void small_angle_sin_cos(double b_rad, double& sin_b, double& cos_b);

/// What regenerates the copies after resampling (`kernel:`): the shrunk kernel of the file
/// comment (the default); the plain regularised PF's, which adds h^2 P without shrinking; none.
/// The other two are kept for the comparison in docs/architecture.md.
enum class AugKernel { kShrunk, kAdded, kNone };

struct PfAugConfig {
  /// The paper PF's keys that still apply: particles, init, disc_radius_m, ring_width_m,
  /// resample_threshold, jitter_scale, jitter_max_m, outlier_prob, outlier_span_m,
  /// sigma_floor_m (`estimate` is always the weighted mean).
  PfConfig pf;
  AugModelConfig model;
  AugKernel kernel = AugKernel::kShrunk;
  /// False: no `states:` section was given, and the states are the default of read_aug_model,
  /// whose priors come from the estimator's DR model (filled in when the filter is made).
  bool states_given = false;
};

class AugParticleFilter {
 public:
  struct Moments {
    AugVector mean;
    AugMatrix cov;
    double n_eff = 0.0;
  };

  AugParticleFilter(const PfConfig& cfg, const AugModel& model, const DrErrorModel& dr,
                    std::uint64_t seed, AugKernel kernel = AugKernel::kShrunk);

  /// (b): positions uniform in a disc around `center_m`, the extra states from their priors.
  void init_disc(const Eigen::Vector2d& center_m, double radius_m);
  /// (a): positions uniform in a ring around the beacon at the horizontal range implied by
  /// `obs` (scaled by the range scale's prior mean), the extra states from their priors.
  void init_ring(const RangeObs& obs, double z_m);
  /// Around a state: position from N(x, p_m2), each extra state from N(mean, sigma).
  void init_gaussian(const AugVector& mean, const AugMatrix& cov);
  bool initialised() const { return n_ > 0; }

  /// Returns false (and does nothing) for a non-finite displacement.
  bool predict(const Displacement& d);
  /// Weights times the outlier-mixture range likelihood, N_eff, and below the threshold
  /// resampling with the regularisation kernel.
  UpdateResult correct(const RangeObs& obs, double z_m);
  /// Systematic resampling, then the shrunk kernel (file comment).
  void resample();

  /// Weighted mean, covariance (of the full state) and N_eff of the cloud.
  const Moments& moments() const;

  const AugModel& model() const { return model_; }
  int size() const { return static_cast<int>(n_); }
  int dim() const { return dim_; }
  /// State component k (0 = x, 1 = y, then model().extras()) of particle i.
  double at(int k, int i) const { return st_[static_cast<std::size_t>(k) * n_ + static_cast<std::size_t>(i)]; }
  /// Normalised weights.
  const std::vector<double>& weights() const { return w_; }
  std::uint64_t resample_count() const { return resamples_; }
  std::uint64_t collapse_count() const { return collapses_; }

 private:
  double* col(int k) { return st_.data() + static_cast<std::size_t>(k) * n_; }
  const double* col(int k) const { return st_.data() + static_cast<std::size_t>(k) * n_; }
  void allocate(std::size_t n);
  void draw_extras_from_prior();

  PfConfig cfg_;
  AugKernel kernel_;
  AugModel model_;
  DrErrorModel dr_;
  int dim_;
  Rng rng_;
  NormalBatch normals_;
  std::size_t n_ = 0;
  std::vector<double> st_, tmp_;  ///< dim_ columns of n_ (structure of arrays)
  std::vector<double> w_;         ///< normalised
  std::vector<double> ll_, noise_;
  std::vector<int> ends_;
  mutable Moments cache_;
  mutable bool cache_valid_ = false;
  std::uint64_t resamples_ = 0;
  std::uint64_t collapses_ = 0;
};

}  // namespace sbnav::estimator
