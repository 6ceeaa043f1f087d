#include "pf_kernels.hpp"

#include <emmintrin.h>

#include <cmath>
#include <cstdint>

#include "sbnav/common/rng.hpp"

namespace sbnav::estimator::kernels {
namespace {

inline double hsum(__m128d v) { return _mm_cvtsd_f64(_mm_add_sd(v, _mm_unpackhi_pd(v, v))); }

/// ll = -(range - sqrt(ex^2 + ey^2 + dz^2))^2 / (2 sigma^2), the same order of operations as
/// the scalar formula.
inline __m128d log_likelihood2(__m128d px, __m128d py, const RangeLikelihood& m) {
  const __m128d ex = _mm_sub_pd(px, _mm_set1_pd(m.bx_m));
  const __m128d ey = _mm_sub_pd(py, _mm_set1_pd(m.by_m));
  const __m128d d2 =
      _mm_add_pd(_mm_add_pd(_mm_mul_pd(ex, ex), _mm_mul_pd(ey, ey)), _mm_set1_pd(m.dz2_m2));
  const __m128d e = _mm_sub_pd(_mm_set1_pd(m.range_m), _mm_sqrt_pd(d2));
  return _mm_mul_pd(_mm_mul_pd(_mm_xor_pd(e, _mm_set1_pd(-0.0)), e), _mm_set1_pd(m.half_inv_var));
}

/// Running sums of weigh(), two lanes each (lane sums are added once at the end).
struct Sums2 {
  __m128d pdx = _mm_setzero_pd(), pdy = _mm_setzero_pd(), s = _mm_setzero_pd(),
          s2 = _mm_setzero_pd();
  /// Adds two particles at (rx, ry) from the origin with prior weights wp to the prior mean.
  void add_prior(__m128d rx, __m128d ry, __m128d wp) {
    pdx = _mm_add_pd(pdx, _mm_mul_pd(wp, rx));
    pdy = _mm_add_pd(pdy, _mm_mul_pd(wp, ry));
  }
  /// Adds their new weights wp * lik to the sums for eq. (9); returns them.
  __m128d add(__m128d wp, __m128d lik) {
    const __m128d w = _mm_mul_pd(wp, lik);
    s = _mm_add_pd(s, w);
    s2 = _mm_add_pd(s2, _mm_mul_pd(w, w));
    return w;
  }
};

/// weigh() works through blocks of this many particles, in two loops per block (see there).
constexpr std::size_t kWeighBlock = 256;

/// The systematic pointers (u0 + i) / n, i = 0..n-1, as ends: end_j = the number of pointers
/// strictly below particle j's cumulative weight C_j. Pointer i is below C_j iff
/// i < C_j n - u0, so end_j = ceil(C_j f - u0) clamped to [0, n], with f = n / sum(w); the
/// last particle takes whatever rounding left (end = n). The ends never decrease: C_j never
/// does (sums of non-negative weights, every rounding monotonic), nor anything after it.
///
/// C_j is summed in groups of four, (w0, w0 + w1) and (w2 + s, (w2 + w3) + s) with s = w0 + w1,
/// then the running total added: the loop-carried chain is one addition per four particles.
class Ends {
 public:
  Ends(std::size_t n, double f, double u0)
      : vf_(_mm_set1_pd(f)), vu0_(_mm_set1_pd(u0)), top_(_mm_set1_pd(static_cast<double>(n))) {}

  /// The ends of the next four particles, weights w01 = (w0, w1) and w23 = (w2, w3).
  void group(__m128d w01, __m128d w23, std::int32_t* end) {
    const __m128d zero = _mm_setzero_pd();
    const __m128d p01 = _mm_add_pd(w01, _mm_unpacklo_pd(zero, w01));
    const __m128d p23 =
        _mm_add_pd(_mm_add_pd(w23, _mm_unpacklo_pd(zero, w23)), _mm_unpackhi_pd(p01, p01));
    const __m128d c23 = _mm_add_pd(base_, p23);
    _mm_store_si128(reinterpret_cast<__m128i*>(end),
                    _mm_unpacklo_epi64(ends2(_mm_add_pd(base_, p01)), ends2(c23)));
    base_ = _mm_unpackhi_pd(c23, c23);
  }

  /// The end of the next particle alone (weight wj).
  std::size_t single(double wj) {
    base_ = _mm_add_sd(base_, _mm_set_sd(wj));
    return static_cast<std::size_t>(_mm_cvtsi128_si32(ends2(base_)));
  }

 private:
  // ceil(clamp(c f - u0, 0, n)) on both lanes (SSE2 has no ceil: truncate, add 1 if below).
  __m128i ends2(__m128d c) const {
    const __m128d t =
        _mm_min_pd(_mm_max_pd(_mm_sub_pd(_mm_mul_pd(c, vf_), vu0_), _mm_setzero_pd()), top_);
    const __m128d fl = _mm_cvtepi32_pd(_mm_cvttpd_epi32(t));
    return _mm_cvttpd_epi32(_mm_add_pd(fl, _mm_and_pd(_mm_cmplt_pd(fl, t), _mm_set1_pd(1.0))));
  }

  __m128d vf_, vu0_, top_;
  __m128d base_ = _mm_setzero_pd();  ///< running total (both lanes)
};

}  // namespace

double exp_nonpositive(double x) { return detail::exp_nonpositive(x); }

void propagate(double* x, double* y, std::size_t n, const double* n1, const double* n2, double dx,
               double dy, double l11, double l21, double l22) {
  for (std::size_t i = 0; i < n; ++i) {
    x[i] += dx + l11 * n1[i];
    y[i] += dy + l21 * n1[i] + l22 * n2[i];
  }
}

namespace {

template <bool kUniformPrior, bool kMixture>
WeighSums weigh_impl(const double* x, const double* y, const double* w_prior, double prior_scale,
                     double* w_out, std::size_t n, const RangeLikelihood& m, double x0, double y0) {
  // Two loops per block, not one: the slant range (sqrt) and exp() make one particle's chain of
  // dependent operations ~100 cycles long, longer than the CPU can overlap across iterations
  // of one big loop body; two short loop bodies through an L1-resident buffer keep it busy.
  // The prior mean is summed in the first loop, the new weights in the second; their mean and
  // covariance are left to whoever reads the cloud next (resampling, or update_moments()).
  Sums2 acc;
  const __m128d vx0 = _mm_set1_pd(x0), vy0 = _mm_set1_pd(y0), scale = _mm_set1_pd(prior_scale);
  const __m128d c = _mm_set1_pd(m.c);
  alignas(16) double ll[kWeighBlock];
  for (std::size_t b = 0; b < n; b += kWeighBlock) {
    const std::size_t len = n - b < kWeighBlock ? n - b : kWeighBlock;
    const double *bx = x + b, *by = y + b;
    const std::size_t pairs = len / 2 * 2;
    for (std::size_t i = 0; i < pairs; i += 2) {
      const __m128d px = _mm_loadu_pd(bx + i), py = _mm_loadu_pd(by + i);
      _mm_store_pd(ll + i, log_likelihood2(px, py, m));
      acc.add_prior(_mm_sub_pd(px, vx0), _mm_sub_pd(py, vy0),
                    kUniformPrior ? scale : _mm_mul_pd(_mm_loadu_pd(w_prior + b + i), scale));
    }
    for (std::size_t i = 0; i < pairs; i += 2) {
      const __m128d wp = kUniformPrior ? scale : _mm_mul_pd(_mm_loadu_pd(w_prior + b + i), scale);
      __m128d lik = detail::exp_nonpositive2(_mm_load_pd(ll + i));
      if (kMixture) lik = _mm_add_pd(lik, c);
      _mm_storeu_pd(w_out + b + i, acc.add(wp, lik));
    }
    if (pairs < len) {  // odd n: the last particle in lane 0, lane 1 with prior weight 0
      const std::size_t i = pairs;
      const __m128d px = _mm_set_sd(bx[i]), py = _mm_set_sd(by[i]);
      const __m128d wp = _mm_set_sd(kUniformPrior ? prior_scale : w_prior[b + i] * prior_scale);
      const __m128d rx = _mm_sub_pd(px, vx0), ry = _mm_sub_pd(py, vy0);
      acc.add_prior(rx, ry, wp);
      __m128d lik = detail::exp_nonpositive2(log_likelihood2(px, py, m));
      if (kMixture) lik = _mm_add_pd(lik, c);
      _mm_store_sd(w_out + b + i, acc.add(wp, lik));
    }
  }
  WeighSums r;
  r.prior_dx = hsum(acc.pdx);
  r.prior_dy = hsum(acc.pdy);
  r.s = hsum(acc.s);
  r.s2 = hsum(acc.s2);
  return r;
}

}  // namespace

WeighSums weigh(const double* x, const double* y, const double* w_prior, double prior_scale,
                double* w_out, std::size_t n, const RangeLikelihood& m, double x0, double y0) {
  const bool mixture = m.c != 0.0;
  if (!w_prior)
    return mixture ? weigh_impl<true, true>(x, y, w_prior, prior_scale, w_out, n, m, x0, y0)
                   : weigh_impl<true, false>(x, y, w_prior, prior_scale, w_out, n, m, x0, y0);
  return mixture ? weigh_impl<false, true>(x, y, w_prior, prior_scale, w_out, n, m, x0, y0)
                 : weigh_impl<false, false>(x, y, w_prior, prior_scale, w_out, n, m, x0, y0);
}

double log_likelihood(const double* x, const double* y, double* ll, std::size_t n,
                      const RangeLikelihood& m) {
  double lmax = -HUGE_VAL;
  for (std::size_t i = 0; i < n; ++i) {
    ll[i] = _mm_cvtsd_f64(log_likelihood2(_mm_set_sd(x[i]), _mm_set_sd(y[i]), m));
    lmax = ll[i] > lmax ? ll[i] : lmax;
  }
  return lmax;
}

double apply_likelihood(double* ll, double* w, std::size_t n, double shift, double c) {
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    ll[i] = exp_nonpositive(ll[i] - shift) + c;
    w[i] *= ll[i];
    sum += w[i];
  }
  return sum;
}

CloudSums systematic_copy(const double* w, std::size_t n, double f, double u0, const double* x,
                          const double* y, double* out_x, double* out_y, double x0, double y0) {
  // Particle j's copies go to out[begin, end). Most particles get 0 to 4 copies: write four
  // unconditionally (no branch on the count to mispredict). Copies past `end` are overwritten
  // by the particles after j, because each of them writes its own four from where j ended,
  // and the owner of a slot always writes it after anyone who spilled into it.
  // The loop is bound by integer work and stores, so it also sums the moments of the cloud it
  // reads: the floating-point units have time here, not in weigh().
  Ends ends(n, f, u0);
  std::size_t begin = 0;
  const std::size_t last_fast = n >= 4 ? n - 4 : 0;  // begin <= last_fast: four slots fit
  const bool fits = n >= 4;
  auto put = [&](std::size_t end, __m128d vx, __m128d vy) {  // vx = (x_j, x_j), vy likewise
    if (end - begin <= 4 && begin <= last_fast && fits) {
      _mm_storeu_pd(out_x + begin, vx);
      _mm_storeu_pd(out_x + begin + 2, vx);
      _mm_storeu_pd(out_y + begin, vy);
      _mm_storeu_pd(out_y + begin + 2, vy);
    } else {
      for (std::size_t k = begin; k < end; ++k) {
        _mm_store_sd(out_x + k, vx);
        _mm_store_sd(out_y + k, vy);
      }
    }
    begin = end;
  };
  const __m128d vx0 = _mm_set1_pd(x0), vy0 = _mm_set1_pd(y0);
  __m128d sx = _mm_setzero_pd(), sy = sx, sxx = sx, sxy = sx, syy = sx;
  auto moments = [&](__m128d vw, __m128d vx, __m128d vy) {
    const __m128d rx = _mm_sub_pd(vx, vx0), ry = _mm_sub_pd(vy, vy0);
    const __m128d wx = _mm_mul_pd(vw, rx), wy = _mm_mul_pd(vw, ry);
    sx = _mm_add_pd(sx, wx);
    sy = _mm_add_pd(sy, wy);
    sxx = _mm_add_pd(sxx, _mm_mul_pd(wx, rx));
    sxy = _mm_add_pd(sxy, _mm_mul_pd(wx, ry));
    syy = _mm_add_pd(syy, _mm_mul_pd(wy, ry));
  };
  std::size_t j = 0;
  for (; j + 4 < n; j += 4) {
    const __m128d w01 = _mm_loadu_pd(w + j), w23 = _mm_loadu_pd(w + j + 2);
    const __m128d x01 = _mm_loadu_pd(x + j), x23 = _mm_loadu_pd(x + j + 2);
    const __m128d y01 = _mm_loadu_pd(y + j), y23 = _mm_loadu_pd(y + j + 2);
    alignas(16) std::int32_t end[4];
    ends.group(w01, w23, end);
    moments(w01, x01, y01);
    moments(w23, x23, y23);
    put(static_cast<std::size_t>(end[0]), _mm_unpacklo_pd(x01, x01), _mm_unpacklo_pd(y01, y01));
    put(static_cast<std::size_t>(end[1]), _mm_unpackhi_pd(x01, x01), _mm_unpackhi_pd(y01, y01));
    put(static_cast<std::size_t>(end[2]), _mm_unpacklo_pd(x23, x23), _mm_unpacklo_pd(y23, y23));
    put(static_cast<std::size_t>(end[3]), _mm_unpackhi_pd(x23, x23), _mm_unpackhi_pd(y23, y23));
  }
  for (; j < n; ++j) {  // the last one to four particles, the last of all taking the rest
    const __m128d vx = _mm_set1_pd(x[j]), vy = _mm_set1_pd(y[j]);
    moments(_mm_set_sd(w[j]), vx, vy);  // lane 1 weight 0
    put(j + 1 < n ? ends.single(w[j]) : n, vx, vy);
  }
  return {hsum(sx), hsum(sy), hsum(sxx), hsum(sxy), hsum(syy)};
}

void systematic_ends(const double* w, std::size_t n, double f, double u0, int* end) {
  // The same ends as systematic_copy() (same Ends, same grouping).
  Ends ends(n, f, u0);
  std::size_t j = 0;
  for (; j + 4 < n; j += 4) {
    alignas(16) std::int32_t e[4];
    ends.group(_mm_loadu_pd(w + j), _mm_loadu_pd(w + j + 2), e);
    for (int k = 0; k < 4; ++k) end[j + k] = e[k];
  }
  for (; j < n; ++j) end[j] = j + 1 < n ? static_cast<int>(ends.single(w[j])) : static_cast<int>(n);
}

}  // namespace sbnav::estimator::kernels
