#include "sbnav/estimator/pf_aug.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pf_kernels.hpp"

namespace sbnav::estimator {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Particles per block of normals: 512 particles x up to 8 variates (32 KiB) stay in L1/L2.
constexpr std::size_t kBlock = 512;

/// Lower-triangular Cholesky factor of a covariance, tolerating a semi-definite one (a state
/// with zero prior sigma, or one the cloud has no spread in): a non-positive pivot gives a
/// zero column instead of NaN.
AugMatrix cholesky_semidefinite(const AugMatrix& p) {
  const int d = static_cast<int>(p.rows());
  AugMatrix l = AugMatrix::Zero(d, d);
  for (int j = 0; j < d; ++j) {
    double diag = p(j, j);
    for (int k = 0; k < j; ++k) diag -= l(j, k) * l(j, k);
    if (!(diag > 1e-300 * std::max(p(j, j), 1.0))) continue;  // zero column
    const double ljj = std::sqrt(diag);
    l(j, j) = ljj;
    for (int i = j + 1; i < d; ++i) {
      double s = p(i, j);
      for (int k = 0; k < j; ++k) s -= l(i, k) * l(j, k);
      l(i, j) = s / ljj;
    }
  }
  return l;
}

/// A state's column and its stride: stride 0 points at the state's neutral value when it is
/// off, so that the propagation loop has no branch per state.
struct Column {
  const double* p;
  std::size_t stride;
  double at(std::size_t i) const { return p[i * stride]; }
};

}  // namespace

void small_angle_sin_cos(double b, double& sin_b, double& cos_b) {
  const double b2 = b * b;
  sin_b = b * (1.0 + b2 * (-1.0 / 6.0 +
                           b2 * (1.0 / 120.0 +
                                 b2 * (-1.0 / 5040.0 +
                                       b2 * (1.0 / 362880.0 + b2 * (-1.0 / 39916800.0))))));
  cos_b = 1.0 + b2 * (-1.0 / 2.0 +
                      b2 * (1.0 / 24.0 +
                            b2 * (-1.0 / 720.0 +
                                  b2 * (1.0 / 40320.0 +
                                        b2 * (-1.0 / 3628800.0 + b2 * (1.0 / 479001600.0))))));
}

AugParticleFilter::AugParticleFilter(const PfConfig& cfg, const AugModel& model,
                                     const DrErrorModel& dr, std::uint64_t seed, AugKernel kernel)
    : cfg_(cfg),
      kernel_(kernel),
      model_(model),
      dr_(dr),
      dim_(model.dim()),
      rng_(seed),
      normals_(stream_seed(seed, "pf_aug/normals")) {
  if (cfg_.particles < 1) throw std::invalid_argument("pf_aug: particles must be >= 1");
}

void AugParticleFilter::allocate(std::size_t n) {
  n_ = n;
  st_.assign(static_cast<std::size_t>(dim_) * n, 0.0);
  w_.assign(n, 1.0 / static_cast<double>(n));
  cache_valid_ = false;
}

void AugParticleFilter::draw_extras_from_prior() {
  const AugVector x0 = model_.initial(Eigen::Vector2d::Zero());
  const AugMatrix p0 = model_.initial_covariance(0.0);
  noise_.resize(n_);
  for (int k = 2; k < dim_; ++k) {
    normals_.fill(noise_.data(), n_);
    const double sigma = std::sqrt(p0(k, k));
    double* c = col(k);
    for (std::size_t i = 0; i < n_; ++i) c[i] = x0(k) + sigma * noise_[i];
  }
}

void AugParticleFilter::init_disc(const Eigen::Vector2d& center_m, double radius_m) {
  allocate(static_cast<std::size_t>(cfg_.particles));
  double* x = col(0);
  double* y = col(1);
  for (std::size_t i = 0; i < n_; ++i) {
    // Uniform in the disc by rejection from the square (no sin or cos).
    double u = 0.0, v = 0.0;
    do {
      u = 2.0 * rng_.uniform() - 1.0;
      v = 2.0 * rng_.uniform() - 1.0;
    } while (!(u * u + v * v < 1.0));
    x[i] = center_m.x() + radius_m * u;
    y[i] = center_m.y() + radius_m * v;
  }
  draw_extras_from_prior();
}

void AugParticleFilter::init_ring(const RangeObs& obs, double z_m) {
  // The true slant range is k times the measured one; the ring is placed at the prior k and
  // widened by the prior's sigma of k as well as by the range's.
  const double k0 = model_.has(AugState::kRangeScale) ? model_.config().range_scale.initial : 1.0;
  const double sk = model_.has(AugState::kRangeScale) ? model_.config().range_scale.sigma : 0.0;
  const double slant = k0 * obs.range_m;
  const double dz = z_m - obs.beacon_m.z();
  const double horizontal = std::sqrt(std::max(slant * slant - dz * dz, 0.0));
  const double scale = slant / std::max(horizontal, 0.1 * slant + 1e-9);
  const double sigma = std::sqrt(k0 * k0 * obs.sigma_m * obs.sigma_m + sk * sk * obs.range_m * obs.range_m);
  const double width = cfg_.ring_width_m > 0.0 ? cfg_.ring_width_m : 6.0 * sigma * scale;
  const double r_in = std::max(horizontal - 0.5 * width, 0.0);
  const double r_out = horizontal + 0.5 * width;
  allocate(static_cast<std::size_t>(cfg_.particles));
  double* x = col(0);
  double* y = col(1);
  for (std::size_t i = 0; i < n_; ++i) {
    const double r = std::sqrt(r_in * r_in + (r_out * r_out - r_in * r_in) * rng_.uniform());
    double u = 0.0, v = 0.0, q = 0.0;
    do {
      u = 2.0 * rng_.uniform() - 1.0;
      v = 2.0 * rng_.uniform() - 1.0;
      q = u * u + v * v;
    } while (!(q < 1.0 && q > 1e-12));
    const double s = r / std::sqrt(q);
    x[i] = obs.beacon_m.x() + s * u;
    y[i] = obs.beacon_m.y() + s * v;
  }
  draw_extras_from_prior();
}

void AugParticleFilter::init_gaussian(const AugVector& mean, const AugMatrix& cov) {
  if (mean.size() != dim_ || cov.rows() != dim_ || cov.cols() != dim_)
    throw std::invalid_argument("pf_aug: init_gaussian: wrong dimension");
  allocate(static_cast<std::size_t>(cfg_.particles));
  const AugMatrix l = cholesky_semidefinite(cov);
  const std::size_t d = static_cast<std::size_t>(dim_);
  noise_.resize(d * kBlock);
  for (std::size_t b = 0; b < n_; b += kBlock) {
    const std::size_t len = std::min(kBlock, n_ - b);
    normals_.fill(noise_.data(), d * len);
    for (int k = 0; k < dim_; ++k) {
      double* c = col(k) + b;
      for (std::size_t i = 0; i < len; ++i) {
        double v = mean(k);
        for (int j = 0; j <= k; ++j) v += l(k, j) * noise_[static_cast<std::size_t>(j) * len + i];
        c[i] = v;
      }
    }
  }
}

bool AugParticleFilter::predict(const Displacement& d) {
  if (!d.d_m.allFinite() || !d.white_m2.allFinite() || !d.jac_bias.allFinite() ||
      !std::isfinite(d.dt_s) || d.dt_s < 0.0 || !std::isfinite(d.water_dt_s))
    return false;
  if (n_ == 0) return true;
  // The mean alone (the full moments only when already cached): the covariance is not needed.
  AugVector mean = AugVector::Zero(dim_);
  if (cache_valid_) {
    mean = cache_.mean;
  } else {
    for (int k = 0; k < dim_; ++k) {
      const double* c = col(k);
      double s = 0.0;
      for (std::size_t i = 0; i < n_; ++i) s += w_[i] * c[i];
      mean(k) = s;
    }
  }
  const AugMatrix q = model_.process_noise(mean, d, dr_);
  const double a = std::max(q(0, 0), 0.0);
  const double l11 = std::sqrt(a);
  const double l21 = l11 > 0.0 ? q(1, 0) / l11 : 0.0;
  const double l22 = std::sqrt(std::max(q(1, 1) - l21 * l21, 0.0));

  static const double kZero = 0.0;
  auto column = [&](AugState s) {
    const int k = model_.index(s);
    return k >= 0 ? Column{col(k), 1} : Column{&kZero, 0};
  };
  const Column bv = column(AugState::kSpeedBias), sc = column(AugState::kSpeedScale),
               hb = column(AugState::kHeadingBias), cn = column(AugState::kCurrentN),
               ce = column(AugState::kCurrentE);
  // The states with a random walk, and its sigma over the interval.
  std::vector<std::pair<int, double>> walks;
  for (int k = 2; k < dim_; ++k) {
    const double rw2 = q(k, k);
    if (rw2 > 0.0) walks.emplace_back(k, std::sqrt(rw2));
  }
  const std::size_t per = 2 + walks.size();
  const double dx = d.d_m.x(), dy = d.d_m.y(), ux = d.jac_bias(0, 0), uy = d.jac_bias(1, 0);
  const double dt = d.water_dt_s;  // the current moves the AUV unseen only through the water
  double* x = col(0);
  double* y = col(1);
  noise_.resize(per * kBlock);
  for (std::size_t b = 0; b < n_; b += kBlock) {
    const std::size_t len = std::min(kBlock, n_ - b);
    normals_.fill(noise_.data(), per * len);
    const double* n1 = noise_.data();
    const double* n2 = n1 + len;
    for (std::size_t j = 0; j < len; ++j) {
      const std::size_t i = b + j;
      const double v = bv.at(i);
      const double gx = dx - v * ux, gy = dy - v * uy;
      double sb = 0.0, cb = 1.0;
      small_angle_sin_cos(hb.at(i), sb, cb);
      const double inv = 1.0 / (1.0 + sc.at(i));
      // R(-b) g / (1 + s) + c dt_water, as AugModel::displacement.
      x[i] += (cb * gx + sb * gy) * inv + dt * cn.at(i) + l11 * n1[j];
      y[i] += (-sb * gx + cb * gy) * inv + dt * ce.at(i) + l21 * n1[j] + l22 * n2[j];
    }
    for (std::size_t w = 0; w < walks.size(); ++w) {
      double* c = col(walks[w].first) + b;
      const double sigma = walks[w].second;
      const double* nz = noise_.data() + (2 + w) * len;
      for (std::size_t j = 0; j < len; ++j) c[j] += sigma * nz[j];
    }
  }
  cache_valid_ = false;
  return true;
}

UpdateResult AugParticleFilter::correct(const RangeObs& obs, double z_m) {
  UpdateResult r;
  if (!std::isfinite(obs.range_m) || !(obs.sigma_m > 0.0) || !std::isfinite(obs.sigma_m) ||
      !std::isfinite(z_m) || !obs.beacon_m.allFinite() || n_ == 0) {
    r.reason = n_ == 0 ? "uninitialised" : "invalid";
    return r;
  }
  const double sigma = std::max(obs.sigma_m, cfg_.sigma_floor_m);
  const double half_inv_var = 0.5 / (sigma * sigma);
  const double dz = z_m - obs.beacon_m.z();
  const double dz2 = dz * dz, bx = obs.beacon_m.x(), by = obs.beacon_m.y(), range = obs.range_m;
  // The outlier density relative to the Gaussian's peak, as the paper PF's mixture.
  const double c = cfg_.outlier_prob > 0.0 ? cfg_.outlier_prob / (1.0 - cfg_.outlier_prob) * sigma *
                                                 std::sqrt(2.0 * kPi) / cfg_.outlier_span_m
                                           : 0.0;
  static const double kOne = 1.0;
  const int ik = model_.index(AugState::kRangeScale);
  const Column k = ik >= 0 ? Column{col(ik), 1} : Column{&kOne, 0};
  const double* x = col(0);
  const double* y = col(1);
  ll_.resize(n_);
  double lmax = -HUGE_VAL, mx = 0.0, my = 0.0, mk = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const double ex = x[i] - bx, ey = y[i] - by;
    const double e = range - std::sqrt(ex * ex + ey * ey + dz2) / k.at(i);
    ll_[i] = -e * e * half_inv_var;
    lmax = std::max(lmax, ll_[i]);
    mx += w_[i] * x[i];
    my += w_[i] * y[i];
    mk += w_[i] * k.at(i);
  }
  r.innovation_m = range - expected_range({mx, my}, z_m, obs.beacon_m) / mk;
  // Without the mixture, the likelihood relative to its best value (no underflow); with it,
  // absolute (the uniform floor c is relative to the Gaussian's peak).
  const double shift = c > 0.0 ? 0.0 : lmax;
  double sum = 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    w_[i] *= detail::exp_nonpositive(ll_[i] - shift) + c;
    sum += w_[i];
  }
  if (!(sum > 1e-280) || !std::isfinite(sum)) {
    // The prior weights are ~0 wherever the likelihood is not: restart from the likelihood.
    ++collapses_;
    sum = 0.0;
    for (std::size_t i = 0; i < n_; ++i) {
      w_[i] = detail::exp_nonpositive(ll_[i] - lmax) + c;
      sum += w_[i];
    }
  }
  double s2 = 0.0;
  const double inv = 1.0 / sum;
  for (std::size_t i = 0; i < n_; ++i) {
    w_[i] *= inv;
    s2 += w_[i] * w_[i];
  }
  cache_valid_ = false;
  r.n_eff = 1.0 / s2;  // eq. (9)
  if (r.n_eff < cfg_.resample_threshold * static_cast<double>(n_)) {
    resample();
    r.resampled = true;
    r.n_eff = static_cast<double>(n_);
  }
  r.accepted = true;
  return r;
}

void AugParticleFilter::resample() {
  if (n_ == 0) return;
  // The kernel's mean and covariance: those of the weighted cloud before resampling.
  const Moments m = moments();
  double sum = 0.0;
  for (double w : w_) sum += w;
  ends_.resize(n_);
  kernels::systematic_ends(w_.data(), n_, static_cast<double>(n_) / sum, rng_.uniform(),
                           ends_.data());
  tmp_.resize(st_.size());
  for (int k = 0; k < dim_; ++k) {
    const double* src = col(k);
    double* dst = tmp_.data() + static_cast<std::size_t>(k) * n_;
    std::size_t begin = 0;
    for (std::size_t j = 0; j < n_; ++j) {
      const auto end = static_cast<std::size_t>(ends_[j]);
      for (std::size_t i = begin; i < end; ++i) dst[i] = src[j];
      begin = end;
    }
  }
  st_.swap(tmp_);
  std::fill(w_.begin(), w_.end(), 1.0 / static_cast<double>(n_));
  ++resamples_;

  // Silverman's bandwidth for d dimensions, h^2 = (4 / (N (d + 2)))^(2 / (d + 4)), by rng.hpp's
  // log and exp (glibc's pow depends on the CPU).
  const double d = static_cast<double>(dim_);
  const double base = 4.0 / (static_cast<double>(n_) * (d + 2.0));
  double h2 = cfg_.jitter_scale * cfg_.jitter_scale *
              (base >= 1.0 ? 1.0 : detail::exp_nonpositive(2.0 * detail::log_unit(base) / (d + 4.0)));
  if (cfg_.jitter_max_m > 0.0) {  // cap the largest position sigma of the kernel
    const Eigen::Matrix2d pp = m.cov.topLeftCorner<2, 2>();
    const double tr = pp.trace(), det = pp.determinant();
    const double lmax = h2 * (0.5 * tr + std::sqrt(std::max(0.25 * tr * tr - det, 0.0)));
    const double cap2 = cfg_.jitter_max_m * cfg_.jitter_max_m;
    if (lmax > cap2) h2 *= cap2 / lmax;
  }
  h2 = std::min(h2, 1.0);
  if (!(h2 > 0.0) || kernel_ == AugKernel::kNone) {
    cache_valid_ = false;
    return;
  }
  const double a = kernel_ == AugKernel::kShrunk ? std::sqrt(1.0 - h2) : 1.0;
  const AugMatrix l = cholesky_semidefinite(h2 * m.cov);
  const std::size_t dd = static_cast<std::size_t>(dim_);
  noise_.resize(dd * kBlock);
  for (std::size_t b = 0; b < n_; b += kBlock) {
    const std::size_t len = std::min(kBlock, n_ - b);
    normals_.fill(noise_.data(), dd * len);
    for (int k = 0; k < dim_; ++k) {
      double* c = col(k) + b;
      const double mk = m.mean(k);
      for (std::size_t i = 0; i < len; ++i) {
        double v = mk + a * (c[i] - mk);
        for (int j = 0; j <= k; ++j) v += l(k, j) * noise_[static_cast<std::size_t>(j) * len + i];
        c[i] = v;
      }
    }
  }
  cache_valid_ = false;
}

const AugParticleFilter::Moments& AugParticleFilter::moments() const {
  if (cache_valid_) return cache_;
  cache_.mean = AugVector::Zero(dim_);
  cache_.cov = AugMatrix::Zero(dim_, dim_);
  cache_.n_eff = 0.0;
  if (n_ == 0) return cache_;
  double s2 = 0.0;
  for (std::size_t i = 0; i < n_; ++i) s2 += w_[i] * w_[i];
  cache_.n_eff = 1.0 / s2;
  for (int k = 0; k < dim_; ++k) {
    const double* c = col(k);
    double s = 0.0;
    for (std::size_t i = 0; i < n_; ++i) s += w_[i] * c[i];
    cache_.mean(k) = s;
  }
  // Centred second pass: accurate far from the origin.
  for (int k = 0; k < dim_; ++k) {
    const double* ck = col(k);
    const double mk = cache_.mean(k);
    for (int j = 0; j <= k; ++j) {
      const double* cj = col(j);
      const double mj = cache_.mean(j);
      double s = 0.0;
      for (std::size_t i = 0; i < n_; ++i) s += w_[i] * (ck[i] - mk) * (cj[i] - mj);
      cache_.cov(k, j) = cache_.cov(j, k) = s;
    }
  }
  cache_valid_ = true;
  return cache_;
}

}  // namespace sbnav::estimator
