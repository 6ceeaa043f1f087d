#include "sbnav/estimator/particle_filter.hpp"

#include "pf_kernels.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sbnav::est {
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
/// One pass over the cloud: weights scaled by `scale` (written to `w_out` unless null), eq. (9)'s
/// sum of squares, and the moments of eqs. (10), (11) taken about the first particle (shifted
/// moments keep the variance accurate far from the origin).
ParticleFilter::Moments cloud_moments(const double* px, const double* py, const double* w_in,
                                      double* w_out, std::size_t n, double scale) {
  const double x0 = px[0], y0 = py[0];
  double s2 = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = w_in[i] * scale;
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
  m.n_eff = s2 > 0.0 ? 1.0 / s2 : 0.0;  // eq. (9)
  m.mean = {x0 + sx, y0 + sy};          // eq. (10)
  m.cov << sxx - sx * sx, sxy - sx * sy, sxy - sx * sy, syy - sy * sy;  // eq. (11)
  return m;
}

}  // namespace

ParticleFilter::ParticleFilter(PfConfig cfg, std::uint64_t seed) : cfg_(cfg), rng_(seed) {
  if (cfg_.particles < 1) throw std::invalid_argument("ParticleFilter: particles must be >= 1");
}

void ParticleFilter::init_disc(const Eigen::Vector2d& center_m, double radius_m) {
  const auto n = static_cast<std::size_t>(cfg_.particles);
  x_.resize(n);
  y_.resize(n);
  w_.assign(n, 1.0 / static_cast<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    // Uniform in the disc: radius ~ R sqrt(u).
    const double r = radius_m * std::sqrt(rng_.uniform());
    const double a = 2.0 * kPi * rng_.uniform();
    x_[i] = center_m.x() + r * std::cos(a);
    y_[i] = center_m.y() + r * std::sin(a);
  }
  moments_valid_ = false;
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
  w_.assign(n, 1.0 / static_cast<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    // Uniform in the annulus: r^2 uniform between r_in^2 and r_out^2.
    const double r = std::sqrt(r_in * r_in + (r_out * r_out - r_in * r_in) * rng_.uniform());
    const double a = 2.0 * kPi * rng_.uniform();
    x_[i] = obs.beacon_m.x() + r * std::cos(a);
    y_[i] = obs.beacon_m.y() + r * std::sin(a);
  }
  moments_valid_ = false;
}

bool ParticleFilter::predict(const Displacement& d) {
  if (!d.d_m.allFinite() || !d.cov_m2.allFinite()) return false;
  // Process noise N_k plus the regularisation kernel left by the last resampling: one draw
  // from the sum of the two independent Gaussians.
  const Chol2 l(d.cov_m2 + pending_jitter_m2_);
  pending_jitter_m2_.setZero();
  const double dx = d.d_m.x(), dy = d.d_m.y();
  const std::size_t n = x_.size();
  double* px = x_.data();
  double* py = y_.data();
  for (std::size_t i = 0; i < n; ++i) {
    const double n1 = rng_.normal();
    const double n2 = rng_.normal();
    px[i] += dx + l.l11 * n1;
    py[i] += dy + l.l21 * n1 + l.l22 * n2;
  }
  moments_valid_ = false;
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
  const double half_inv_var = 0.5 / (sigma * sigma);
  const double bx = obs.beacon_m.x(), by = obs.beacon_m.y();
  const double dz = z_m - obs.beacon_m.z();
  const double dz2 = dz * dz;
  const double range = obs.range_m;
  const std::size_t n = x_.size();
  tmp_w_.resize(n);
  double* ll = tmp_w_.data();
  double* pw = w_.data();
  const kernels::RangeTerms t = kernels::range_log_likelihood(
      x_.data(), y_.data(), pw, ll, n, bx, by, dz2, range, half_inv_var);
  r.innovation_m = range - expected_range({t.mean_x_m, t.mean_y_m}, z_m, obs.beacon_m);
  // Mixture with a uniform outlier density c (relative to the Gaussian peak), or a plain
  // Gaussian scaled by its best value so that weights cannot all underflow.
  const double c = cfg_.outlier_prob > 0.0
                       ? cfg_.outlier_prob / (1.0 - cfg_.outlier_prob) * sigma *
                             std::sqrt(2.0 * kPi) / cfg_.outlier_span_m
                       : 0.0;
  double sum = kernels::apply_likelihood(ll, pw, n, c > 0.0 ? 0.0 : t.lmax, c);
  if (!(sum > 1e-280) || !std::isfinite(sum)) {
    // The prior weights were all ~0 where the likelihood is: restart from the likelihood.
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
  moments_valid_ = true;
}

void ParticleFilter::update_moments() const {
  if (moments_valid_ || x_.empty()) return;
  cache_ = cloud_moments(x_.data(), y_.data(), w_.data(), nullptr, x_.size(), 1.0);
  moments_valid_ = true;
}

double ParticleFilter::n_eff() const {
  update_moments();
  return cache_.n_eff;
}

std::vector<int> ParticleFilter::systematic_indices(double u0) const {
  std::vector<int> idx;
  systematic_into(u0, idx);
  return idx;
}

void ParticleFilter::systematic_into(double u0, std::vector<int>& idx) const {
  systematic_marks(u0, idx);
  int running = 0;
  for (int& v : idx) {
    running += v;
    v = running;
  }
}

void ParticleFilter::systematic_marks(double u0, std::vector<int>& idx) const {
  const std::size_t n = w_.size();
  idx.assign(n, 0);
  if (n == 0) return;
  const double step = 1.0 / static_cast<double>(n);
  auto pointer = [&](std::size_t i) { return (u0 + static_cast<double>(i)) * step; };
  // Pointer i goes to the first particle j whose cumulative weight C_j exceeds it (the last
  // particle takes the rest). Equivalently idx[i] = #{j < n-1 : C_j <= u_i}: for each j, find
  // the first pointer at or above C_j (an estimate, corrected by exact comparisons) and count
  // it there; a prefix sum then gives every idx. No loop-carried branch per pointer.
  double cum = 0.0;
  for (std::size_t j = 0; j + 1 < n; ++j) {
    cum += w_[j];
    double est = std::ceil(cum * static_cast<double>(n) - u0);
    std::size_t m = est <= 0.0 ? 0 : est >= static_cast<double>(n) ? n : static_cast<std::size_t>(est);
    while (m > 0 && pointer(m - 1) >= cum) --m;
    while (m < n && pointer(m) < cum) ++m;
    if (m < n) ++idx[m];
  }
}

void ParticleFilter::resample() {
  const std::size_t n = x_.size();
  if (n == 0) return;
  const double h = std::pow(4.0 / (static_cast<double>(n) * 4.0), 1.0 / 6.0) * cfg_.jitter_scale;
  Eigen::Matrix2d kernel = h * h * covariance();
  // A multimodal cloud (a ring, two intersections) has a global covariance much wider than any
  // mode: cap the kernel's largest standard deviation so it cannot smear the modes together.
  if (cfg_.jitter_max_m > 0.0) {
    const double tr = kernel.trace(), det = kernel.determinant();
    const double lmax = 0.5 * tr + std::sqrt(std::max(0.25 * tr * tr - det, 0.0));
    const double cap2 = cfg_.jitter_max_m * cfg_.jitter_max_m;
    if (lmax > cap2) kernel *= cap2 / lmax;
  }
  tmp_x_.resize(n);
  tmp_y_.resize(n);
  systematic_marks(rng_.uniform(), idx_);
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    j += static_cast<std::size_t>(idx_[i]);  // prefix sum of the marks: the source particle
    tmp_x_[i] = x_[j];
    tmp_y_[i] = y_[j];
  }
  x_.swap(tmp_x_);
  y_.swap(tmp_y_);
  w_.assign(n, 1.0 / static_cast<double>(n));
  moments_valid_ = false;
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
  if (cfg_.estimate == PfEstimate::kMaxWeight && !w_.empty()) {
    const auto it = std::max_element(w_.begin(), w_.end());
    if (*it >= cfg_.max_weight_threshold) {
      const auto i = static_cast<std::size_t>(it - w_.begin());
      return {x_[i], y_[i]};
    }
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
  x_ = std::move(x);
  y_ = std::move(y);
  w_ = std::move(w);
  double sum = 0.0;
  for (double v : w_) {
    if (!(v >= 0.0) || !std::isfinite(v))
      throw std::invalid_argument("ParticleFilter::set_particles: weights must be finite, >= 0");
    sum += v;
  }
  if (!(sum > 0.0)) throw std::invalid_argument("ParticleFilter::set_particles: zero weights");
  normalise_with_moments(1.0 / sum);
}

}  // namespace sbnav::est
