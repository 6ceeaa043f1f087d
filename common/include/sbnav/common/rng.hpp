#pragma once
/// @file
/// Seeded random streams. Every random draw in sbnav comes from an `Rng` owned by the component
/// that draws; seeds are derived from the mission seed and a stream name, so the same mission and
/// seed give the same numbers bit for bit, whatever order streams are created in.
///
/// Why hand-written: the C++ standard fixes the engines but leaves the distributions
/// (std::normal_distribution) to the library, so numbers would change between libstdc++ and
/// libc++; Boost 1.74 (Debian 12) has no xoshiro engine. xoshiro256++ (Blackman & Vigna, 2019)
/// is small, fast and passes BigCrush; the normal variate uses Doornik's (2005) ziggurat
/// variant with independent bits for layer and position, which is both exact and about 3 ns.

#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

namespace sbnav {

/// splitmix64 step: used to expand one 64-bit seed into the xoshiro state.
inline std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// FNV-1a hash of a stream name, stable across platforms.
inline std::uint64_t fnv1a64(std::string_view s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// Seed of the named stream `name` under the mission seed `mission_seed`.
inline std::uint64_t stream_seed(std::uint64_t mission_seed, std::string_view name) {
  std::uint64_t x = mission_seed ^ fnv1a64(name);
  return splitmix64(x);
}

namespace detail {
struct ZigguratTables {
  static constexpr int kLayers = 128;
  static constexpr double kR = 3.442619855899;  // start of the tail
  static constexpr double kV = 9.91256303526217e-3;  // area of each layer
  std::array<double, kLayers + 1> x{};
  std::array<double, kLayers> ratio{};
  ZigguratTables() {
    double f = std::exp(-0.5 * kR * kR);
    x[0] = kV / f;
    x[1] = kR;
    x[kLayers] = 0.0;
    for (int i = 2; i < kLayers; ++i) {
      x[i] = std::sqrt(-2.0 * std::log(kV / x[i - 1] + f));
      f = std::exp(-0.5 * x[i] * x[i]);
    }
    for (int i = 0; i < kLayers; ++i) ratio[i] = x[i + 1] / x[i];
  }
};
/// Built once at start-up (an inline variable: no initialisation guard on the hot path).
inline const ZigguratTables kZiggurat{};
}  // namespace detail

/// xoshiro256++ engine with uniform and standard-normal variates.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    for (auto& w : s_) w = splitmix64(seed);
  }

  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform on [0, 1) with 53 random bits.
  // Conversions go through int64_t: x86-64 converts signed integers in one instruction.
  double uniform() {
    return static_cast<double>(static_cast<std::int64_t>(next_u64() >> 11)) * 0x1.0p-53;
  }

  /// Uniform on (0, 1]: safe for log().
  double uniform_pos() {
    return (static_cast<double>(static_cast<std::int64_t>(next_u64() >> 11)) + 1.0) * 0x1.0p-53;
  }

  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// Standard normal variate (ziggurat, 128 layers). The fast path (98.8 % of draws) is one
  /// engine step, two table reads and a compare; the rest is out of line.
  double normal() {
    const std::uint64_t r = next_u64();
    const int i = static_cast<int>(r & 0x7f);
    // Bits 11..63 as a signed 53-bit integer: u uniform on [-1, 1), independent of i.
    const double u = static_cast<double>(static_cast<std::int64_t>(r) >> 11) * 0x1.0p-52;
    if (std::fabs(u) < detail::kZiggurat.ratio[i]) return u * detail::kZiggurat.x[i];
    return normal_slow(i, u);
  }

  double normal(double mean, double sigma) { return mean + sigma * normal(); }

 private:
  [[gnu::noinline]] double normal_slow(int i, double u) {
    const auto& t = detail::kZiggurat;
    for (;;) {
      if (i == 0) return tail(u < 0.0);
      const double x = u * t.x[i];
      const double f0 = std::exp(-0.5 * (t.x[i] * t.x[i] - x * x));
      const double f1 = std::exp(-0.5 * (t.x[i + 1] * t.x[i + 1] - x * x));
      if (f1 + uniform() * (f0 - f1) < 1.0) return x;
      const std::uint64_t r = next_u64();
      i = static_cast<int>(r & 0x7f);
      u = static_cast<double>(static_cast<std::int64_t>(r) >> 11) * 0x1.0p-52;
      if (std::fabs(u) < t.ratio[i]) return u * t.x[i];
    }
  }

  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  double tail(bool negative) {
    constexpr double r = detail::ZigguratTables::kR;
    double x = 0.0;
    double y = 0.0;
    do {
      x = std::log(uniform_pos()) / r;
      y = std::log(uniform_pos());
    } while (-2.0 * y < x * x);
    return negative ? x - r : r - x;
  }

  std::array<std::uint64_t, 4> s_{};
};

}  // namespace sbnav
