#include <gtest/gtest.h>
#include <sys/wait.h>
#include <signal.h>

#include <chrono>
#include <regex>
#include <thread>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "support/process.hpp"

// sbnav run end to end: every component in its own process over Fast DDS, compared with the
// in-process sbnav sim of the same mission and seed.

namespace {
namespace fs = std::filesystem;

int run(const std::string& args, std::string* output = nullptr) {
  const sbnav::test::Outcome r = sbnav::test::run_command(std::string(SBNAV_BINARY) + " " + args);
  if (output) *output = r.output;
  return r.status;
}

using sbnav::test::slurp;

std::set<std::string> shm_files() {
  std::set<std::string> s;
  for (const auto& f : fs::directory_iterator("/dev/shm")) {
    const std::string n = f.path().filename().string();
    if (n.find("fastrtps") != std::string::npos || n.find("fast_datasharing") != std::string::npos) s.insert(n);
  }
  return s;
}

fs::path temp_dir(const std::string& name) { return sbnav::test::fresh_temp_dir("sbnav_run", name); }

// Runs `mission` both ways and checks the DDS run against the in-process one.
void expect_run_matches_sim(const fs::path& mission, const fs::path& dir, std::size_t processes) {
  const auto shm_before = shm_files();
  std::string out;
  ASSERT_EQ(run("run " + mission.string() + " --seed 4 --out " + (dir / "run").string(), &out), 0) << out;
  ASSERT_EQ(run("sim " + mission.string() + " --seed 4 -q --out " + (dir / "sim").string(), &out), 0) << out;
  // Every estimate identical, bit for bit (estimates.csv prints shortest round-trip numbers).
  const std::string a = slurp(dir / "run" / "estimates.csv"), b = slurp(dir / "sim" / "estimates.csv");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "estimates differ between sbnav run and sbnav sim";
  auto ja = nlohmann::json::parse(slurp(dir / "run" / "summary.json"));
  auto jb = nlohmann::json::parse(slurp(dir / "sim" / "summary.json"));
  EXPECT_EQ(ja["vehicles"].dump(), jb["vehicles"].dump());
  // Nothing lost: every read topic has published == received.
  EXPECT_EQ(ja["messages_lost"], 0);
  int read_topics = 0;
  for (const auto& [topic, m] : ja["messages"].items()) {
    if (m["received"].is_null()) continue;
    ++read_topics;
    EXPECT_EQ(m["published"], m["received"]) << topic;
    EXPECT_GT(m["published"].get<long long>(), 0) << topic;
  }
  EXPECT_GE(read_topics, 5);
  // The recorder got every message of every topic, health and ground truth included.
  for (const auto& [topic, m] : ja["messages"].items()) EXPECT_EQ(m["recorded"], m["published"]) << topic;
  EXPECT_EQ(ja["bag"]["unrecorded"], 0);
  EXPECT_EQ(ja["bag"]["lost_by_sequence"], 0);
  EXPECT_TRUE(fs::exists(dir / "run" / "mission.mcap"));
  EXPECT_GT(ja["bag"]["messages"].get<long long>(), 1000);
  // ... and the bag was rendered, a pair of images per AUV.
  for (const auto& [vehicle, e] : ja["vehicles"].items()) {
    EXPECT_TRUE(fs::exists(dir / "run" / vehicle / "trajectory.png")) << vehicle;
    EXPECT_TRUE(fs::exists(dir / "run" / vehicle / "errors.png")) << vehicle;
  }
  ASSERT_EQ(ja["processes"].size(), processes);
  std::set<long long> pids;
  for (const auto& p : ja["processes"]) {
    EXPECT_EQ(p["exit"], "exit 0") << p["name"];
    EXPECT_EQ(p["restarts"], 0);
    pids.insert(p["pids"][0].get<long long>());
  }
  EXPECT_EQ(pids.size(), processes);  // each component in its own OS process
  // Participants deleted cleanly: no shared-memory file of the run is left.
  for (const auto& f : shm_files()) EXPECT_TRUE(shm_before.count(f)) << "left in /dev/shm: " << f;
}

TEST(RunOverDds, novik_bay_over_dds_equals_sbnav_sim_bit_for_bit_with_nothing_lost) {
  const fs::path d = temp_dir("novik");
  expect_run_matches_sim(SBNAV_SOURCE_DIR "/missions/novik_bay_2014.yaml", d, 4);  // sim + 2 worlds + recorder
  fs::remove_all(d);
}

TEST(RunOverDds, three_auvs_in_a_shared_world_over_dds_equal_sbnav_sim) {
  const fs::path d = temp_dir("multi");
  std::string yaml = slurp(SBNAV_SOURCE_DIR "/missions/multi_auv.yaml");
  const auto pos = yaml.find("duration_s: 7200");
  ASSERT_NE(pos, std::string::npos);
  yaml.replace(pos, 16, "duration_s: 1200");
  std::ofstream(d / "multi_short.yaml") << yaml;
  expect_run_matches_sim(d / "multi_short.yaml", d, 5);  // sim + one estimator per AUV + recorder
  EXPECT_TRUE(fs::exists(d / "run" / "overview.png"));
  fs::remove_all(d);
}

TEST(RunOverDds, invalid_mission_is_refused_before_any_process_starts) {
  const fs::path d = temp_dir("bad");
  std::ofstream(d / "bad.yaml") << "mission: bad\nduration_s: -1\n";
  std::string out;
  EXPECT_EQ(run("run " + (d / "bad.yaml").string() + " --out " + (d / "out").string(), &out), 2);
  EXPECT_NE(out.find("duration_s"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(d / "out" / "logs"));
  fs::remove_all(d);
}

// The pid the launch log gives for the latest start of `process` (0 if none yet).
long latest_pid(const fs::path& launch_log, const std::string& process) {
  const std::string text = slurp(launch_log);
  const std::regex re(process + ": started pid ([0-9]+)");
  long pid = 0;
  for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) pid = std::stol((*it)[1]);
  return pid;
}

// kill -9 of each estimator in turn during a run: the launcher restarts it, it resumes from
// its checkpoint, the simulator skips the instants it missed and reports them, the mission
// completes with every message recorded and nothing left in /dev/shm.
TEST(RunOverDds, kill_each_estimator_with_sigkill_restarts_it_and_the_mission_completes_with_the_gap_reported) {
  const fs::path dir = temp_dir("kill");
  const auto shm_before = shm_files();
  const fs::path out = dir / "run";
  int status = -1;
  std::string output;
  // novik_bay_2014: 935 s, one estimator process per filter world (ekf, pf); at 40x real time
  // it lasts about 23 s.
  std::thread runner([&] {
    status = run("run " SBNAV_SOURCE_DIR "/missions/novik_bay_2014.yaml --rate 40 --out " + out.string(), &output);
  });
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::pair<std::string, long>> killed;
  for (const auto& [name, at_s] : {std::pair<std::string, double>{"estimator_ekf_auv1", 6.0}, {"estimator_pf_auv1", 12.0}}) {
    std::this_thread::sleep_until(t0 + std::chrono::duration<double>(at_s));
    const long pid = latest_pid(out / "logs" / "launch.log", name);
    ASSERT_GT(pid, 0) << name << " not started after " << at_s << " s";
    ASSERT_EQ(::kill(static_cast<pid_t>(pid), SIGKILL), 0) << name;
    killed.emplace_back(name, pid);
  }
  runner.join();
  ASSERT_EQ(status, 0) << output;
  const auto j = nlohmann::json::parse(slurp(out / "summary.json"));
  for (const auto& [name, pid] : killed) {
    bool seen = false;
    for (const auto& p : j["processes"]) {
      if (p["name"] != name) continue;
      seen = true;
      EXPECT_EQ(p["restarts"], 1) << name;
      ASSERT_EQ(p["pids"].size(), 2u) << name;
      EXPECT_EQ(p["pids"][0].get<long>(), pid);
      EXPECT_EQ(p["exit"], "exit 0") << name << ": the restarted one ends cleanly";
    }
    EXPECT_TRUE(seen) << name;
  }
  // The gap: instants without an estimate, per estimator process, a few cycles at most.
  ASSERT_EQ(j["gaps"].size(), 2u) << j["gaps"].dump();
  for (const auto& g : j["gaps"]) {
    EXPECT_EQ(g["estimator_restarts"], 1);
    std::size_t skipped = 0;
    for (const auto& [e, ts] : g["skipped_instants_s"].items()) skipped = std::max(skipped, ts.size());
    EXPECT_GE(skipped, 1u) << g.dump();
    EXPECT_LE(skipped, 4u) << g.dump();
  }
  EXPECT_GT(j["gap_messages"].get<long long>(), 0) << "the dead estimator missed samples";
  EXPECT_EQ(j["messages_lost"], 0) << "nothing lost but the restarted readers' gap";
  // Resumed, not restarted from the dive point: the filters stay on the track (about 0.5 m
  // undisturbed; DR ends 41 m off).
  for (const std::string e : {"ekf", "pf"}) {
    EXPECT_LT(j["vehicles"]["auv1"][e]["final_m"].get<double>(), 3.0) << e;
    EXPECT_LT(j["vehicles"]["auv1"][e]["rms_m"].get<double>(), 3.0) << e;
  }
  const std::string log = slurp(out / "logs" / "estimator_ekf_auv1.log");
  EXPECT_NE(log.find("resuming from"), std::string::npos) << log;
  // Every message was recorded, the estimates of both instances of each estimator included.
  for (const auto& [topic, m] : j["messages"].items()) EXPECT_GE(m["recorded"], m["published"]) << topic;
  EXPECT_EQ(j["bag"]["unrecorded"], 0);
  for (const auto& f : shm_files()) EXPECT_TRUE(shm_before.count(f)) << "left in /dev/shm: " << f;
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);  // kept for a look when it failed
}

}  // namespace
