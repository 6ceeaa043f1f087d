/// @file
/// Nice tick steps and their labels, and metres as text.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "canvas.hpp"

namespace sbnav::render::detail {
double nice_step(double raw) {
  if (!(raw > 0.0) || !std::isfinite(raw)) return 1.0;
  const double e = std::floor(std::log10(raw));
  const double base = std::pow(10.0, e);
  const double f = raw / base;
  for (double m : {1.0, 2.0, 5.0}) {
    if (f <= m * (1.0 + 1e-9)) return m * base;
  }
  return 10.0 * base;
}

double nice_floor(double raw) {
  if (!(raw > 0.0) || !std::isfinite(raw)) return 1.0;
  const double e = std::floor(std::log10(raw));
  const double base = std::pow(10.0, e);
  const double f = raw / base;
  for (double m : {5.0, 2.0, 1.0}) {
    if (f >= m * (1.0 - 1e-9)) return m * base;
  }
  return base;
}

std::vector<double> ticks(double lo, double hi, double step) {
  std::vector<double> out;
  if (!(step > 0.0) || !std::isfinite(lo) || !std::isfinite(hi) || hi < lo) return out;
  const double k0 = std::ceil(lo / step - 1e-9);
  const double k1 = std::floor(hi / step + 1e-9);
  if (k1 - k0 > 1000.0) return out;
  for (double k = k0; k <= k1; k += 1.0) out.push_back(k * step);
  return out;
}

std::string tick_label(double v, double step) {
  int decimals = 0;
  if (step < 1.0) decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  decimals = std::clamp(decimals, 0, 9);
  if (std::fabs(v) < step * 1e-6) v = 0.0;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);
  return s;
}

std::string format_metres(double v_m) {
  if (!std::isfinite(v_m)) return "n/a";
  char buf[64];
  const double a = std::fabs(v_m);
  if (a < 1.0) {
    std::snprintf(buf, sizeof buf, "%.2f m", v_m);
  } else if (a < 10000.0) {
    std::snprintf(buf, sizeof buf, "%.1f m", v_m);
  } else {
    std::snprintf(buf, sizeof buf, "%.2f km", v_m / 1000.0);
  }
  return buf;
}

}  // namespace sbnav::render::detail
