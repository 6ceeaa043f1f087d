#pragma once
/// @file
/// The beacon's recent positions (from GnssFix, local NED) and their value at an instant:
/// linear interpolation between the two fixes around it, or linear extrapolation from the last
/// two fixes up to `max_extrapolation_ns` beyond the newest (flagged), nothing further out.

#include <cstdint>
#include <deque>
#include <optional>

namespace sbnav::drivers::evologics {

struct Fix {
  std::int64_t stamp_ns = 0;
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;        ///< depth of the transducer, positive down
  double sigma_h_m = 0.0;  ///< horizontal 1-sigma
  bool differential = false;
};

struct PositionAt {
  Fix fix;
  bool extrapolated = false;
};

class PositionHistory {
 public:
  explicit PositionHistory(std::size_t capacity = 256,
                           std::int64_t max_extrapolation_ns = 2'000'000'000)
      : capacity_(capacity), max_extrapolation_ns_(max_extrapolation_ns) {}

  /// Adds a fix; false (not stored) when not newer than the last one.
  bool add(const Fix& f) {
    if (!fixes_.empty() && f.stamp_ns <= fixes_.back().stamp_ns) return false;
    fixes_.push_back(f);
    while (fixes_.size() > capacity_) fixes_.pop_front();
    return true;
  }

  std::optional<PositionAt> at(std::int64_t t_ns) const {
    if (fixes_.empty() || t_ns < fixes_.front().stamp_ns) return std::nullopt;
    if (fixes_.size() == 1) {
      if (t_ns - fixes_.back().stamp_ns > max_extrapolation_ns_) return std::nullopt;
      PositionAt p{fixes_.back(), t_ns != fixes_.back().stamp_ns};
      p.fix.stamp_ns = t_ns;
      return p;
    }
    std::size_t i = 1;
    while (i + 1 < fixes_.size() && fixes_[i].stamp_ns < t_ns) ++i;
    const Fix& a = fixes_[i - 1];
    const Fix& b = fixes_[i];
    const bool beyond = t_ns > b.stamp_ns;
    if (beyond && t_ns - b.stamp_ns > max_extrapolation_ns_) return std::nullopt;
    const double w =
        static_cast<double>(t_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
    PositionAt p;
    p.fix.stamp_ns = t_ns;
    p.fix.x_m = a.x_m + w * (b.x_m - a.x_m);
    p.fix.y_m = a.y_m + w * (b.y_m - a.y_m);
    p.fix.z_m = a.z_m + w * (b.z_m - a.z_m);
    p.fix.sigma_h_m = a.sigma_h_m > b.sigma_h_m ? a.sigma_h_m : b.sigma_h_m;
    p.fix.differential = a.differential && b.differential;
    p.extrapolated = beyond;
    return p;
  }

  std::size_t size() const { return fixes_.size(); }

 private:
  std::size_t capacity_;
  std::int64_t max_extrapolation_ns_;
  std::deque<Fix> fixes_;
};

}  // namespace sbnav::drivers::evologics
