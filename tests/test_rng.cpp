#include <gtest/gtest.h>

#include <cmath>
#include <set>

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
