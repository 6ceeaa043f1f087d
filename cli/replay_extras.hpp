#pragma once
// The replay's check of extra states: a recorded estimate against the replayed one.

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "sbnav/estimator/estimator.hpp"

namespace sbnav::cli {

/// How far the extra states `b` are from `a`, per state name (value and sigma alike, in the
/// state's unit), folded into `worst` (its largest so far): 0 when both are equal or both NaN,
/// infinity when a state is in one only (a state that came or went is a divergence) or only
/// one of the two is NaN.
inline void extra_divergence(const std::vector<estimator::ExtraState>& a, const std::vector<estimator::ExtraState>& b,
                             std::map<std::string, double>& worst) {
  auto diff = [](double x, double y) {
    if (std::isnan(x) && std::isnan(y)) return 0.0;
    const double d = std::fabs(x - y);
    return std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
  };
  auto find = [](const std::vector<estimator::ExtraState>& v, const std::string& name) -> const estimator::ExtraState* {
    for (const auto& s : v)
      if (s.name == name) return &s;
    return nullptr;
  };
  for (const auto* one : {&a, &b}) {
    for (const auto& s : *one) {
      const auto* x = find(a, s.name);
      const auto* y = find(b, s.name);
      const double d = x && y ? std::max(diff(x->value, y->value), diff(x->sigma, y->sigma))
                              : std::numeric_limits<double>::infinity();
      double& w = worst[s.name];
      w = std::max(w, d);
    }
  }
}

}  // namespace sbnav::cli
