#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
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
  for (const std::string c :
       {"--help", "sim --help", "sweep --help", "bench --help", "bench pf --help", "run --help",
        "component --help", "launch --help", "component --help", "bag --help", "render --help",
        "replay --help", "bench record --help", "soundspeed --help", "estimators --help",
        "bound --help"}) {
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
  fs::remove_all(d);
}

// The version a Debian package and a bag carry: upstream+git<commit date>.<hash7> and the
// full commit, both from the checkout the build was made from.
TEST(Cli, version_names_the_package_version_and_the_commit) {
  const Outcome r = sbnav("--version");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::regex form(R"(sbnav (\d+\.\d+\.\d+)(\+git(\d{8})\.([0-9a-f]{7}))?\ncommit ([0-9a-f]{40}|unknown)( \(with uncommitted changes\))?\n)");
  std::smatch m;
  ASSERT_TRUE(std::regex_match(r.output, m, form)) << r.output;
  if (m[5] != "unknown") {
    ASSERT_TRUE(m[2].matched) << "a build from git must carry +git<date>.<hash>: " << r.output;
    EXPECT_EQ(m[4].str(), m[5].str().substr(0, 7)) << r.output;
    const Outcome head = sbnav::test::run_command("git -C " SBNAV_SOURCE_DIR " rev-parse HEAD 2>/dev/null");
    if (head.status == 0) {
      EXPECT_EQ(m[5].str() + "\n", head.output) << "a stale version: rebuild";
    }
  }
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

TEST(Cli, soundspeed_prints_the_harmonic_mean_between_two_depths) {
  const fs::path d = temp_dir("soundspeed");
  // 0-100 m at 1500 m/s, then linear to 1450 m/s at 200 m: 200 m / (100/1500 + 2 ln(1500/1450)) s.
  std::ofstream(d / "two.csv") << "depth_m,c_mps\n0,1500\n100,1500\n200,1450\n";
  const Outcome r = sbnav("soundspeed " + (d / "two.csv").string() + " --depths 0 200");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.rfind("1487.323 m/s", 0), 0u) << r.output;
  EXPECT_EQ(sbnav("soundspeed " + (d / "two.csv").string() + " --depths 200 0")
                .output.rfind("1487.323 m/s", 0),
            0u);
  const Outcome fig6 = sbnav("soundspeed " + kMissions + "profiles/fig6_like.csv --depths 1 500");
  EXPECT_EQ(fig6.status, 0) << fig6.output;
  EXPECT_EQ(fig6.output.rfind("1487.006 m/s", 0), 0u) << fig6.output;
  fs::remove_all(d);
}

TEST(Cli, soundspeed_bad_usage_and_bad_profiles_exit_2_naming_file_and_line) {
  const fs::path d = temp_dir("soundspeed_bad");
  std::ofstream(d / "neg.csv") << "depth_m,c_mps\n0,1500\n10,-1490\n";
  std::ofstream(d / "dup.csv") << "0,1500\n10,1490\n10,1480\n";
  std::ofstream(d / "nan.csv") << "0,1500\nnan,1490\n";
  const std::string good = kMissions + "profiles/fig6_like.csv";
  EXPECT_EQ(sbnav("soundspeed").status, 2);
  EXPECT_EQ(sbnav("soundspeed " + good).status, 2);
  EXPECT_EQ(sbnav("soundspeed " + good + " --depths 1").status, 2);
  EXPECT_EQ(sbnav("soundspeed " + good + " --depths 1 2 3").status, 2);
  EXPECT_EQ(sbnav("soundspeed " + good + " --depths 1 deep").status, 2);
  EXPECT_EQ(sbnav("soundspeed " + good + " --depths 1 20000").status, 2);
  for (const auto& [file, where] :
       {std::pair<std::string, std::string>{"neg.csv", "neg.csv:3: 'c_mps'"},
        {"dup.csv", "dup.csv:3: 'depth_m'"},
        {"nan.csv", "nan.csv:2: 'depth_m'"},
        {"none.csv", "none.csv: cannot open"}}) {
    const Outcome r = sbnav("soundspeed " + (d / file).string() + " --depths 1 500");
    EXPECT_EQ(r.status, 2) << file;
    EXPECT_NE(r.output.find(where), std::string::npos) << r.output;
  }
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

// sbnav bound: the posterior bound of each filter's model along the simulated truth.
TEST(Cli, bound_writes_bound_json_per_vehicle_and_estimator_model) {
  const fs::path d = temp_dir("bound");
  const Outcome r = sbnav("bound " + kMissions + "novik_bay_2014.yaml --seed 3 --out " + (d / "b").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("rms_m"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(slurp(d / "b" / "bound.json"));
  EXPECT_EQ(j["mission"], "novik_bay_2014");
  EXPECT_EQ(j["seed"], 3);
  const auto& v = j["vehicles"]["auv1"];
  EXPECT_FALSE(v.contains("dr"));  // plain DR has no model
  for (const std::string e : {"ekf", "pf"}) {
    ASSERT_TRUE(v.contains(e)) << j.dump();
    EXPECT_GT(v[e]["rms_m"].get<double>(), 0.0);
    EXPECT_GT(v[e]["final_m"].get<double>(), 0.0);
    EXPECT_TRUE(v[e]["rms_after_1h_m"].is_null());  // a 935 s mission
    EXPECT_EQ(v[e]["states"], nlohmann::json::array({"x_m", "y_m"}));
    EXPECT_EQ(v[e]["series"]["t_s"].size(), v[e]["cycles"].get<std::size_t>());
    EXPECT_EQ(v[e]["series"]["sqrt_trace_m"].size(), v[e]["cycles"].get<std::size_t>());
  }
  // The same numbers as sbnav sim's summary.
  ASSERT_EQ(sbnav("sim " + kMissions + "novik_bay_2014.yaml --seed 3 -q --out " + (d / "s").string()).status, 0);
  const auto s = nlohmann::json::parse(slurp(d / "s" / "summary.json"));
  EXPECT_EQ(s["vehicles"]["auv1"]["ekf"]["bound_rms_m"], v["ekf"]["rms_m"]);
  EXPECT_EQ(s["vehicles"]["auv1"]["pf"]["bound_final_m"], v["pf"]["final_m"]);
  EXPECT_TRUE(s["vehicles"]["auv1"]["dr"]["bound_rms_m"].is_null());
  fs::remove_all(d);
}

TEST(Cli, bound_of_a_bad_mission_exits_2_with_the_loaders_message) {
  const fs::path d = temp_dir("bound_bad");
  std::ofstream(d / "bad.yaml") << "mission: bad\nduration_s: 100\nacoustic: {cycle_s: 10}\n"
                                   "auvs:\n  - name: a\n    depth_m: -4\n    speed_mps: 1\n"
                                   "    path: {straight: {}}\n";
  const Outcome r = sbnav("bound " + (d / "bad.yaml").string() + " --out " + (d / "out").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("bad.yaml:6:"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
  EXPECT_EQ(sbnav("bound").status, 2);
  EXPECT_EQ(sbnav("bound " + kMissions + "paper_sim.yaml --sed 2").status, 2);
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
  EXPECT_EQ(sbnav("component evologics --params " SBNAV_SOURCE_DIR "/launch/params/auv_dvl.yaml --check").status, 2);
}

// The drivers' names before one folder per device still start them: launch files users wrote
// keep working, with a warning that names the new name.
TEST(Cli, old_driver_names_start_the_renamed_components_with_a_warning) {
  const std::pair<std::string, std::string> renamed[] = {
      {"modem", "evologics"}, {"dvl", "pd6"}, {"gnss", "gpsd"}};
  const std::map<std::string, std::string> params = {
      {"modem", "launch/params/auv_modem.yaml"}, {"dvl", "launch/params/auv_dvl.yaml"},
      {"gnss", "launch/params/asv_gnss.yaml"}};
  for (const auto& [old_name, name] : renamed) {
    const Outcome c = sbnav::test::run_command(std::string("cd ") + SBNAV_SOURCE_DIR + " && " + SBNAV_BINARY +
                                               " component " + old_name + " --params " +
                                               params.at(old_name) + " --check");
    EXPECT_EQ(c.status, 0) << old_name << ": " << c.output;
    EXPECT_NE(c.output.find("'" + old_name + "' is now called '" + name + "'"), std::string::npos)
        << c.output;
    EXPECT_NE(c.output.find(name + ": parameters ok"), std::string::npos) << c.output;
  }
  const Outcome list = sbnav("component --list");
  EXPECT_EQ(list.status, 0);
  EXPECT_NE(list.output.find("old name of evologics"), std::string::npos) << list.output;
}

// One parameter file, several deployments: --set overrides a key; a bad override is a usage
// error that names the override, not the file.
TEST(Cli, component_set_overrides_a_parameter_and_bad_overrides_are_usage_errors) {
  const std::string base = std::string("cd ") + SBNAV_SOURCE_DIR + " && " + SBNAV_BINARY +
                           " component pd6 --params launch/params/auv_dvl.yaml ";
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

// $SBNAV_LOG sets the level of every command; a value that is not a level is a usage error
// before anything runs, naming the value.
TEST(Cli, sbnav_log_selects_the_level_and_refuses_other_values) {
  const std::string dvl = std::string("cd ") + SBNAV_SOURCE_DIR + " && ";
  const std::string cmd = std::string(SBNAV_BINARY) + " component dvl --params launch/params/auv_dvl.yaml --check";
  const Outcome bad = sbnav::test::run_command(dvl + "SBNAV_LOG=verbose " + cmd);
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("SBNAV_LOG"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("'verbose'"), std::string::npos) << bad.output;
  for (const std::string level : {"debug", "info", "warning", "error"}) {
    const Outcome r = sbnav::test::run_command(dvl + "SBNAV_LOG=" + level + " " + cmd);
    EXPECT_EQ(r.status, 0) << level << ": " << r.output;
  }
  EXPECT_EQ(sbnav::test::run_command("SBNAV_LOG=loud " + std::string(SBNAV_BINARY) + " sim --help").status, 2);
}

}  // namespace
