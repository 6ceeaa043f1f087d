#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "support/process.hpp"

namespace {
namespace fs = std::filesystem;

using sbnav::test::Outcome;
using sbnav::test::slurp;

// Runs sbnav with `args` through the shell, stdout and stderr together.
Outcome sbnav(const std::string& args) { return sbnav::test::run_command(std::string(SBNAV_BINARY) + " " + args); }

fs::path temp_dir(const std::string& name) { return sbnav::test::fresh_temp_dir("sbnav_cli", name); }

const std::string kMissions = SBNAV_SOURCE_DIR "/missions/";

TEST(Cli, every_command_has_help) {
  for (const std::string c : {"--help", "sim --help", "sweep --help", "bench --help",
                              "bench pf --help", "run --help", "component --help",
                              "launch --help", "component --help", "bag --help", "render --help",
                              "replay --help", "bench record --help", "estimators --help"}) {
    const Outcome r = sbnav(c);
    EXPECT_EQ(r.status, 0) << c << ": " << r.output;
    EXPECT_NE(r.output.find("usage"), std::string::npos) << c;
  }
}

// A vehicle's estimators file from a mission, as sbnav run gives each estimator process: the
// estimator component takes it; another vehicle or world is a usage error.
TEST(Cli, estimators_writes_a_vehicle_file_that_the_estimator_component_takes) {
  const fs::path d = temp_dir("estimators");
  const Outcome w = sbnav("estimators " + kMissions + "paper_sim.yaml --vehicle auv1 --world pf --out " +
                          (d / "e.yaml").string());
  ASSERT_EQ(w.status, 0) << w.output;
  std::ofstream(d / "p.yaml") << "estimators: " << (d / "e.yaml") << "\nvehicle: auv1\n";
  const Outcome c = sbnav("component estimator --params " + (d / "p.yaml").string() + " --check");
  EXPECT_EQ(c.status, 0) << c.output;
  const Outcome out = sbnav("estimators " + kMissions + "paper_sim.yaml --vehicle auv1 --world pf");
  EXPECT_NE(out.output.find("run: [dr, pf]"), std::string::npos) << out.output;
  EXPECT_EQ(sbnav("estimators " + kMissions + "paper_sim.yaml --vehicle auv9").status, 2);
  EXPECT_EQ(sbnav("estimators " + kMissions + "paper_sim.yaml --vehicle auv1 --world ukf").status, 2);
}

TEST(Cli, unknown_commands_and_options_are_usage_errors) {
  EXPECT_EQ(sbnav("").status, 2);
  EXPECT_EQ(sbnav("fly").status, 2);
  EXPECT_EQ(sbnav("sim").status, 2);
  EXPECT_EQ(sbnav("sim " + kMissions + "paper_sim.yaml --sed 3").status, 2);
  EXPECT_EQ(sbnav("bench pf --particles 0").status, 2);
  EXPECT_EQ(sbnav("component nothing --params x.yaml").status, 2);
  EXPECT_EQ(sbnav("component estimator").status, 2);
}

TEST(Cli, invalid_mission_exits_2_naming_the_key_and_line) {
  const fs::path d = temp_dir("bad");
  std::ofstream(d / "bad.yaml") << "mission: bad\nduration_s: 100\nacoustic: {cycle_s: 10}\n"
                                   "auvs:\n  - name: a\n    depth_m: -4\n    speed_mps: 1\n"
                                   "    path: {straight: {}}\n";
  const Outcome r = sbnav("sim " + (d / "bad.yaml").string() + " --out " + (d / "out").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("bad.yaml:6:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("auvs[0].depth_m"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
  const Outcome missing = sbnav("sim " + (d / "none.yaml").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.output.find("cannot open"), std::string::npos);
  fs::remove_all(d);
}

TEST(Cli, sim_writes_summary_and_estimates_and_is_reproducible) {
  const fs::path d = temp_dir("sim");
  const std::string m = kMissions + "novik_bay_2014.yaml";
  const Outcome a = sbnav("sim " + m + " --seed 7 --out " + (d / "a").string());
  const Outcome b = sbnav("sim " + m + " --seed 7 --out " + (d / "b").string());
  ASSERT_EQ(a.status, 0) << a.output;
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_NE(a.output.find("ekf"), std::string::npos);  // the result table
  auto ja = nlohmann::json::parse(slurp(d / "a" / "summary.json"));
  auto jb = nlohmann::json::parse(slurp(d / "b" / "summary.json"));
  EXPECT_EQ(ja["mission"], "novik_bay_2014");
  EXPECT_EQ(ja["seed"], 7);
  EXPECT_DOUBLE_EQ(ja["sim_duration_s"].get<double>(), 935.0);
  EXPECT_TRUE(ja["wall_s"].is_number());
  for (const std::string e : {"dr", "ekf", "pf"}) {
    const auto& x = ja["vehicles"]["auv1"][e];
    for (const std::string k : {"rms_m", "max_m", "final_m", "final_dx_m", "final_dy_m"})
      EXPECT_TRUE(x[k].is_number()) << e << "." << k;
    EXPECT_TRUE(x["at_s"].is_object());
  }
  ja.erase("wall_s");
  jb.erase("wall_s");
  EXPECT_EQ(ja.dump(), jb.dump());
  EXPECT_EQ(slurp(d / "a" / "estimates.csv"), slurp(d / "b" / "estimates.csv"));
  const std::string csv = slurp(d / "a" / "estimates.csv");
  EXPECT_EQ(csv.rfind("t_s,vehicle,estimator", 0), 0u);
  fs::remove_all(d);
}

TEST(Cli, sweep_writes_per_seed_summaries_and_statistics) {
  const fs::path d = temp_dir("sweep");
  const Outcome r = sbnav("sweep " + kMissions + "novik_bay_2014.yaml --runs 4 --jobs 2 --out " +
                      d.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("rms_med"), std::string::npos);
  const auto j = nlohmann::json::parse(slurp(d / "sweep.json"));
  EXPECT_EQ(j["runs"], 4);
  EXPECT_EQ(j["per_seed"].size(), 4u);
  EXPECT_TRUE(j["stats"]["auv1"]["pf"]["final_m"]["p95"].is_number());
  // One thread gives the same numbers as two.
  const Outcome r1 = sbnav("sweep " + kMissions + "novik_bay_2014.yaml --runs 4 --jobs 1 --out " +
                       (d / "one").string());
  ASSERT_EQ(r1.status, 0);
  const auto j1 = nlohmann::json::parse(slurp(d / "one" / "sweep.json"));
  EXPECT_EQ(j["per_seed"].dump(), j1["per_seed"].dump());
  fs::remove_all(d);
}

TEST(Cli, bench_pf_prints_json) {
  const Outcome r = sbnav("bench pf --particles 1000 --cycles 5 --json");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["particles"], 1000);
  EXPECT_EQ(j["cycles"], 5);
  EXPECT_GT(j["ns_per_particle_cycle"].get<double>(), 0.0);
}


// The vehicle launch files: valid, and every component's parameter file configures.
TEST(Cli, vehicle_launch_files_are_valid_and_every_parameter_file_configures) {
  for (const std::string f : {"launch/asv.yaml", "launch/auv.yaml"}) {
    const std::string path = SBNAV_SOURCE_DIR "/" + f;
    const Outcome dry = sbnav("launch " + path + " --dry-run");
    EXPECT_EQ(dry.status, 0) << f << ": " << dry.output;
    const std::string text = slurp(path);
    const std::regex cmd(R"(command: \[sbnav, component, ([a-z_]+), --params, ([^\]]+)\])");
    int n = 0;
    for (std::sregex_iterator it(text.begin(), text.end(), cmd), end; it != end; ++it, ++n) {
      // Paths in the parameter files are relative to the repository root, where launch runs.
      const Outcome c = sbnav::test::run_command(std::string("cd ") + SBNAV_SOURCE_DIR + " && " + SBNAV_BINARY +
                                                 " component " + (*it)[1].str() + " --params " +
                                                 (*it)[2].str() + " --check");
      EXPECT_EQ(c.status, 0) << f << " " << (*it)[1] << ": " << c.output;
    }
    EXPECT_GE(n, 3) << f;
  }
  EXPECT_EQ(sbnav("component modem --params " SBNAV_SOURCE_DIR "/launch/params/auv_dvl.yaml --check").status, 2);
}

// One parameter file, several deployments: --set overrides a key; a bad override is a usage
// error that names the override, not the file.
TEST(Cli, component_set_overrides_a_parameter_and_bad_overrides_are_usage_errors) {
  const std::string base = std::string("cd ") + SBNAV_SOURCE_DIR + " && " + SBNAV_BINARY +
                           " component dvl --params launch/params/auv_dvl.yaml ";
  const Outcome ok = sbnav::test::run_command(base + "--set host=10.77.2.1 --set port=9201 --check");
  EXPECT_EQ(ok.status, 0) << ok.output;
  const Outcome range = sbnav::test::run_command(base + "--set port=99999 --check");
  EXPECT_EQ(range.status, 2);
  EXPECT_NE(range.output.find("--set 'port'"), std::string::npos) << range.output;
  const Outcome unknown = sbnav::test::run_command(base + "--set prot=9201 --check");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.output.find("prot"), std::string::npos) << unknown.output;
  for (const std::string bad : {"--set port --check", "--set =3 --check", "--set port=[1,2] --check",
                                "--set"}) {
    const Outcome r = sbnav::test::run_command(base + bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.output;
  }
}

}  // namespace
