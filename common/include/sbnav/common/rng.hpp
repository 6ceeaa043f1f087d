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
/// variant with independent bits for layer and position, which is both exact and about 2.6 ns.
///
/// `NormalBatch` fills buffers with normals for the particle filter (two per particle per
/// cycle, 1.7 ns each): two xoshiro256++ streams in turn, the fast path of a 256-layer
/// ziggurat for both at once in an SSE2 register, the rare rejections finished one at a time.
/// SSE2 is part of x86-64 itself and exp/log are our own (detail::), so the numbers are the
/// same on every x86-64 CPU (no runtime dispatch); a portable version of the same arithmetic
/// gives the same bits elsewhere and in the tests.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// Deterministic exp and log. glibc picks FMA, SSE4 or plain SSE2 code for exp, log, pow and
// sin/cos at run time from the CPU, and the variants may round differently: the same seed
// would not give the same bits on every x86-64 machine. These use only IEEE +, *, / and bit
// manipulation, in a fixed order, so they do (the build has no FMA: x86-64's baseline).

/// 2^(j/32), j = 0..31, correctly rounded (Python: float(Decimal(2) ** (Decimal(j) / 32)) at
/// 50 digits).
alignas(16) inline constexpr double kExp2Over32[32] = {
    0x1.0000000000000p+0, 0x1.059b0d3158574p+0, 0x1.0b5586cf9890fp+0, 0x1.11301d0125b51p+0,
    0x1.172b83c7d517bp+0, 0x1.1d4873168b9aap+0, 0x1.2387a6e756238p+0, 0x1.29e9df51fdee1p+0,
    0x1.306fe0a31b715p+0, 0x1.371a7373aa9cbp+0, 0x1.3dea64c123422p+0, 0x1.44e086061892dp+0,
    0x1.4bfdad5362a27p+0, 0x1.5342b569d4f82p+0, 0x1.5ab07dd485429p+0, 0x1.6247eb03a5585p+0,
    0x1.6a09e667f3bcdp+0, 0x1.71f75e8ec5f74p+0, 0x1.7a11473eb0187p+0, 0x1.82589994cce13p+0,
    0x1.8ace5422aa0dbp+0, 0x1.93737b0cdc5e5p+0, 0x1.9c49182a3f090p+0, 0x1.a5503b23e255dp+0,
    0x1.ae89f995ad3adp+0, 0x1.b7f76f2fb5e47p+0, 0x1.c199bdd85529cp+0, 0x1.cb720dcef9069p+0,
    0x1.d5818dcfba487p+0, 0x1.dfc97337b9b5fp+0, 0x1.ea4afa2a490dap+0, 0x1.f50765b6e4540p+0};

inline constexpr double kInvLn2Times32 = 0x1.71547652b82fep+5;  // 32 / ln 2
// ln(2) / 32 = hi + lo, hi with its low 26 bits zero: n * hi is exact for |n| < 2^26.
inline constexpr double kLn2Over32Hi = 0x1.62e42fee00000p-6;
inline constexpr double kLn2Over32Lo = 0x1.a39ef35793c76p-38;
inline constexpr double kRoundShifter = 0x1.8p52;  // x + 1.5 * 2^52 - 1.5 * 2^52 = round(x)

/// e^x for x <= 0, within 1.5 ulp; 0 for x < -708 (where e^x is below the normal range).
/// x = (32 m + j) ln2 / 32 + r with |r| <= ln2 / 64: e^x = 2^m 2^(j/32) e^r, e^r - 1 by its
/// Taylor series to r^6 (remainder < 4e-18), evaluated in Estrin's order (short dependency
/// chains), added to 1 only after the multiplication by 2^(j/32) (one rounding less).
/// exp_nonpositive2 (SSE2) does the same operations on two lanes: the same bits.
inline double exp_nonpositive(double x) {
  if (!(x >= -708.0)) return 0.0;
  const double t = x * kInvLn2Times32 + kRoundShifter;
  const double n = t - kRoundShifter;
  const double r = (x - n * kLn2Over32Hi) - n * kLn2Over32Lo;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &t, sizeof t);  // low mantissa bits: 2^51 + (32 m + j)
  const double tj = kExp2Over32[bits & 31];
  const std::uint64_t scale_bits = ((bits >> 5) + 1023) << 52;  // keeps the 11 bits of m + 1023
  double scale = 0.0;
  std::memcpy(&scale, &scale_bits, sizeof scale);
  const double r2 = r * r, r4 = r2 * r2;
  const double q = (r + r2 * (1.0 / 2.0 + r * (1.0 / 6.0))) +
                   r4 * ((1.0 / 24.0 + r * (1.0 / 120.0)) + r2 * (1.0 / 720.0));  // e^r - 1
  return (tj + tj * q) * scale;
}

#if defined(__SSE2__)
/// exp_nonpositive on both lanes.
inline __m128d exp_nonpositive2(__m128d x) {
  const __m128d lowest = _mm_set1_pd(-708.0);
  const __m128d keep = _mm_cmpge_pd(x, lowest);
  x = _mm_max_pd(x, lowest);
  const __m128d shifter = _mm_set1_pd(kRoundShifter);
  const __m128d t = _mm_add_pd(_mm_mul_pd(x, _mm_set1_pd(kInvLn2Times32)), shifter);
  const __m128d n = _mm_sub_pd(t, shifter);
  const __m128d r = _mm_sub_pd(_mm_sub_pd(x, _mm_mul_pd(n, _mm_set1_pd(kLn2Over32Hi))),
                               _mm_mul_pd(n, _mm_set1_pd(kLn2Over32Lo)));
  const __m128i bits = _mm_castpd_si128(t);
  const __m128i j = _mm_and_si128(bits, _mm_set1_epi64x(31));
  const __m128d tj = _mm_loadh_pd(_mm_load_sd(&kExp2Over32[_mm_cvtsi128_si32(j)]),
                                  &kExp2Over32[_mm_cvtsi128_si32(_mm_unpackhi_epi64(j, j))]);
  const __m128i scale =
      _mm_slli_epi64(_mm_add_epi64(_mm_srli_epi64(bits, 5), _mm_set1_epi64x(1023)), 52);
  const __m128d r2 = _mm_mul_pd(r, r), r4 = _mm_mul_pd(r2, r2);
  const __m128d lo = _mm_add_pd(
      r, _mm_mul_pd(r2, _mm_add_pd(_mm_set1_pd(1.0 / 2.0), _mm_mul_pd(r, _mm_set1_pd(1.0 / 6.0)))));
  const __m128d hi =
      _mm_add_pd(_mm_add_pd(_mm_set1_pd(1.0 / 24.0), _mm_mul_pd(r, _mm_set1_pd(1.0 / 120.0))),
                 _mm_mul_pd(r2, _mm_set1_pd(1.0 / 720.0)));
  const __m128d q = _mm_add_pd(lo, _mm_mul_pd(r4, hi));  // e^r - 1
  return _mm_and_pd(keep, _mm_mul_pd(_mm_add_pd(tj, _mm_mul_pd(tj, q)), _mm_castsi128_pd(scale)));
}
#endif

/// ln(u) for u in (0, 1], a normal double, within 2 ulp: u = 2^e m with m in
/// [sqrt(1/2), sqrt(2)), ln m = 2 atanh(s), s = (m - 1) / (m + 1), |s| < 0.172, by its series
/// to s^21 (remainder < 3e-17 relative).
inline double log_unit(double u) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &u, sizeof u);
  int e = static_cast<int>(bits >> 52) - 1023;
  bits = (bits & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL;  // m in [1, 2)
  double m = 0.0;
  std::memcpy(&m, &bits, sizeof m);
  if (m > 0x1.6a09e667f3bcdp+0) {  // sqrt(2)
    m *= 0.5;
    ++e;
  }
  const double s = (m - 1.0) / (m + 1.0);  // m - 1 is exact
  const double z = s * s;
  double q = 1.0 / 21.0;
  for (int k = 9; k >= 1; --k) q = q * z + 1.0 / (2 * k + 1);
  const double ln_m = 2.0 * s + 2.0 * s * z * q;
  const double de = static_cast<double>(e);
  return de * 0x1.62e42fee00000p-1 + (de * 0x1.a39ef35793c76p-33 + ln_m);
}

struct ZigguratTables {
  static constexpr int kLayers = 128;
  static constexpr double kR = 3.442619855899;       // start of the tail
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

/// NormalBatch's ziggurat: 256 layers (Marsaglia and Tsang's R and V), so that 98.5 % of
/// draws take the fast path (97.2 % with 128), built with exp_nonpositive and log_unit so
/// that its bits do not depend on the CPU either.
struct Ziggurat256 {
  static constexpr int kLayers = 256;
  static constexpr double kR = 3.6541528853610088;  // start of the tail
  static constexpr double kV = 4.92867323399e-3;    // area of each layer
  /// {ratio, x} of each layer: one aligned 16-byte load per variate.
  struct alignas(16) Layer {
    double ratio;  ///< x[i + 1] / x[i]: |u| below it is inside the layer's core
    double x;      ///< the layer's width x[i]
  };
  std::array<Layer, kLayers> layer{};
  std::array<double, kLayers + 1> f{};  ///< e^(-x[i]^2 / 2), for the wedge test
  Ziggurat256() {
    std::array<double, kLayers + 1> x{};
    double fi = exp_nonpositive(-0.5 * kR * kR);
    x[0] = kV / fi;
    x[1] = kR;
    x[kLayers] = 0.0;
    for (int i = 2; i < kLayers; ++i) {
      x[i] = std::sqrt(-2.0 * log_unit(kV / x[i - 1] + fi));
      fi = exp_nonpositive(-0.5 * x[i] * x[i]);
    }
    for (int i = 0; i < kLayers; ++i) layer[i] = {x[i + 1] / x[i], x[i]};
    for (int i = 0; i <= kLayers; ++i) f[i] = exp_nonpositive(-0.5 * x[i] * x[i]);
  }
};
inline const Ziggurat256 kZiggurat256{};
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

  /// Standard normal variate (ziggurat, 128 layers). The fast path (97.2 % of draws) is one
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

/// Standard normal variates in bulk, for loops that need millions per second (the particle
/// filter): Doornik's ziggurat, as in Rng::normal(), arranged for throughput.
///
/// - Two independent xoshiro256++ streams ("lanes", seeded one after the other from one
///   splitmix64 sequence, as Rng seeds its one stream) are stepped in turn. xoshiro's step is
///   a serial chain of shifts and xors; two chains keep the integer units busy, and leave the
///   vector unit to the ziggurat. (Stepping the lanes in SSE2 registers instead was twice as
///   slow: the vector unit then did everything, with copies for SSE2's two-operand forms.)
/// - Each 64-bit output gives the layer (bits 0..7, of 256) and the position u (bits 12..63,
///   put in the mantissa of a double in [2, 4), minus 3: uniform on [-1, 1) in steps of
///   2^-51, exact, no integer-to-double conversion). Rng::normal() uses 53 bits; the one bit
///   less is far below anything a test of the distribution sees.
/// - 256 layers (detail::Ziggurat256), not 128: the fast path, a compare and a multiply on
///   both lanes of an SSE2 register, takes 98.5 % of draws instead of 97.2 %. A rejected lane
///   is finished one at a time, in lane order, from a third, scalar stream: the tail
///   (Marsaglia's method) for layer 0, else the wedge test against one exp (a table of
///   e^(-x_i^2 / 2) saves Rng::normal()'s second one), and on rejection a fresh draw. exp and
///   log are detail::exp_nonpositive and detail::log_unit, not glibc's, so that the bits do
///   not depend on the CPU. The result is exactly N(0, 1).
///
/// The output alternates lane 0, lane 1, and does not depend on how it is cut into fill()
/// calls. It is not the same sequence as Rng::normal() from the same seed.
class NormalBatch {
 public:
  static constexpr int kLanes = 2;

  explicit NormalBatch(std::uint64_t seed = 0) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    for (auto& lane : s_)
      for (auto& word : lane) word = splitmix64(seed);
    slow_.reseed(splitmix64(seed));
    buffered_ = false;
  }

  /// out[0..n) = the next n variates.
  void fill(double* out, std::size_t n) {
#if defined(__SSE2__)
    fill_impl<true>(out, n);
#else
    fill_impl<false>(out, n);
#endif
  }

  /// Same numbers as fill(), bit for bit, in plain C++ (the reference fill() is tested against).
  void fill_portable(double* out, std::size_t n) { fill_impl<false>(out, n); }

 private:
  using State = std::array<std::uint64_t, 4>;

  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  /// xoshiro256++ (the same step as Rng::next_u64()).
  static std::uint64_t step(std::uint64_t& s0, std::uint64_t& s1, std::uint64_t& s2,
                            std::uint64_t& s3) {
    const std::uint64_t result = rotl(s0 + s3, 23) + s0;
    const std::uint64_t t = s1 << 17;
    s2 ^= s0;
    s3 ^= s1;
    s1 ^= s2;
    s0 ^= s3;
    s2 ^= t;
    s3 = rotl(s3, 45);
    return result;
  }

  /// The bits of u + 3, u uniform on [-1, 1): bits 12..63 of r as the mantissa of [2, 4).
  static std::uint64_t position_bits(std::uint64_t r) { return (r >> 12) | 0x4000000000000000ULL; }

  static double position(std::uint64_t r) {
    const std::uint64_t bits = position_bits(r);
    double two_to_four = 0.0;
    std::memcpy(&two_to_four, &bits, sizeof bits);
    return two_to_four - 3.0;  // exact
  }

  /// One variate from the raw output r of a lane.
  double variate_portable(std::uint64_t r) {
    const auto& t = detail::kZiggurat256;
    const int i = static_cast<int>(r & 0xff);
    const double u = position(r);
    return std::fabs(u) < t.layer[i].ratio ? u * t.layer[i].x : finish(i, u);
  }

  /// `count` pairs (lane 0, lane 1) into out[0 .. 2 count).
  template <bool kSimd>
  void pairs(double* out, std::size_t count) {
    std::uint64_t a0 = s_[0][0], a1 = s_[0][1], a2 = s_[0][2], a3 = s_[0][3];
    std::uint64_t b0 = s_[1][0], b1 = s_[1][1], b2 = s_[1][2], b3 = s_[1][3];
    for (std::size_t k = 0; k < count; ++k, out += 2) {
      const std::uint64_t ra = step(a0, a1, a2, a3);
      const std::uint64_t rb = step(b0, b1, b2, b3);
      if constexpr (kSimd) {
#if defined(__SSE2__)
        const auto& t = detail::kZiggurat256;
        const __m128d u =
            _mm_sub_pd(_mm_castsi128_pd(_mm_unpacklo_epi64(
                           _mm_cvtsi64_si128(static_cast<long long>(position_bits(ra))),
                           _mm_cvtsi64_si128(static_cast<long long>(position_bits(rb))))),
                       _mm_set1_pd(3.0));
        // The {ratio, x} pair of each lane's layer: one aligned load each.
        const __m128d la = _mm_load_pd(&t.layer[ra & 0xff].ratio);
        const __m128d lb = _mm_load_pd(&t.layer[rb & 0xff].ratio);
        _mm_storeu_pd(out, _mm_mul_pd(u, _mm_unpackhi_pd(la, lb)));
        const int pass = _mm_movemask_pd(
            _mm_cmplt_pd(_mm_andnot_pd(_mm_set1_pd(-0.0), u), _mm_unpacklo_pd(la, lb)));
        if (pass != 3) {  // 2.4 % of pairs
          if (!(pass & 1)) out[0] = finish(static_cast<int>(ra & 0xff), position(ra));
          if (!(pass & 2)) out[1] = finish(static_cast<int>(rb & 0xff), position(rb));
        }
#endif
      } else {
        out[0] = variate_portable(ra);
        out[1] = variate_portable(rb);
      }
    }
    s_[0] = {a0, a1, a2, a3};
    s_[1] = {b0, b1, b2, b3};
  }

  template <bool kSimd>
  void fill_impl(double* out, std::size_t n) {
    std::size_t k = 0;
    if (k < n && buffered_) {  // lane 1 of the last call's partial pair
      out[k++] = buffer_[1];
      buffered_ = false;
    }
    const std::size_t whole = (n - k) / 2;
    pairs<kSimd>(out + k, whole);
    k += 2 * whole;
    if (k < n) {  // a partial pair: keep lane 1 for the next call
      pairs<kSimd>(buffer_.data(), 1);
      out[k] = buffer_[0];
      buffered_ = true;
    }
  }

  /// Finishes a draw whose fast test failed (|u| >= ratio[i]), from slow_.
  [[gnu::noinline]] double finish(int i, double u) {
    const auto& t = detail::kZiggurat256;
    for (;;) {
      if (i == 0) return tail(u < 0.0);
      const double x = u * t.layer[i].x;
      // Layer i spans heights f(x_i) .. f(x_{i+1}); keep x if a uniform height is under f(x).
      if (t.f[i] + slow_.uniform() * (t.f[i + 1] - t.f[i]) < detail::exp_nonpositive(-0.5 * x * x))
        return x;
      const std::uint64_t r = slow_.next_u64();
      i = static_cast<int>(r & 0xff);
      u = position(r);
      if (std::fabs(u) < t.layer[i].ratio) return u * t.layer[i].x;
    }
  }

  /// Beyond R: a = -ln(u1) / R, b = -ln(u2) until 2 b >= a^2, then R + a (Marsaglia, 1964).
  double tail(bool negative) {
    constexpr double r = detail::Ziggurat256::kR;
    double a = 0.0, b = 0.0;
    do {
      a = -detail::log_unit(slow_.uniform_pos()) / r;
      b = -detail::log_unit(slow_.uniform_pos());
    } while (2.0 * b < a * a);
    return negative ? -(r + a) : r + a;
  }

  std::array<State, kLanes> s_{};  ///< s_[lane]: xoshiro256++ state words
  Rng slow_;                       ///< finishes the rejected draws
  std::array<double, kLanes> buffer_{};
  bool buffered_ = false;  ///< buffer_[1] not handed out yet
};

}  // namespace sbnav
