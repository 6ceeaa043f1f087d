// sbnav sweep with grids and shards, sbnav sweep merge and sbnav sweep plot, as a user runs them.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "support/process.hpp"

namespace {
namespace fs = std::filesystem;

using sbnav::test::Outcome;
using sbnav::test::slurp;

Outcome sbnav(const std::string& args) { return sbnav::test::run_command(std::string(SBNAV_BINARY) + " " + args); }

fs::path temp_dir(const std::string& name) { return sbnav::test::fresh_temp_dir("sbnav_sweep", name); }

const std::string kNovik = SBNAV_SOURCE_DIR "/missions/novik_bay_2014.yaml";
const std::string kGrid = " --runs 4 --grid beacons.asv1.adaptive.radius_m=30,60,120 ";

/// sweep.json's text with its top-level wall_s, the one field that may differ, set to 0.
std::string without_wall_s(const std::string& text) {
  static const std::regex wall("\n  \"wall_s\": [^,\n]*");
  return std::regex_replace(text, wall, "\n  \"wall_s\": 0");
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(SweepCli, merge_and_plot_have_help) {
  for (const std::string c : {"sweep merge --help", "sweep plot --help"}) {
    const Outcome r = sbnav(c);
    EXPECT_EQ(r.status, 0) << c << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "usage: sbnav " + c.substr(0, c.size() - 7))) << r.output;
  }
  EXPECT_EQ(sbnav("sweep merge").status, 2);
  EXPECT_EQ(sbnav("sweep plot").status, 2);
}

// The acceptance test of issue 19: 3 grid values x 4 seeds, split 1, 2, 3 and 7 ways (with
// different --jobs), merge into the very bytes of the unsharded run.
TEST(SweepCli, a_grid_sharded_1_2_3_and_7_ways_merges_into_the_unsharded_sweep_json_byte_for_byte) {
  const fs::path d = temp_dir("shards");
  const Outcome whole = sbnav("sweep " + kNovik + kGrid + "--jobs 2 -q --out " + (d / "whole").string());
  ASSERT_EQ(whole.status, 0) << whole.output;
  const std::string expected = without_wall_s(slurp(d / "whole" / "sweep.json"));
  const auto j = nlohmann::json::parse(expected);
  ASSERT_EQ(j["points"].size(), 3u);
  ASSERT_EQ(j["per_seed"].size(), 12u);
  EXPECT_EQ(j["median_ci_method"], "order statistics, 95 %");
  EXPECT_EQ(j["points"][2]["assignments"]["beacons.asv1.adaptive.radius_m"], "120");
  EXPECT_EQ(j["per_seed"][5]["point"], 1);
  EXPECT_EQ(j["per_seed"][5]["seed"], 2);
  // The grid acts: the beacon's radius changes the filters' errors, not DR's.
  const auto& p0 = j["points"][0]["stats"]["auv1"];
  const auto& p2 = j["points"][2]["stats"]["auv1"];
  EXPECT_NE(p0["ekf"]["rms_m"]["median"], p2["ekf"]["rms_m"]["median"]);
  EXPECT_EQ(p0["dr"]["rms_m"]["median"], p2["dr"]["rms_m"]["median"]);
  const auto& ci = p2["pf"]["final_m"]["median_ci"];
  EXPECT_LE(ci["lo"].get<double>(), p2["pf"]["final_m"]["median"].get<double>());
  EXPECT_GE(ci["hi"].get<double>(), p2["pf"]["final_m"]["median"].get<double>());

  for (int n : {1, 2, 3, 7}) {
    const fs::path shards = d / ("split" + std::to_string(n));
    for (int k = 1; k <= n; ++k) {
      const std::string jobs = k % 2 ? " --jobs 1" : " --jobs 2";
      const Outcome s = sbnav("sweep " + kNovik + kGrid + jobs + " -q --shard " + std::to_string(k) + "/" +
                              std::to_string(n) + " --out " + shards.string());
      ASSERT_EQ(s.status, 0) << s.output;
      ASSERT_TRUE(fs::exists(shards / ("shard-" + std::to_string(k) + "-of-" + std::to_string(n) + ".json")));
    }
    EXPECT_FALSE(fs::exists(shards / "sweep.json"));
    const Outcome m = sbnav("sweep merge " + shards.string() + " --out " + (shards / "merged").string());
    ASSERT_EQ(m.status, 0) << m.output;
    EXPECT_EQ(without_wall_s(slurp(shards / "merged" / "sweep.json")), expected) << n << " shards";
  }
  // Shards kept in folders of their own (one per machine) merge the same.
  const fs::path a = d / "a", b = d / "b";
  ASSERT_EQ(sbnav("sweep " + kNovik + kGrid + "-q --shard 1/2 --out " + a.string()).status, 0);
  ASSERT_EQ(sbnav("sweep " + kNovik + kGrid + "-q --shard 2/2 --out " + b.string()).status, 0);
  ASSERT_EQ(sbnav("sweep merge " + a.string() + " " + b.string() + " --out " + (d / "ab").string()).status, 0);
  EXPECT_EQ(without_wall_s(slurp(d / "ab" / "sweep.json")), expected);
  fs::remove_all(d);
}

// Without --grid, sweep.json keeps the layout it had (stats at the top) and gains the one grid
// point and the median's interval.
TEST(SweepCli, a_sweep_without_grid_keeps_its_layout_and_gains_the_median_interval) {
  const fs::path d = temp_dir("plain");
  const Outcome r = sbnav("sweep " + kNovik + " --runs 6 --jobs 2 -q --out " + d.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(slurp(d / "sweep.json"));
  EXPECT_EQ(j["runs"], 6);
  EXPECT_EQ(j["grid"].size(), 0u);
  ASSERT_EQ(j["points"].size(), 1u);
  EXPECT_EQ(j["points"][0]["stats"], j["stats"]);
  EXPECT_FALSE(j["per_seed"][0].contains("point"));
  const auto& f = j["stats"]["auv1"]["ekf"]["final_m"];
  EXPECT_EQ(f["median_ci"]["ranks"], nlohmann::json::array({1, 6}));
  EXPECT_EQ(f["median_ci"]["lo"], f["min"]);
  EXPECT_EQ(f["median_ci"]["hi"], f["max"]);
  EXPECT_DOUBLE_EQ(f["median_ci"]["coverage"].get<double>(), 1.0 - 2.0 / 64.0);
  EXPECT_EQ(j["study"]["mission_sha256"].get<std::string>().size(), 64u);
  fs::remove_all(d);
}

// 0..59: four keys of 60 values are 13 million points.
const std::string kManyValues = [] {
  std::string v;
  for (int i = 0; i < 60; ++i) v += (i ? "," : "") + std::to_string(i);
  return v;
}();

// Every bad grid: exit 2, a message that says what is wrong, and nothing run or written.
TEST(SweepCli, bad_grids_are_reported_before_anything_runs) {
  const fs::path d = temp_dir("badgrid");
  struct Case {
    std::string grid;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"--grid beacons.asv1.adaptive.radiu_m=1,2",
       "'beacons.asv1.adaptive' has no key 'radiu_m' (keys there: pattern, radius_m, step_deg)"},
      {"--grid beacons.asv9.adaptive.radius_m=1", "'beacons' has no entry named 'asv9' (entries: asv1"},
      {"--grid acoustic.cycle_s=", "empty grid"},
      {"--grid acoustic.cycle_s=5 --grid acoustic.cycle_s=10", "'acoustic.cycle_s' is given twice"},
      {"--grid beacons.0.adaptive.radius_m=5 --grid beacons.asv1.adaptive.radius_m=10", "name the same value"},
      {"--grid acoustic=5", "is a map, not a value"},
      // The loader's own messages, with the file and the key's line, for each bad point.
      {"--grid acoustic.cycle_s=5,fast,0.05",
       "grid point 1 (acoustic.cycle_s=fast): " + kNovik + ":14:12: 'acoustic.cycle_s': must be a number, got 'fast'"},
      {"--grid acoustic.cycle_s=5,fast,0.05", "'acoustic.cycle_s': must be a whole number of dr_period_s"},
      {"--grid acoustic.cycle_s=5,fast,0.05", "2 of 3 grid points invalid; nothing was run"},
      {"--grid estimators.pf.particles=100,1.5", "'estimators[2].particles': must be an integer, got '1.5'"},
      {"--grid seed=1,2", "a sweep's seeds are --first-seed and --runs"},
      {"--grid acoustic.cycle_s=" + std::string(kManyValues) + " --grid acoustic.lost_fraction=" + kManyValues +
           " --grid acoustic.false_fraction=" + kManyValues + " --grid acoustic.range_sigma_m=" + kManyValues,
       "is more than 10000000 runs"},
  };
  for (const auto& c : cases) {
    const Outcome r = sbnav("sweep " + kNovik + " --runs 2 " + c.grid + " --out " + d.string());
    EXPECT_EQ(r.status, 2) << c.grid << ": " << r.output;
    EXPECT_TRUE(contains(r.output, c.message)) << c.grid << ": " << r.output;
    EXPECT_FALSE(fs::exists(d / "sweep.json")) << c.grid;
  }
  fs::remove_all(d);
}

TEST(SweepCli, bad_shard_arguments_are_usage_errors) {
  const fs::path d = temp_dir("badshard");
  for (const std::string s : {"0/3", "4/3", "3/0", "x/y", "3", "1/2/3"}) {
    const Outcome r = sbnav("sweep " + kNovik + " --runs 2 --shard " + s + " --out " + d.string());
    EXPECT_EQ(r.status, 2) << s << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "--shard '" + s + "'")) << r.output;
  }
  EXPECT_TRUE(fs::is_empty(d));
  fs::remove_all(d);
}

// Shards of different studies, missing or repeated shards: exit 2, naming the shard and what
// is wrong.
TEST(SweepCli, merges_of_mixed_incomplete_or_repeated_shards_are_refused_naming_the_problem) {
  const fs::path d = temp_dir("mixed");
  auto shard = [&](const std::string& mission, const std::string& args, const std::string& spec,
                   const std::string& dir) {
    const Outcome r = sbnav("sweep " + mission + " " + args + " -q --shard " + spec + " --out " + (d / dir).string());
    ASSERT_EQ(r.status, 0) << r.output;
  };
  shard(kNovik, kGrid, "1/2", "one");
  shard(kNovik, kGrid, "2/2", "two");
  auto merge = [&](const std::string& dirs) {
    return sbnav("sweep merge " + dirs + " --out " + (d / "merged").string());
  };
  const std::string one = (d / "one").string(), two = (d / "two").string();
  auto refused = [&](const Outcome& r, const std::string& message) {
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_TRUE(contains(r.output, message)) << r.output;
    EXPECT_FALSE(fs::exists(d / "merged" / "sweep.json"));
  };
  refused(merge(one), "missing shard 2/2 (have 1 of 2)");
  refused(merge(one + " " + one), "shard 1/2 given twice: " + one + "/shard-1-of-2.json and " + one + "/shard-1-of-2.json");
  // Another grid, other seeds, another mission text (one comment more), another code version.
  shard(kNovik, " --runs 4 --grid beacons.asv1.adaptive.radius_m=30,60,240 ", "2/2", "grid");
  refused(merge(one + " " + (d / "grid").string()), "differs from " + one + "/shard-1-of-2.json in grid");
  shard(kNovik, kGrid + "--first-seed 5", "2/2", "seeds");
  refused(merge(one + " " + (d / "seeds").string()), "in seeds (4 from 5 vs 4 from 1)");
  std::ofstream(d / "novik_bay_2014.yaml") << slurp(kNovik) << "# one more comment\n";
  shard((d / "novik_bay_2014.yaml").string(), kGrid, "2/2", "text");
  refused(merge(one + " " + (d / "text").string()), "in mission text (sha256 ");
  shard(SBNAV_SOURCE_DIR "/missions/paper_sim.yaml", " --runs 4 --grid beacons.asv1.adaptive.radius_m=30,60,120 ",
        "2/2", "paper");
  refused(merge(one + " " + (d / "paper").string()), "in mission 'paper_sim' vs 'novik_bay_2014'");
  {
    auto j = nlohmann::json::parse(slurp(d / "two" / "shard-2-of-2.json"));
    j["study"]["code_commit"] = "0000000000000000000000000000000000000000";
    fs::create_directories(d / "code");
    std::ofstream(d / "code" / "shard-2-of-2.json") << j.dump(2);
  }
  refused(merge(one + " " + (d / "code").string()), "in code version (");
  {
    // A shard whose run lost its vehicles (a hand-edited or damaged file): refused, no crash.
    auto j = nlohmann::json::parse(slurp(d / "two" / "shard-2-of-2.json"));
    j["runs"][0]["summary"].erase("vehicles");
    fs::create_directories(d / "damaged");
    std::ofstream(d / "damaged" / "shard-2-of-2.json") << j.dump(2);
  }
  refused(merge(one + " " + (d / "damaged").string()), "the shards' runs do not make a sweep");
  shard(kNovik, kGrid, "2/3", "three");
  refused(merge(one + " " + (d / "three").string()), "different splits");
  fs::create_directories(d / "empty");
  refused(merge((d / "empty").string()), "no shard-K-of-N.json files");
  std::ofstream(d / "empty" / "shard-1-of-1.json") << "{\"not\": \"a shard\"}";
  refused(merge((d / "empty").string()), "not a sweep shard file");
  refused(merge((d / "nothing").string()), "no such folder or file");
  // The right two still merge.
  EXPECT_EQ(merge(one + " " + two).status, 0);
  fs::remove_all(d);
}

// Progress goes to a terminal only: through a pipe stderr stays clean; under script(1) a pseudo
// terminal shows runs done / total and the time left.
TEST(SweepCli, progress_with_time_left_is_shown_on_a_terminal_only) {
  const fs::path d = temp_dir("progress");
  const Outcome piped = sbnav("sweep " + kNovik + " --runs 3 --jobs 1 --out " + d.string());
  ASSERT_EQ(piped.status, 0) << piped.output;
  EXPECT_FALSE(contains(piped.output, "runs  ")) << piped.output;
  EXPECT_FALSE(contains(piped.output, "\r")) << piped.output;
  if (sbnav::test::run_command("command -v script").status != 0) GTEST_SKIP() << "no script(1)";
  const Outcome tty = sbnav::test::run_command("script -qec '" + std::string(SBNAV_BINARY) + " sweep " + kNovik +
                                               " --runs 3 --jobs 1 --out " + d.string() + "' /dev/null");
  ASSERT_EQ(tty.status, 0) << tty.output;
  EXPECT_TRUE(contains(tty.output, "sweep: 3/3 runs")) << tty.output;
  EXPECT_TRUE(contains(tty.output, "left")) << tty.output;
  fs::remove_all(d);
}

bool is_png(const fs::path& p) {
  const std::string b = slurp(p);
  return b.size() > 10000 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

// sbnav sweep plot: the median against each key, the heat map of two keys, the CDF per point.
TEST(SweepCli, plot_writes_the_median_heat_map_and_cdf_images_of_a_two_key_study) {
  const fs::path d = temp_dir("plot");
  const Outcome s = sbnav("sweep " + kNovik + " --runs 6 --grid beacons.asv1.adaptive.radius_m=30,120 " +
                          "--grid acoustic.cycle_s=5,10,20 -q --out " + d.string());
  ASSERT_EQ(s.status, 0) << s.output;
  const Outcome r = sbnav("sweep plot " + (d / "sweep.json").string() + " --heatmap --estimator pf --out " +
                          (d / "img").string() + " --width 800 --height 600");
  ASSERT_EQ(r.status, 0) << r.output;
  const fs::path v = d / "img" / "auv1";
  EXPECT_TRUE(is_png(v / "median_final_m_vs_beacons.asv1.adaptive.radius_m.png")) << r.output;
  EXPECT_TRUE(is_png(v / "median_final_m_vs_acoustic.cycle_s.png")) << r.output;
  EXPECT_TRUE(is_png(v / "heatmap_final_m_pf.png")) << r.output;
  for (int p = 0; p < 6; ++p) EXPECT_TRUE(is_png(v / ("cdf_final_m_" + std::to_string(p) + ".png"))) << p;
  EXPECT_FALSE(fs::exists(v / "cdf_final_m_6.png"));
  // --heatmap with keys named, another metric, a fixed value of the other key.
  const Outcome named = sbnav("sweep plot " + (d / "sweep.json").string() +
                              " --heatmap acoustic.cycle_s,beacons.asv1.adaptive.radius_m --metric rms_m " +
                              "--at acoustic.cycle_s=10 --out " + (d / "img2").string());
  ASSERT_EQ(named.status, 0) << named.output;
  EXPECT_TRUE(is_png(d / "img2" / "auv1" / "heatmap_rms_m_ekf.png"));
  fs::remove_all(d);
}

TEST(SweepCli, plot_refuses_what_is_not_a_sweep_json_and_heat_maps_of_one_key) {
  const fs::path d = temp_dir("badplot");
  const Outcome s = sbnav("sweep " + kNovik + kGrid + "-q --out " + d.string());
  ASSERT_EQ(s.status, 0) << s.output;
  const std::string sweep = (d / "sweep.json").string();
  const std::string out = " --out " + (d / "img").string();
  struct Case {
    std::string args;
    std::string message;
  };
  std::ofstream(d / "old.json") << R"({"mission": "m", "runs": 1, "seeds": [1], "per_seed": [{}], "stats": {}})";
  std::ofstream(d / "other.json") << R"({"vehicles": {}})";
  const std::vector<Case> cases = {
      {sweep + " --heatmap", "a heat map needs a study of two grid keys; " + sweep + " has 1 (beacons.asv1.adaptive.radius_m)"},
      {kNovik, "not a sweep.json (not JSON"},
      {(d / "other.json").string(), "not a sweep.json (no \"runs\" and \"per_seed\")"},
      {(d / "old.json").string(), "written before grids"},
      {(d / "none.json").string(), "cannot open"},
      {sweep + " --metric max_m", "--metric must be rms_m or final_m"},
      {sweep + " --vehicle auv7", "no vehicle 'auv7'"},
      {sweep + " --at acoustic.cycle_s=5", "no grid key 'acoustic.cycle_s' in this study"},
      {sweep + " --at beacons.asv1.adaptive.radius_m=45", "not one of the key's values"},
      {sweep + " --width 10", "image size 10x1200 out of range"},
  };
  for (const auto& c : cases) {
    const Outcome r = sbnav("sweep plot " + c.args + out);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.output;
    EXPECT_TRUE(contains(r.output, c.message)) << c.args << ": " << r.output;
  }
  EXPECT_FALSE(fs::exists(d / "img" / "auv1" / "heatmap_final_m_ekf.png"));
  fs::remove_all(d);
}

}  // namespace
