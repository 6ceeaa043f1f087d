#include "sbnav/estimator/particle_filter.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pf_kernels.hpp"

namespace sbnav::estimator {
namespace {
constexpr double kPi = 3.14159265358979323846;

/// Lower-triangular Cholesky factor of a 2x2 covariance; tolerates a semi-definite input.
struct Chol2 {
  double l11 = 0.0, l21 = 0.0, l22 = 0.0;
  explicit Chol2(const Eigen::Matrix2d& p) {
    const double a = std::max(p(0, 0), 0.0);
    l11 = std::sqrt(a);
    l21 = l11 > 0.0 ? p(1, 0) / l11 : 0.0;
    l22 = std::sqrt(std::max(p(1, 1) - l21 * l21, 0.0));
  }
};
/// One pass over the cloud: weights w_in[i] * scale (all `scale` when w_in is null; written to
/// `w_out` unless null), eq. (9)'s sum of squares, and the moments of eqs. (10), (11) taken
/// about the first particle (shifted moments keep the variance accurate far from the origin).
ParticleFilter::Moments cloud_moments(const double* px, const double* py, const double* w_in,
                                      double* w_out, std::size_t n, double scale) {
  const double x0 = px[0], y0 = py[0];
  double s2 = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = w_in ? w_in[i] * scale : scale;
    if (w_out) w_out[i] = w;
    const double ex = px[i] - x0, ey = py[i] - y0;
    s2 += w * w;
    sx += w * ex;
    sy += w * ey;
    sxx += w * ex * ex;
    sxy += w * ex * ey;
    syy += w * ey * ey;
  }
  ParticleFilter::Moments m;
  m.n_eff = s2 > 0.0 ? 1.0 / s2 : 0.0;                                  // eq. (9)
  m.mean = {x0 + sx, y0 + sy};                                          // eq. (10)
  m.cov << sxx - sx * sx, sxy - sx * sy, sxy - sx * sy, syy - sy * sy;  // eq. (11)
  return m;
}

/// Process noise drawn per block: 2 * kNoiseBlock normals (16 KiB) stay in L1.
constexpr std::size_t kNoiseBlock = 1024;
/// Below this sum of unnormalised weights the one-pass weighting hands over to the careful
/// path (a shifted exponent and the collapse check): with prior weights summing to 1 it only
/// happens when no particle is within about 25 sigma of the range.
constexpr double kFastSumMin = 1e-140;

}  // namespace

ParticleFilter::ParticleFilter(PfConfig cfg, std::uint64_t seed)
    : cfg_(cfg), rng_(seed), normals_(stream_seed(seed, "pf/normals")) {
  if (cfg_.particles < 1) throw std::invalid_argument("ParticleFilter: particles must be >= 1");
}

void ParticleFilter::set_uniform() {
  uniform_ = true;
  w_scale_ = 1.0;
  w_view_valid_ = false;
  w_.resize(x_.size());  // contents unused while uniform_
}

void ParticleFilter::init_disc(const Eigen::Vector2d& center_m, double radius_m) {
  const auto n = static_cast<std::size_t>(cfg_.particles);
  x_.resize(n);
  y_.resize(n);
  set_uniform();
  for (std::size_t i = 0; i < n; ++i) {
    // Uniform in the disc: a uniform point of the square around it, kept if inside (no sin or
    // cos, whose glibc versions depend on the CPU; 4 / pi tries on average).
    double u = 0.0, v = 0.0;
    do {
      u = 2.0 * rng_.uniform() - 1.0;
      v = 2.0 * rng_.uniform() - 1.0;
    } while (!(u * u + v * v < 1.0));
    x_[i] = center_m.x() + radius_m * u;
    y_[i] = center_m.y() + radius_m * v;
  }
  moments_valid_ = neff_valid_ = false;
}

void ParticleFilter::init_ring(const RangeObs& obs, double z_m) {
  const double dz = z_m - obs.beacon_m.z();
  const double horizontal = std::sqrt(std::max(obs.range_m * obs.range_m - dz * dz, 0.0));
  // The horizontal range spreads the slant sigma by D / horizontal (capped near the nadir).
  const double scale = obs.range_m / std::max(horizontal, 0.1 * obs.range_m + 1e-9);
  const double width = cfg_.ring_width_m > 0.0 ? cfg_.ring_width_m : 6.0 * obs.sigma_m * scale;
  const double r_in = std::max(horizontal - 0.5 * width, 0.0);
  const double r_out = horizontal + 0.5 * width;
  const auto n = static_cast<std::size_t>(cfg_.particles);
  x_.resize(n);
  y_.resize(n);
  set_uniform();
  for (std::size_t i = 0; i < n; ++i) {
    // Uniform in the annulus: r^2 uniform between r_in^2 and r_out^2, the direction of a
    // uniform point of the unit disc (as in init_disc: no sin or cos).
    const double r = std::sqrt(r_in * r_in + (r_out * r_out - r_in * r_in) * rng_.uniform());
    double u = 0.0, v = 0.0, q = 0.0;
    do {
      u = 2.0 * rng_.uniform() - 1.0;
      v = 2.0 * rng_.uniform() - 1.0;
      q = u * u + v * v;
    } while (!(q < 1.0 && q > 1e-12));
    const double scale_r = r / std::sqrt(q);
    x_[i] = obs.beacon_m.x() + scale_r * u;
    y_[i] = obs.beacon_m.y() + scale_r * v;
  }
  moments_valid_ = neff_valid_ = false;
}

bool ParticleFilter::predict(const Displacement& d) {
  if (!d.d_m.allFinite() || !d.cov_m2.allFinite()) return false;
  // Process noise N_k plus the regularisation kernel left by the last resampling: one draw
  // from the sum of the two independent Gaussians.
  const Chol2 l(d.cov_m2 + pending_jitter_m2_);
  pending_jitter_m2_.setZero();
  const std::size_t n = x_.size();
  noise_.resize(2 * kNoiseBlock);
  for (std::size_t i = 0; i < n; i += kNoiseBlock) {
    const std::size_t len = std::min(kNoiseBlock, n - i);
    normals_.fill(noise_.data(), 2 * len);
    kernels::propagate(x_.data() + i, y_.data() + i, len, noise_.data(), noise_.data() + len,
                       d.d_m.x(), d.d_m.y(), l.l11, l.l21, l.l22);
  }
  moments_valid_ = neff_valid_ = false;
  return true;
}

UpdateResult ParticleFilter::correct(const RangeObs& obs, double z_m) {
  UpdateResult r;
  if (!std::isfinite(obs.range_m) || !(obs.sigma_m > 0.0) || !std::isfinite(obs.sigma_m) ||
      !std::isfinite(z_m) || !obs.beacon_m.allFinite() || x_.empty()) {
    r.reason = x_.empty() ? "uninitialised" : "invalid";
    return r;
  }
  const double sigma = std::max(obs.sigma_m, cfg_.sigma_floor_m);
  const double dz = z_m - obs.beacon_m.z();
  kernels::RangeLikelihood m;
  m.bx_m = obs.beacon_m.x();
  m.by_m = obs.beacon_m.y();
  m.dz2_m2 = dz * dz;
  m.range_m = obs.range_m;
  m.half_inv_var = 0.5 / (sigma * sigma);
  // Mixture with a uniform outlier density c (relative to the Gaussian peak).
  m.c = cfg_.outlier_prob > 0.0 ? cfg_.outlier_prob / (1.0 - cfg_.outlier_prob) * sigma *
                                      std::sqrt(2.0 * kPi) / cfg_.outlier_span_m
                                : 0.0;
  const std::size_t n = x_.size();
  const double x0 = x_[0], y0 = y_[0];
  w_view_valid_ = false;
  // Prior weights w_ * w_scale_ (normalised), or 1 / N each. The new weights go to tmp_w_
  // (the careful path may still need the prior ones), straight to w_ when the prior is uniform
  // (one array less in the cache).
  const double* prior = uniform_ ? nullptr : w_.data();
  const double prior_scale = uniform_ ? 1.0 / static_cast<double>(n) : w_scale_;
  if (!uniform_) tmp_w_.resize(n);
  double* w_new = uniform_ ? w_.data() : tmp_w_.data();
  const kernels::WeighSums s =
      kernels::weigh(x_.data(), y_.data(), prior, prior_scale, w_new, n, m, x0, y0);
  r.innovation_m =
      obs.range_m - expected_range({x0 + s.prior_dx, y0 + s.prior_dy}, z_m, obs.beacon_m);
  if (s.s >= kFastSumMin && std::isfinite(s.s)) {
    // The usual case, done: new weights (their sum s.s), N_eff from the sums. The Gaussian
    // was not scaled by its best value, but with a sum this far from underflow that changes
    // nothing (and the collapse below cannot happen). Mean and covariance are summed by
    // whoever reads the cloud next (resample(), or update_moments() for estimate()).
    if (!uniform_) w_.swap(tmp_w_);
    uniform_ = false;
    w_scale_ = 1.0 / s.s;
    cache_.n_eff = s.s * s.s / s.s2;  // eq. (9) for the normalised weights
    neff_valid_ = true;
    moments_valid_ = false;
  } else {
    // Careful path: the Gaussian scaled by its best value so that weights cannot all
    // underflow, and a restart from the likelihood when the prior weights were all ~0 where
    // the likelihood is.
    tmp_w_.resize(n);
    double* ll = tmp_w_.data();
    const double lmax = kernels::log_likelihood(x_.data(), y_.data(), ll, n, m);
    if (uniform_)
      w_.assign(n, prior_scale);
    else
      for (double& w : w_) w *= w_scale_;
    uniform_ = false;
    w_scale_ = 1.0;
    double* pw = w_.data();
    double sum = kernels::apply_likelihood(ll, pw, n, m.c > 0.0 ? 0.0 : lmax, m.c);
    if (!(sum > 1e-280) || !std::isfinite(sum)) {
      ++collapses_;
      sum = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        pw[i] = ll[i];
        sum += pw[i];
      }
      if (!(sum > 0.0)) {
        w_.assign(n, 1.0);
        sum = static_cast<double>(n);
      }
    }
    normalise_with_moments(1.0 / sum);
  }
  r.n_eff = n_eff();
  if (r.n_eff < cfg_.resample_threshold * static_cast<double>(n)) {
    resample();
    r.resampled = true;
    r.n_eff = n_eff();
  }
  r.accepted = true;
  return r;
}

void ParticleFilter::normalise_with_moments(double scale) {
  cache_ = cloud_moments(x_.data(), y_.data(), w_.data(), w_.data(), x_.size(), scale);
  w_scale_ = 1.0;
  w_view_valid_ = false;
  moments_valid_ = neff_valid_ = true;
}

void ParticleFilter::update_moments() const {
  if (moments_valid_ || x_.empty()) return;
  const double n = static_cast<double>(x_.size());
  cache_ = cloud_moments(x_.data(), y_.data(), uniform_ ? nullptr : w_.data(), nullptr, x_.size(),
                         uniform_ ? 1.0 / n : w_scale_);
  if (uniform_) cache_.n_eff = n;  // exactly, not a sum of N rounded (1 / N)^2
  moments_valid_ = neff_valid_ = true;
}

double ParticleFilter::n_eff() const {
  if (!neff_valid_) update_moments();
  return cache_.n_eff;
}

const std::vector<double>& ParticleFilter::weights() const {
  if (w_view_valid_) return w_view_;
  const std::size_t n = x_.size();
  w_view_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    w_view_[i] = uniform_ ? 1.0 / static_cast<double>(n) : w_[i] * w_scale_;
  w_view_valid_ = true;
  return w_view_;
}

std::vector<int> ParticleFilter::systematic_indices(double u0) const {
  const std::size_t n = x_.size();
  std::vector<int> idx(n);
  if (n == 0) return idx;
  std::vector<int> end(n);
  if (uniform_) {
    for (std::size_t j = 0; j < n; ++j) end[j] = static_cast<int>(j + 1);
  } else {
    kernels::systematic_ends(w_.data(), n, static_cast<double>(n) * w_scale_, u0, end.data());
  }
  int begin = 0;
  for (std::size_t j = 0; j < n; ++j) {
    for (int k = begin; k < end[j]; ++k) idx[static_cast<std::size_t>(k)] = static_cast<int>(j);
    begin = end[j];
  }
  return idx;
}

void ParticleFilter::resample() {
  const std::size_t n = x_.size();
  if (n == 0) return;
  const double u0 = rng_.uniform();
  // The cloud's covariance (eq. 11) for the kernel, summed while the copies are made (or, with
  // uniform weights, where nothing moves, in a pass of its own). Never from the cache: the
  // kernel must not depend on whether someone asked for covariance() before.
  Eigen::Matrix2d cloud_cov;
  if (!uniform_) {
    tmp_x_.resize(n);
    tmp_y_.resize(n);
    const double x0 = x_[0], y0 = y_[0];
    const kernels::CloudSums c =
        kernels::systematic_copy(w_.data(), n, static_cast<double>(n) * w_scale_, u0, x_.data(),
                                 y_.data(), tmp_x_.data(), tmp_y_.data(), x0, y0);
    const double mx = c.sx * w_scale_, my = c.sy * w_scale_;
    const double cxy = c.sxy * w_scale_ - mx * my;
    cloud_cov << c.sxx * w_scale_ - mx * mx, cxy, cxy, c.syy * w_scale_ - my * my;
    x_.swap(tmp_x_);
    y_.swap(tmp_y_);
  } else {  // every particle gets exactly one copy
    cloud_cov =
        cloud_moments(x_.data(), y_.data(), nullptr, nullptr, n, 1.0 / static_cast<double>(n)).cov;
  }
  // Silverman: h = (4 / (N (d + 2)))^(1 / (d + 4)) = N^(-1/6) for d = 2, so h^2 = N^(-1/3)
  // (cbrt, not pow: glibc's pow depends on the CPU, its cbrt does not).
  const double h2 = cfg_.jitter_scale * cfg_.jitter_scale / std::cbrt(static_cast<double>(n));
  Eigen::Matrix2d kernel = h2 * (cloud_cov + pending_jitter_m2_);
  // A multimodal cloud (a ring, two intersections) has a global covariance much wider than any
  // mode: cap the kernel's largest standard deviation so it cannot smear the modes together.
  if (cfg_.jitter_max_m > 0.0) {
    const double tr = kernel.trace(), det = kernel.determinant();
    const double lmax = 0.5 * tr + std::sqrt(std::max(0.25 * tr * tr - det, 0.0));
    const double cap2 = cfg_.jitter_max_m * cfg_.jitter_max_m;
    if (lmax > cap2) kernel *= cap2 / lmax;
  }
  set_uniform();
  moments_valid_ = neff_valid_ = false;
  // The copies are spread by the kernel at the next propagation (see predict()); until then
  // covariance() includes it, so the reported uncertainty is that of the regenerated cloud.
  pending_jitter_m2_ += kernel;
  ++resamples_;
}

Eigen::Vector2d ParticleFilter::mean() const {
  update_moments();
  return cache_.mean;
}

Eigen::Vector2d ParticleFilter::estimate() const {
  if (cfg_.estimate == PfEstimate::kMaxWeight && !x_.empty()) {
    // Uniform weights: every particle is the best one, the first one counts (as max_element).
    std::size_t best = 0;
    double best_w = 1.0 / static_cast<double>(x_.size());
    if (!uniform_) {
      best = static_cast<std::size_t>(std::max_element(w_.begin(), w_.end()) - w_.begin());
      best_w = w_[best] * w_scale_;
    }
    if (best_w >= cfg_.max_weight_threshold) return {x_[best], y_[best]};
  }
  return mean();
}

Eigen::Matrix2d ParticleFilter::covariance() const {
  update_moments();
  return cache_.cov + pending_jitter_m2_;
}

void ParticleFilter::set_particles(std::vector<double> x, std::vector<double> y,
                                   std::vector<double> w) {
  if (x.size() != y.size() || x.size() != w.size() || x.empty())
    throw std::invalid_argument("ParticleFilter::set_particles: sizes differ or empty");
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw std::invalid_argument("ParticleFilter::set_particles: positions must be finite");
    if (!(w[i] >= 0.0) || !std::isfinite(w[i]))
      throw std::invalid_argument("ParticleFilter::set_particles: weights must be finite, >= 0");
    sum += w[i];
  }
  if (!(sum > 0.0) || !std::isfinite(sum))
    throw std::invalid_argument("ParticleFilter::set_particles: zero weights");
  x_ = std::move(x);
  y_ = std::move(y);
  w_ = std::move(w);
  uniform_ = false;
  normalise_with_moments(1.0 / sum);
}

}  // namespace sbnav::estimator
