#pragma once
// Hot loops of the particle filter. Written with SSE2 intrinsics (part of x86-64 itself) or as
// plain loops GCC vectorises at that baseline, and compiled without -ffast-math: every
// operation and every summation order is fixed in the source, so one seed gives the same bits
// on every x86-64 CPU. That is also why exp() is our own (sbnav::detail::exp_nonpositive2 in
// rng.hpp): glibc's exp and its vector variant (libmvec) pick FMA or SSE4 code at run time.
//
// Callers validate every input: no NaN or infinity reaches these loops.

#include <cstddef>

namespace sbnav::estimator::kernels {

/// e^x for x <= 0 (0 below -708): the scalar twin of the weight loops' exp, for tests.
double exp_nonpositive(double x);

/// Propagation: x[i] += dx + l11 n1[i], y[i] += dy + l21 n1[i] + l22 n2[i].
void propagate(double* x, double* y, std::size_t n, const double* n1, const double* n2, double dx,
               double dy, double l11, double l21, double l22);

/// The range likelihood of one observation (eq. 6 for the predicted range).
struct RangeLikelihood {
  double bx_m = 0.0, by_m = 0.0;  ///< beacon, horizontal
  double dz2_m2 = 0.0;            ///< (AUV depth - beacon depth)^2
  double range_m = 0.0;           ///< measured slant range
  double half_inv_var = 0.0;      ///< 1 / (2 sigma^2)
  double c = 0.0;                 ///< uniform outlier density relative to the Gaussian peak
};

/// Sums of one weighting pass; positions relative to the origin (x0, y0) passed in.
struct WeighSums {
  double prior_dx = 0.0, prior_dy = 0.0;  ///< sum of wp (x - x0): the prior mean (eq. 10)
  double s = 0.0;                         ///< sum of w
  double s2 = 0.0;                        ///< sum of w^2 (eq. 9)
};

/// One pass over the cloud: wp = w_prior[i] * prior_scale (prior_scale alone when w_prior is
/// null: uniform weights), lik = exp(ll_i) + c with ll_i = -(range - slant_i)^2 / (2 sigma^2),
/// w_out[i] = wp * lik, the prior mean and the sums N_eff needs. Unnormalised (shift 0): the
/// caller checks that the sum of w is far from underflow, else redoes it with the careful path
/// below.
WeighSums weigh(const double* x, const double* y, const double* w_prior, double prior_scale,
                double* w_out, std::size_t n, const RangeLikelihood& m, double x0, double y0);

/// Careful path, step 1: ll[i] = the log-likelihood above; returns its maximum.
double log_likelihood(const double* x, const double* y, double* ll, std::size_t n,
                      const RangeLikelihood& m);

/// Careful path, step 2: ll[i] = exp(ll[i] - shift) + c (in place), w[i] *= ll[i]; returns the
/// sum of w.
double apply_likelihood(double* ll, double* w, std::size_t n, double shift, double c);

/// Weighted sums of a cloud about an origin (x0, y0), for its mean and covariance (eqs. 10,
/// 11): sx = sum w (x - x0), sxx = sum w (x - x0)^2, sxy = sum w (x - x0) (y - y0), ...
struct CloudSums {
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0;
};

/// Systematic resampling (one offset u0 in [0, 1), pointers (u0 + i) / n): out[k] = in[j] for
/// the j whose cumulative weight interval holds pointer k. `f` is n / (sum of w); w need not
/// be normalised. Copies x and y together in one pass, and returns the moments of the cloud it
/// read (unnormalised, like w).
CloudSums systematic_copy(const double* w, std::size_t n, double f, double u0, const double* x,
                          const double* y, double* out_x, double* out_y, double x0, double y0);

/// The same pointers, as ends: end[j] = how many pointers lie below particle j's cumulative
/// weight (particle j gets end[j] - end[j - 1] copies; end[n - 1] = n).
void systematic_ends(const double* w, std::size_t n, double f, double u0, int* end);

}  // namespace sbnav::estimator::kernels
