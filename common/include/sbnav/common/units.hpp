#pragma once
/// @file
/// Constants and unit conversions. Radians inside the code; degrees only at the edges.

#include <cstdint>

namespace sbnav {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
inline constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

inline constexpr std::int64_t kNsPerS = 1'000'000'000;
inline constexpr std::int64_t kNsPerHour = 3600 * kNsPerS;
inline constexpr double ns_to_s(std::int64_t ns) { return static_cast<double>(ns) / 1e9; }

}  // namespace sbnav
