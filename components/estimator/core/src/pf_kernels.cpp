#include "pf_kernels.hpp"

#include <cmath>

namespace sbnav::est::kernels {

RangeTerms range_log_likelihood(const double* x, const double* y, const double* w, double* ll,
                                std::size_t n, double bx, double by, double dz2, double range_m,
                                double half_inv_var) {
  double lmax = -1e300, mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double ex = x[i] - bx, ey = y[i] - by;
    const double e = range_m - std::sqrt(ex * ex + ey * ey + dz2);
    const double l = -e * e * half_inv_var;
    ll[i] = l;
    lmax = l > lmax ? l : lmax;
    mx += w[i] * x[i];
    my += w[i] * y[i];
  }
  return {lmax, mx, my};
}

double apply_likelihood(double* ll, double* w, std::size_t n, double shift, double c) {
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double lik = std::exp(ll[i] - shift) + c;
    ll[i] = lik;
    w[i] *= lik;
    sum += w[i];
  }
  return sum;
}

}  // namespace sbnav::est::kernels
