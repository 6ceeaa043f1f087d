// sbnav replay with other estimators than the recorded ones, on the paper mission's bag (the
// mission_bag fixture): differences and errors against the truth are reported, not judged.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "support/process.hpp"

namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;

const std::string kBag = MISSION_BAG_DIR "/mission.mcap";

sbnav::test::Outcome replay(const std::string& args) {
  return sbnav::test::run_command(std::string(SBNAV_BINARY) + " replay " + kBag + " " + args);
}

json load(const fs::path& p) { return json::parse(sbnav::test::slurp(p)); }

TEST(ReplayOther, changed_settings_report_the_differences_and_the_errors_against_truth) {
  const fs::path out = sbnav::test::fresh_temp_dir("sbnav_replay", "set");
  const auto r = replay("--out " + out.string() + " --set estimators.pf.particles=300");
  ASSERT_EQ(r.status, 0) << r.output;
  const json j = load(out / "replay.json");
  EXPECT_TRUE(j["estimators_changed"].get<bool>());
  const json& pf = j["estimators"]["rt/sbnav/pf/auv1/nav"]["pf"];
  const json& ekf = j["estimators"]["rt/sbnav/ekf/auv1/nav"]["ekf"];
  // 300 particles instead of 1000: another PF, the same EKF.
  EXPECT_EQ(pf["compared"], pf["recorded"]);
  EXPECT_GT(pf["max_divergence_m"].get<double>(), 0.0);
  EXPECT_EQ(ekf["max_divergence_m"].get<double>(), 0.0);
  // The bag has the truth: the errors of both, the recorded ones as sbnav run reported them.
  const json summary = load(fs::path(MISSION_BAG_DIR) / "summary.json");
  EXPECT_DOUBLE_EQ(ekf["recorded_errors"]["rms_m"].get<double>(),
                   summary["vehicles"]["auv1"]["ekf"]["rms_m"].get<double>());
  EXPECT_DOUBLE_EQ(ekf["errors"]["rms_m"].get<double>(), ekf["recorded_errors"]["rms_m"].get<double>());
  EXPECT_LT(pf["errors"]["rms_m"].get<double>(), 10.0) << "300 particles still navigate";
  EXPECT_NE(pf["errors"]["rms_m"].get<double>(), pf["recorded_errors"]["rms_m"].get<double>());
  fs::remove_all(out);
}

TEST(ReplayOther, an_estimators_file_runs_in_every_world_of_its_vehicle) {
  const fs::path out = sbnav::test::fresh_temp_dir("sbnav_replay", "file");
  const auto r = replay("--out " + out.string() + " --estimators " SBNAV_SOURCE_DIR
                        "/launch/params/auv1_estimators.yaml --timeout 120");
  ASSERT_EQ(r.status, 0) << r.output;
  const json j = load(out / "replay.json");
  for (const std::string world : {"ekf", "pf"}) {
    const json& w = j["estimators"]["rt/sbnav/" + world + "/auv1/nav"];
    for (const std::string e : {"dr", "ekf", "pf"}) {
      ASSERT_TRUE(w.contains(e)) << world << " " << e;
      EXPECT_GT(w[e]["replayed"].get<int>(), 400) << world << " " << e;
      EXPECT_FALSE(w[e]["errors"].is_null()) << world << " " << e;
      EXPECT_EQ(w[e]["estimators_from"], SBNAV_SOURCE_DIR "/launch/params/auv1_estimators.yaml");
    }
  }
  // The world of the EKF recorded no PF: a new series, nothing to compare.
  EXPECT_EQ(j["estimators"]["rt/sbnav/ekf/auv1/nav"]["pf"]["recorded"], 0);
  fs::remove_all(out);
}

TEST(ReplayOther, bad_overrides_and_files_are_usage_errors_naming_them) {
  const fs::path out = sbnav::test::fresh_temp_dir("sbnav_replay", "bad");
  struct Case {
    std::string args, says;
  };
  for (const Case& c : std::vector<Case>{
           {"--set estimators.pf.particles=0", "particles"},
           {"--set estimators.pf.partcles=10", "partcles"},
           {"--set estimators.ukf.gate_nis=3", "ukf"},
           {"--set particles", "KEY=VALUE"},
           {"--set estimators.pf.particles=[1,2]", "scalar"},
           {"--estimators /nonexistent/est.yaml", "/nonexistent/est.yaml"},
       }) {
    const auto r = replay("--out " + out.string() + " " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << ": " << r.output;
  }
  fs::remove_all(out);
}

}  // namespace
