// Studies: grids on the mission YAML, the median's confidence interval, shards and their merge.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "sbnav/sim/grid.hpp"
#include "sbnav/sim/mission_loader.hpp"
#include "sbnav/sim/shard.hpp"
#include "sbnav/sim/sweep.hpp"

namespace {
using namespace sbnav::sim;

const std::string kMission = R"(mission: tiny
duration_s: 100
acoustic:
  cycle_s: 10
  lost_fraction: 0.1
auvs:
  - name: a1
    depth_m: 20
    speed_mps: 1.5
    path:
      straight: {heading_deg: 90}
beacons:
  - name: b1
    start: {x_m: 0, y_m: 100}
    adaptive: {radius_m: 50}
  - name: b2
    start: {x_m: 0, y_m: -100}
    adaptive: {radius_m: 70}
)";

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

double exact_coverage(std::size_t n, std::size_t l) {
  // 1 - 2 P(B <= l-1), B ~ Bin(n, 1/2), from exact integer binomials (n small).
  double below = 0.0;
  double c = 1.0;
  for (std::size_t i = 0; i < l; ++i) {
    below += c;
    c = c * static_cast<double>(n - i) / static_cast<double>(i + 1);
  }
  return 1.0 - 2.0 * below / std::ldexp(1.0, static_cast<int>(n));
}

TEST(MedianCi, twenty_values_give_ranks_6_and_15_with_the_exact_binomial_coverage) {
  std::vector<double> v(20);
  std::iota(v.begin(), v.end(), 1.0);
  const MedianCi ci = median_ci(v);
  EXPECT_EQ(ci.lo_rank, 6u);
  EXPECT_EQ(ci.hi_rank, 15u);
  EXPECT_EQ(ci.lo, 6.0);
  EXPECT_EQ(ci.hi, 15.0);
  EXPECT_NEAR(ci.coverage, exact_coverage(20, 6), 1e-12);
  EXPECT_NEAR(ci.coverage, 0.958611, 1e-6);
}

TEST(MedianCi, the_interval_is_the_narrowest_symmetric_one_that_reaches_95_percent) {
  for (std::size_t n = 6; n <= 200; ++n) {
    std::vector<double> v(n);
    std::iota(v.begin(), v.end(), 0.0);
    const MedianCi ci = median_ci(v);
    EXPECT_GE(ci.coverage, 0.95) << n;
    EXPECT_NEAR(ci.coverage, exact_coverage(n, ci.lo_rank), 1e-9) << n;
    EXPECT_EQ(ci.hi_rank, n + 1 - ci.lo_rank) << n;
    if (ci.lo_rank + 1 <= n / 2) {
      EXPECT_LT(exact_coverage(n, ci.lo_rank + 1), 0.95) << n;
    }
  }
}

TEST(MedianCi, fewer_than_six_values_give_min_and_max_with_their_lower_coverage) {
  const MedianCi ci = median_ci({3.0, 1.0, 4.0, 2.0});
  EXPECT_EQ(ci.lo, 1.0);
  EXPECT_EQ(ci.hi, 4.0);
  EXPECT_DOUBLE_EQ(ci.coverage, 0.875);
  EXPECT_EQ(median_ci({5.0}).coverage, 0.0);
  EXPECT_TRUE(std::isnan(median_ci({}).lo));
}

TEST(MedianCi, depends_on_the_set_of_values_only_not_their_order) {
  std::vector<double> v;
  std::mt19937 g(7);
  std::normal_distribution<double> d(3.0, 1.0);
  for (int i = 0; i < 57; ++i) v.push_back(d(g));
  const MedianCi a = median_ci(v);
  std::shuffle(v.begin(), v.end(), g);
  const MedianCi b = median_ci(v);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_LE(a.lo, percentile(v, 50.0));
  EXPECT_GE(a.hi, percentile(v, 50.0));
}

TEST(Grid, an_argument_is_a_key_and_its_values_as_written) {
  const GridAxis a = parse_grid_arg("beacons.b1.adaptive.radius_m=250,5e2,1000");
  EXPECT_EQ(a.key, "beacons.b1.adaptive.radius_m");
  EXPECT_EQ(a.values, (std::vector<std::string>{"250", "5e2", "1000"}));
  EXPECT_NE(error_of([] { parse_grid_arg("acoustic.cycle_s="); }).find("empty grid"), std::string::npos);
  EXPECT_NE(error_of([] { parse_grid_arg("acoustic.cycle_s"); }).find("KEY=V1,V2"), std::string::npos);
  EXPECT_NE(error_of([] { parse_grid_arg("=1,2"); }).find("no key"), std::string::npos);
  EXPECT_NE(error_of([] { parse_grid_arg("a=1,,2"); }).find("value 2 is empty"), std::string::npos);
  EXPECT_NE(error_of([] { parse_grid_arg("a=1,2,1"); }).find("'1' is given twice"), std::string::npos);
}

TEST(Grid, points_run_the_first_key_slowest) {
  const std::vector<GridAxis> axes{{"a", {"1", "2"}}, {"b", {"x", "y", "z"}}};
  const auto p = grid_points(axes);
  ASSERT_EQ(p.size(), 6u);
  EXPECT_EQ(p[0], (GridPoint{{"a", "1"}, {"b", "x"}}));
  EXPECT_EQ(p[2], (GridPoint{{"a", "1"}, {"b", "z"}}));
  EXPECT_EQ(p[3], (GridPoint{{"a", "2"}, {"b", "x"}}));
  EXPECT_EQ(grid_coordinates(axes, 5), (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(grid_points({}).size(), 1u);
}

TEST(Grid, a_point_sets_values_by_entry_name_or_index_and_the_loader_reads_them) {
  const Mission m = parse_mission_at(kMission, "m.yaml",
                                     {{"acoustic.cycle_s", "20"}, {"beacons.b2.adaptive.radius_m", "300"},
                                      {"auvs.0.speed_mps", "2"}});
  EXPECT_EQ(m.acoustic.cycle_ns, 20'000'000'000);
  EXPECT_EQ(m.beacons[1].planner.radius_m, 300.0);
  EXPECT_EQ(m.beacons[0].planner.radius_m, 50.0);
  EXPECT_EQ(m.auvs[0].start_speed_mps, 2.0);
  const Mission plain = parse_mission_at(kMission, "m.yaml", {});
  EXPECT_EQ(plain.acoustic.cycle_ns, 10'000'000'000);
}

TEST(Grid, a_bad_value_gets_the_loaders_message_at_the_keys_line) {
  const std::string e = error_of([] { parse_mission_at(kMission, "m.yaml", {{"acoustic.lost_fraction", "2"}}); });
  EXPECT_NE(e.find("m.yaml:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("'acoustic.lost_fraction': value 2 out of range"), std::string::npos) << e;
  const std::string t = error_of([] { parse_mission_at(kMission, "m.yaml", {{"acoustic.cycle_s", "fast"}}); });
  EXPECT_NE(t.find("m.yaml:4:"), std::string::npos) << t;
  EXPECT_NE(t.find("must be a number, got 'fast'"), std::string::npos) << t;
}

TEST(Grid, a_key_that_is_not_in_the_mission_names_the_missing_part_and_what_is_there) {
  auto err = [](const std::string& key) {
    return error_of([&] { check_grid_keys(kMission, "m.yaml", {{key, {"1"}}}); });
  };
  const std::string a = err("acoustic.cycel_s");
  EXPECT_NE(a.find("'acoustic' has no key 'cycel_s' (keys there: cycle_s, lost_fraction)"), std::string::npos) << a;
  const std::string b = err("beacons.b3.depth_m");
  EXPECT_NE(b.find("'beacons' has no entry named 'b3' (entries: b1, b2; or an index 0..1)"), std::string::npos) << b;
  EXPECT_NE(err("beacons.2.depth_m").find("'beacons' has 2 entries: no index 2"), std::string::npos);
  EXPECT_NE(err("acoustic.cycle_s.x").find("is a value, not a map or a list"), std::string::npos);
  EXPECT_NE(err("acoustic").find("is a map, not a value"), std::string::npos);
  EXPECT_NE(err("beacons.b1.start.z_m").find("keys there: x_m, y_m"), std::string::npos);
  EXPECT_NE(err("acoustic..cycle_s").find("empty part"), std::string::npos);
  EXPECT_NE(err("seed").find("--first-seed"), std::string::npos);
  EXPECT_NE(err("mission").find("not a grid key"), std::string::npos);
}

TEST(Grid, two_keys_for_one_value_are_refused) {
  const std::string e = error_of([] {
    check_grid_keys(kMission, "m.yaml", {{"beacons.b2.adaptive.radius_m", {"1"}}, {"beacons.1.adaptive.radius_m", {"2"}}});
  });
  EXPECT_NE(e.find("'beacons.b2.adaptive.radius_m' and 'beacons.1.adaptive.radius_m' name the same value (beacons[1].adaptive.radius_m)"), std::string::npos) << e;
  const std::string same = error_of([] {
    check_grid_keys(kMission, "m.yaml", {{"acoustic.cycle_s", {"1"}}, {"acoustic.cycle_s", {"2"}}});
  });
  EXPECT_NE(same.find("given twice"), std::string::npos) << same;
}

TEST(Shard, an_argument_is_k_of_n_from_1) {
  EXPECT_EQ(parse_shard_arg("2/8").k, 2u);
  EXPECT_EQ(parse_shard_arg("2/8").n, 8u);
  for (const std::string bad : {"0/3", "4/3", "3/0", "x/y", "1", "1/", "/3", "-1/3", "1/3/4", "1.5/3"})
    EXPECT_THROW(parse_shard_arg(bad), ShardError) << bad;
}

TEST(Shard, the_shards_of_a_split_cover_every_run_once_round_robin) {
  for (std::size_t n : {1u, 2u, 3u, 7u, 20u}) {
    std::vector<int> seen(12, 0);
    for (std::size_t k = 1; k <= n; ++k)
      for (std::size_t r : shard_runs(12, {k, n})) {
        ++seen[r];
        EXPECT_EQ(r % n, k - 1);
      }
    for (int s : seen) EXPECT_EQ(s, 1) << n;
  }
}

StudyId study() {
  StudyId id;
  id.mission = "tiny";
  id.mission_sha256 = sha256_hex(kMission);
  id.grid = {{"acoustic.cycle_s", {"10", "20"}}};
  id.seeds = {1, 2, 3};
  id.code_version = "0.1.0";
  id.code_commit = "abc";
  return id;
}

std::vector<std::pair<std::string, nlohmann::json>> split(const StudyId& id, std::size_t n) {
  std::vector<std::pair<std::string, nlohmann::json>> out;
  for (std::size_t k = 1; k <= n; ++k) {
    const auto runs = shard_runs(id.total_runs(), {k, n});
    std::vector<nlohmann::json> s;
    for (std::size_t r : runs) s.push_back({{"run", r}});
    out.emplace_back(shard_file_name({k, n}), shard_json(id, {k, n}, runs, s, 1.0));
  }
  return out;
}

TEST(Shard, merging_gives_every_run_in_run_order) {
  const StudyId id = study();
  const MergedStudy m = merge_shards(split(id, 4));
  EXPECT_TRUE(m.id == id);
  ASSERT_EQ(m.summaries.size(), 6u);
  for (std::size_t r = 0; r < 6; ++r) EXPECT_EQ(m.summaries[r]["run"], r);
  EXPECT_DOUBLE_EQ(m.wall_s, 4.0);
}

TEST(Shard, a_merge_refuses_missing_repeated_and_foreign_shards_naming_them) {
  const StudyId id = study();
  auto shards = split(id, 3);
  auto missing = shards;
  missing.erase(missing.begin() + 1);
  EXPECT_NE(error_of([&] { merge_shards(missing); }).find("missing shard 2/3"), std::string::npos);
  auto twice = shards;
  twice.push_back({"copy.json", shards[0].second});
  EXPECT_NE(error_of([&] { merge_shards(twice); }).find("shard 1/3 given twice: shard-1-of-3.json and copy.json"),
            std::string::npos);
  auto mixed = split(id, 2);
  mixed[1] = shards[1];
  EXPECT_NE(error_of([&] { merge_shards(mixed); }).find("different splits"), std::string::npos);
  auto expect_differs = [&](StudyId other, const std::string& what) {
    auto s = shards;
    s[2] = split(other, 3)[2];
    s[2].first = "other.json";
    const std::string e = error_of([&] { merge_shards(s); });
    EXPECT_NE(e.find("other.json differs from shard-1-of-3.json in " + what), std::string::npos) << e;
  };
  StudyId text = id;
  text.mission_sha256 = sha256_hex(kMission + "# changed\n");
  expect_differs(text, "mission text");
  StudyId grid = id;
  grid.grid[0].values = {"10", "30"};
  expect_differs(grid, "grid");
  StudyId seeds = id;
  seeds.seeds = {2, 3, 4};
  expect_differs(seeds, "seeds");
  StudyId code = id;
  code.code_commit = "def";
  expect_differs(code, "code version");
  EXPECT_NE(error_of([] { merge_shards({{"x.json", {{"mission", "tiny"}}}}); }).find("x.json: not a sweep shard file"),
            std::string::npos);
}

TEST(Sha256, matches_the_standard_test_vector) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

}  // namespace
