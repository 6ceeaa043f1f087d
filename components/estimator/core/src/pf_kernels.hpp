#pragma once
// Hot loops of the particle filter, compiled apart with -ffast-math so that GCC vectorises
// sqrt and exp (through glibc's libmvec) and the reductions. Callers validate every input:
// nothing here may see a NaN or an infinity (fast-math assumes there are none).

#include <cstddef>

namespace sbnav::est::kernels {

struct RangeTerms {
  double lmax;      // largest log-likelihood
  double mean_x_m;  // weighted mean before the update (eq. 10)
  double mean_y_m;
};

/// ll[i] = -(range - |p_i - b|)^2 / (2 sigma^2) with |p_i - b| the slant range (eq. 6).
RangeTerms range_log_likelihood(const double* x, const double* y, const double* w, double* ll,
                                std::size_t n, double bx, double by, double dz2, double range_m,
                                double half_inv_var);

/// lik[i] = exp(ll[i] - shift) + c (in place), w[i] *= lik[i]; returns the sum of w.
double apply_likelihood(double* ll, double* w, std::size_t n, double shift, double c);

}  // namespace sbnav::est::kernels
