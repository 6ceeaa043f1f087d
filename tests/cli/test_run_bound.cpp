// sbnav run and the posterior bound: summary.json carries the same bound as sbnav sim, the run
// folder has bound.json, and the bag stores it as metadata `sbnav_bound` for the renderer.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "sbnav/recorder/mcap/mcap.hpp"
#include "support/process.hpp"

namespace {
namespace fs = std::filesystem;

int run(const std::string& args, std::string* output = nullptr) {
  const sbnav::test::Outcome r = sbnav::test::run_command(std::string(SBNAV_BINARY) + " " + args);
  if (output) *output = r.output;
  return r.status;
}

TEST(RunBound, is_in_the_summary_the_run_folder_and_the_bag) {
  const fs::path dir = sbnav::test::fresh_temp_dir("sbnav_run_bound", "novik");
  const std::string mission = SBNAV_SOURCE_DIR "/missions/novik_bay_2014.yaml";
  std::string out;
  ASSERT_EQ(run("run " + mission + " --seed 5 --out " + (dir / "run").string(), &out), 0) << out;
  ASSERT_EQ(run("bound " + mission + " --seed 5 -q --out " + (dir / "bound").string(), &out), 0) << out;
  const auto summary = nlohmann::json::parse(sbnav::test::slurp(dir / "run" / "summary.json"));
  const auto bound = nlohmann::json::parse(sbnav::test::slurp(dir / "bound" / "bound.json"));
  const auto& v = summary["vehicles"]["auv1"];
  for (const std::string e : {"ekf", "pf"}) {
    EXPECT_EQ(v[e]["bound_rms_m"], bound["vehicles"]["auv1"][e]["rms_m"]) << e;
    EXPECT_EQ(v[e]["bound_final_m"], bound["vehicles"]["auv1"][e]["final_m"]) << e;
  }
  const std::string in_folder = sbnav::test::slurp(dir / "run" / "bound.json");
  EXPECT_EQ(nlohmann::json::parse(in_folder), bound);
  const auto reader = sbnav::recorder::mcap::open_mcap_reader((dir / "run" / "mission.mcap").string());
  const auto md = reader->metadata();
  ASSERT_TRUE(md.count("sbnav_bound"));
  ASSERT_TRUE(md.at("sbnav_bound").count("bound_json"));
  EXPECT_EQ(nlohmann::json::parse(md.at("sbnav_bound").at("bound_json")), bound);
  EXPECT_TRUE(md.count("sbnav"));  // the mission metadata is still there
  fs::remove_all(dir);
}

}  // namespace
