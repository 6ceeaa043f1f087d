#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <vector>

#include "sbnav/common/rng.hpp"

namespace {

TEST(Rng, same_seed_gives_the_same_stream) {
  sbnav::Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.next_u64(), b.next_u64());
}

TEST(Rng, stream_seeds_differ_by_name_and_mission_seed) {
  std::set<std::uint64_t> seeds;
  for (std::uint64_t s = 0; s < 10; ++s) {
    seeds.insert(sbnav::stream_seed(s, "auv/auv1/speed"));
    seeds.insert(sbnav::stream_seed(s, "auv/auv1/heading"));
  }
  EXPECT_EQ(seeds.size(), 20u);
}

TEST(Rng, uniform_has_the_moments_of_u01) {
  sbnav::Rng r(7);
  const int n = 1'000'000;
  double s = 0, s2 = 0, lo = 1, hi = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    s += u;
    s2 += u * u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  EXPECT_NEAR(s / n, 0.5, 0.002);
  EXPECT_NEAR(s2 / n - (s / n) * (s / n), 1.0 / 12.0, 0.001);
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
}

TEST(Rng, normal_has_the_moments_and_tails_of_n01) {
  sbnav::Rng r(11);
  const int n = 2'000'000;
  double s = 0, s2 = 0, s4 = 0;
  int beyond_tail = 0, beyond_2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    s += x;
    s2 += x * x;
    s4 += x * x * x * x;
    beyond_tail += std::fabs(x) > 3.442619855899;
    beyond_2 += std::fabs(x) > 2.0;
  }
  const double mean = s / n, var = s2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 0.003);
  EXPECT_NEAR(var, 1.0, 0.003);
  EXPECT_NEAR(s4 / n, 3.0, 0.03);  // kurtosis of a normal
  // P(|x| > 2) = 0.0455, P(|x| > r) = 5.76e-4 for the ziggurat's tail start r.
  EXPECT_NEAR(static_cast<double>(beyond_2) / n, 0.0455, 0.001);
  EXPECT_NEAR(static_cast<double>(beyond_tail) / n, 5.76e-4, 0.6e-4);
}

}  // namespace

namespace {

// ---- Statistical checks shared by Rng::normal() and NormalBatch ----------------------------
// Each bound is 5 standard errors (or a chi-square quantile far out): with fixed seeds the
// tests are deterministic, and a broken generator misses them by far more.

/// P(X > x) for X ~ N(0, 1).
double upper_tail(double x) { return 0.5 * std::erfc(x / std::sqrt(2.0)); }

struct NormalStats {
  double mean = 0.0, var = 0.0, m4 = 0.0;  ///< sample mean, variance, fourth moment
  long beyond_4 = 0, beyond_r = 0;         ///< |x| > 4, |x| > the ziggurat's tail start
  double chi2 = 0.0;                       ///< against N(0, 1), bins below
  int chi2_dof = 0;
  double lag1 = 0.0, lag2 = 0.0;  ///< serial correlations
};

/// tail_start: where the generator's ziggurat switches to its tail algorithm.
NormalStats stats_of(const std::vector<double>& x, double tail_start) {
  // Bins of width 0.1 on [-5, 5) plus the two tails beyond: 102 bins, expected counts from
  // erfc; at n = 10^7 the smallest (the tails) expect ~3 each, so they are merged with their
  // neighbours until every bin expects at least 20.
  const double n = static_cast<double>(x.size());
  std::vector<double> edges;  // interior edges
  for (int k = -50; k <= 50; ++k) edges.push_back(0.1 * k);
  std::vector<long> counts(edges.size() + 1, 0);
  NormalStats s;
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0, c1 = 0.0, c2 = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double v = x[i];
    sum += v;
    sum2 += v * v;
    sum4 += v * v * v * v;
    if (i >= 1) c1 += v * x[i - 1];
    if (i >= 2) c2 += v * x[i - 2];
    s.beyond_4 += std::fabs(v) > 4.0;
    s.beyond_r += std::fabs(v) > tail_start;
    counts[static_cast<std::size_t>(std::upper_bound(edges.begin(), edges.end(), v) -
                                    edges.begin())]++;
  }
  s.mean = sum / n;
  s.var = sum2 / n - s.mean * s.mean;
  s.m4 = sum4 / n;
  s.lag1 = c1 / (n - 1.0);
  s.lag2 = c2 / (n - 2.0);
  // Expected probability of each bin, then merge bins until each expects >= 20.
  std::vector<double> p(counts.size());
  for (std::size_t b = 0; b < p.size(); ++b) {
    const double lo = b == 0 ? -HUGE_VAL : edges[b - 1];
    const double hi = b == edges.size() ? HUGE_VAL : edges[b];
    p[b] = (lo == -HUGE_VAL ? 1.0 : upper_tail(lo)) - (hi == HUGE_VAL ? 0.0 : upper_tail(hi));
  }
  double acc_p = 0.0, acc_c = 0.0;
  int bins = 0;
  for (std::size_t b = 0; b < p.size(); ++b) {
    acc_p += p[b];
    acc_c += static_cast<double>(counts[b]);
    if (acc_p * n >= 20.0 || b + 1 == p.size()) {
      const double e = acc_p * n;
      s.chi2 += (acc_c - e) * (acc_c - e) / e;
      ++bins;
      acc_p = acc_c = 0.0;
    }
  }
  s.chi2_dof = bins - 1;
  return s;
}

void expect_standard_normal(const std::vector<double>& x, double tail_start) {
  const double n = static_cast<double>(x.size());
  const NormalStats s = stats_of(x, tail_start);
  EXPECT_NEAR(s.mean, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(s.var, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(s.m4, 3.0, 5.0 * std::sqrt(96.0 / n));  // Var(x^4) = 105 - 9
  const double p4 = 2.0 * upper_tail(4.0);            // 6.33e-5
  const double pr = 2.0 * upper_tail(tail_start);     // 5.8e-4 (128 layers), 2.6e-4 (256)
  EXPECT_NEAR(static_cast<double>(s.beyond_4), n * p4, 5.0 * std::sqrt(n * p4));
  EXPECT_NEAR(static_cast<double>(s.beyond_r), n * pr, 5.0 * std::sqrt(n * pr));
  // Chi-square: mean dof, sd sqrt(2 dof); 5 sd is beyond the 1e-5 quantile here.
  EXPECT_LT(s.chi2, s.chi2_dof + 5.0 * std::sqrt(2.0 * s.chi2_dof)) << "dof " << s.chi2_dof;
  EXPECT_GT(s.chi2_dof, 80);
  EXPECT_NEAR(s.lag1, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(s.lag2, 0.0, 5.0 / std::sqrt(n));
}

TEST(Rng, normal_passes_moments_tails_and_chi_square) {
  sbnav::Rng r(2024);
  std::vector<double> x(10'000'000);
  for (double& v : x) v = r.normal();
  expect_standard_normal(x, sbnav::detail::ZigguratTables::kR);
}

TEST(NormalBatch, passes_moments_tails_and_chi_square) {
  sbnav::NormalBatch b(2024);
  std::vector<double> x(10'000'000);
  b.fill(x.data(), x.size());
  constexpr double kTail = sbnav::detail::Ziggurat256::kR;
  expect_standard_normal(x, kTail);
  // Each lane alone, too (lanes alternate in the output).
  std::vector<double> lane0, lane1;
  for (std::size_t i = 0; i < x.size(); i += 2) {
    lane0.push_back(x[i]);
    lane1.push_back(x[i + 1]);
  }
  expect_standard_normal(lane0, kTail);
  expect_standard_normal(lane1, kTail);
}

TEST(NormalBatch, the_statistics_check_catches_a_wrong_distribution) {
  // The same checks on variates that are not N(0, 1) must fail (the tests can fail).
  sbnav::Rng r(7);
  std::vector<double> x(1'000'000);
  for (double& v : x) v = r.normal() * 1.01;  // 1 % too wide
  const NormalStats s = stats_of(x, 3.5);
  EXPECT_GT(std::fabs(s.var - 1.0), 5.0 * std::sqrt(2.0 / static_cast<double>(x.size())));
  for (double& v : x) v = (r.uniform() - 0.5) * std::sqrt(12.0);  // unit variance, not normal
  const NormalStats u = stats_of(x, 3.5);
  EXPECT_GT(u.chi2, u.chi2_dof + 5.0 * std::sqrt(2.0 * u.chi2_dof));
  EXPECT_EQ(u.beyond_4, 0);
}

TEST(NormalBatch, sse2_and_portable_paths_give_the_same_bits) {
  sbnav::NormalBatch a(99), b(99);
  std::vector<double> x(1'000'001), y(x.size());
  a.fill(x.data(), x.size());
  b.fill_portable(y.data(), y.size());
  EXPECT_EQ(0, std::memcmp(x.data(), y.data(), x.size() * sizeof(double)));
}

TEST(NormalBatch, the_stream_does_not_depend_on_how_it_is_cut) {
  sbnav::NormalBatch a(5), b(5);
  std::vector<double> whole(10'000), parts(whole.size());
  a.fill(whole.data(), whole.size());
  std::size_t k = 0;
  for (std::size_t len = 0; k < parts.size(); ++len) {  // 0, 1, 2, 3, ... variates per call
    const std::size_t m = std::min(len % 7, parts.size() - k);
    b.fill(parts.data() + k, m);
    k += m;
  }
  EXPECT_EQ(0, std::memcmp(whole.data(), parts.data(), whole.size() * sizeof(double)));
}

TEST(NormalBatch, seeds_give_reproducible_and_distinct_streams) {
  sbnav::NormalBatch a(1), b(1), c(2);
  std::vector<double> xa(1000), xb(1000), xc(1000);
  a.fill(xa.data(), xa.size());
  b.fill(xb.data(), xb.size());
  c.fill(xc.data(), xc.size());
  EXPECT_EQ(xa, xb);
  int same = 0;
  for (std::size_t i = 0; i < xa.size(); ++i) same += xa[i] == xc[i];
  EXPECT_EQ(same, 0);
  a.reseed(1);
  a.fill(xc.data(), xc.size());
  EXPECT_EQ(xa, xc);
}

// ---- The deterministic exp and log ---------------------------------------------------------

TEST(DeterministicMath, exp_nonpositive_is_within_1_5_ulp_of_libm) {
  sbnav::Rng r(3);
  double worst = 0.0;
  for (int i = 0; i < 1'000'000; ++i) {
    // Uniform over [-708, 0] and, for the small arguments, over [-1, 0].
    const double x = i % 2 ? -708.0 * r.uniform() : -r.uniform();
    const double ref = std::exp(x);
    worst = std::max(worst, std::fabs(sbnav::detail::exp_nonpositive(x) - ref) / ref);
  }
  EXPECT_LT(worst, 3.4e-16);  // 1.5 ulp at the bottom of a binade
  EXPECT_EQ(sbnav::detail::exp_nonpositive(0.0), 1.0);
  EXPECT_EQ(sbnav::detail::exp_nonpositive(-708.5), 0.0);
  EXPECT_EQ(sbnav::detail::exp_nonpositive(-1e300), 0.0);
  EXPECT_GT(sbnav::detail::exp_nonpositive(-708.0), 0.0);
  EXPECT_EQ(sbnav::detail::exp_nonpositive(std::nan("")), 0.0);
}

#if defined(__SSE2__)
TEST(DeterministicMath, exp_nonpositive_sse2_lanes_match_the_scalar_version) {
  sbnav::Rng r(4);
  for (int i = 0; i < 100'000; ++i) {
    const double a = -750.0 * r.uniform(), b = -2.0 * r.uniform();
    double out[2];
    _mm_storeu_pd(out, sbnav::detail::exp_nonpositive2(_mm_set_pd(b, a)));
    ASSERT_EQ(out[0], sbnav::detail::exp_nonpositive(a)) << a;
    ASSERT_EQ(out[1], sbnav::detail::exp_nonpositive(b)) << b;
  }
}
#endif

TEST(DeterministicMath, log_unit_is_close_to_libm) {
  sbnav::Rng r(5);
  double worst = 0.0;
  for (int i = 0; i < 1'000'000; ++i) {
    const double u = i % 3 == 0 ? r.uniform_pos() : std::ldexp(r.uniform_pos(), -(i % 1000));
    const double ref = std::log(u);
    const double err = std::fabs(sbnav::detail::log_unit(u) - ref);
    worst = std::max(worst, ref != 0.0 ? err / std::fabs(ref) : err);
  }
  EXPECT_LT(worst, 4.5e-16);
  EXPECT_EQ(sbnav::detail::log_unit(1.0), 0.0);
  EXPECT_NEAR(sbnav::detail::log_unit(0.5), -0.69314718055994531, 1e-16);
  EXPECT_NEAR(sbnav::detail::log_unit(0x1.0p-53), -53.0 * 0.69314718055994531, 1e-13);
}

}  // namespace
