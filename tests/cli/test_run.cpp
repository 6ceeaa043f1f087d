#include <gtest/gtest.h>
#include <sys/wait.h>
#include <signal.h>

#include <chrono>
#include <regex>
#include <set>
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
  // The bag is on the mission clock: it spans the mission from its start (log_time is each
  // message's mission stamp), not the seconds of wall time the run took.
  std::string info_out;
  ASSERT_EQ(run("bag info --json " + (dir / "run" / "mission.mcap").string(), &info_out), 0) << info_out;
  const auto info = nlohmann::json::parse(info_out.substr(info_out.find('{')));
  EXPECT_EQ(info["clock"], "mission");
  EXPECT_EQ(info["clock_inferred"], false);
  EXPECT_LE(info["start_time_ns"].get<long long>(), 1'000'000'000) << "mission time starts at 0";
  EXPECT_GT(info["duration_s"].get<double>(), 10.0 * ja["launch_wall_s"].get<double>())
      << "a mission simulated faster than real time spans its mission time";
  // ... and the bag was rendered, a pair of images per AUV.
  for (const auto& [vehicle, e] : ja["vehicles"].items()) {
    EXPECT_TRUE(fs::exists(dir / "run" / vehicle / "trajectory.png")) << vehicle;
    EXPECT_TRUE(fs::exists(dir / "run" / vehicle / "errors.png")) << vehicle;
  }
  // The folder shows the results; the processes' machinery is in internal/.
  for (const auto& f : fs::directory_iterator(dir / "run")) {
    const std::string n = f.path().filename().string();
    const bool result = n == "summary.json" || n == "estimates.csv" || n == "mission.mcap" || n == "bound.json" ||
                        n == "logs" || n == "internal" || n == "overview.png" ||
                        ja["vehicles"].contains(n);
    EXPECT_TRUE(result) << "not a result in the run folder: " << n;
  }
  EXPECT_TRUE(fs::exists(dir / "run" / "internal" / "params" / "sim.yaml"));
  EXPECT_TRUE(fs::exists(dir / "run" / "internal" / "stats-sim.json"));
  EXPECT_TRUE(fs::exists(dir / "run" / "internal" / "stats-recorder.json"));
  // Every estimator measured how long its measured ranges took to reach a published estimate.
  int estimators = 0;
  for (const auto& f : fs::directory_iterator(dir / "run" / "internal")) {
    const std::string n = f.path().filename().string();
    if (n.rfind("stats-estimator_", 0) != 0) continue;
    ++estimators;
    const auto st = nlohmann::json::parse(slurp(f.path()));
    const auto& lat = st.at("range_to_estimate_latency");
    long long ranges_received = 0;
    for (const auto& [topic, count] : st.at("received").items())
      if (topic.size() > 6 && topic.compare(topic.size() - 6, 6, "/range") == 0) ranges_received += count.get<long long>();
    EXPECT_GT(lat.at("ranges").get<long long>(), 0) << n;
    EXPECT_LE(lat.at("ranges").get<long long>(), ranges_received) << n << ": more latencies than ranges";
    EXPECT_LE(lat.at("p50_us").get<double>(), lat.at("p99_us").get<double>()) << n;
    EXPECT_LE(lat.at("p99_us").get<double>(), lat.at("max_us").get<double>()) << n;
    EXPECT_GE(lat.at("min_us").get<double>(), 0.0) << n;
  }
  EXPECT_GT(estimators, 0);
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

// The simulator's realism options (current, DVL water-track then bottom-track, guidance by DR)
// live in the simulator only; the estimators see them through the sensor topics alone.
TEST(RunOverDds, current_drift_over_dds_equals_sbnav_sim_bit_for_bit_with_nothing_lost) {
  const fs::path d = temp_dir("current_drift");
  expect_run_matches_sim(SBNAV_SOURCE_DIR "/missions/current_drift.yaml", d, 6);  // sim + 4 worlds (ekf, pf, ekf_aug, pf_aug) + recorder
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

// A bad Fast DDS log level would make every process fail at its first participant (and be
// restarted in vain): sbnav run says so once and starts nothing.
TEST(RunOverDds, bad_dds_log_level_is_refused_before_any_process_starts) {
  const fs::path d = temp_dir("badlog");
  const auto r = sbnav::test::run_command("SBNAV_DDS_LOG=verbose " + std::string(SBNAV_BINARY) + " run " SBNAV_SOURCE_DIR
                                          "/missions/novik_bay_2014.yaml --out " + (d / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("SBNAV_DDS_LOG must be error, warning or info, not 'verbose'"), std::string::npos) << r.output;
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

// Each killed instance's SHM ports (a metatraffic and a user port per participant) were held by
// the launcher, so no later instance took one over: no port is held twice.
void expect_ports_held(const nlohmann::json& p, std::size_t kills) {
  if (kills == 0) {
    EXPECT_FALSE(p.contains("shm_ports_held")) << p.dump();
    return;
  }
  ASSERT_TRUE(p.contains("shm_ports_held")) << p.dump();
  const auto ports = p["shm_ports_held"].get<std::vector<unsigned>>();
  EXPECT_GE(ports.size(), 2 * kills) << p.dump();
  EXPECT_EQ(std::set<unsigned>(ports.begin(), ports.end()).size(), ports.size()) << "a port reused: " << p.dump();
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
      expect_ports_held(p, 1);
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

// Kills `names` (each at its time after the start, by the pid the launch log gives) during a
// paced run of novik_bay_2014 (935 s at 40x real time: about 23 s); returns the pids killed.
std::vector<std::pair<std::string, long>> run_killing(const fs::path& out, const std::vector<std::pair<std::string, double>>& names,
                                                     int* status, std::string* output) {
  std::thread runner([&] {
    *status = run("run " SBNAV_SOURCE_DIR "/missions/novik_bay_2014.yaml --rate 40 --out " + out.string(), output);
  });
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::pair<std::string, long>> killed;
  for (const auto& [name, at_s] : names) {
    std::this_thread::sleep_until(t0 + std::chrono::duration<double>(at_s));
    const long pid = latest_pid(out / "logs" / "launch.log", name);
    if (pid <= 0 || ::kill(static_cast<pid_t>(pid), SIGKILL) != 0) {
      ADD_FAILURE() << name << " not running after " << at_s << " s";
      continue;
    }
    killed.emplace_back(name, pid);
  }
  runner.join();
  return killed;
}

void expect_restarted(const nlohmann::json& summary, const std::string& name, std::size_t kills) {
  for (const auto& p : summary["processes"]) {
    if (p["name"] != name) continue;
    EXPECT_EQ(p["restarts"], kills) << name;
    EXPECT_EQ(p["pids"].size(), kills + 1) << name;
    EXPECT_EQ(p["exit"], "exit 0") << name << ": the last instance ends cleanly";
    expect_ports_held(p, kills);
    return;
  }
  ADD_FAILURE() << "no process " << name << " in " << summary["processes"].dump();
}

// kill -9 of the simulator, twice: the launcher restarts it, it replays the mission silently
// up to the end of its journal and goes on; the estimators drop what they already had and
// re-send their last instant. The mission ends with the numbers of an unbroken run, bit for bit.
TEST(RunOverDds, kill_the_simulator_with_sigkill_twice_and_the_mission_ends_bit_for_bit_as_unbroken) {
  const fs::path dir = temp_dir("kill_sim");
  const auto shm_before = shm_files();
  int status = -1;
  std::string output;
  const auto killed = run_killing(dir / "run", {{"sim", 7.0}, {"sim", 14.0}}, &status, &output);
  ASSERT_EQ(killed.size(), 2u);
  ASSERT_EQ(status, 0) << output;
  std::string out;
  ASSERT_EQ(run("sim " SBNAV_SOURCE_DIR "/missions/novik_bay_2014.yaml -q --out " + (dir / "sim").string(), &out), 0) << out;
  const std::string a = slurp(dir / "run" / "estimates.csv"), b = slurp(dir / "sim" / "estimates.csv");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "estimates differ from sbnav sim after the simulator's restarts";
  const auto j = nlohmann::json::parse(slurp(dir / "run" / "summary.json"));
  const auto js = nlohmann::json::parse(slurp(dir / "sim" / "summary.json"));
  EXPECT_EQ(j["vehicles"].dump(), js["vehicles"].dump());
  expect_restarted(j, "sim", 2);
  EXPECT_EQ(j["simulator"]["restarts"], 2);
  // The last instance resumed both worlds from their journals, past the first kill.
  ASSERT_EQ(j["simulator"]["resumed"].size(), 2u) << j["simulator"].dump();
  for (const auto& r : j["simulator"]["resumed"]) {
    EXPECT_GT(r["records_replayed"].get<long long>(), 20) << r.dump();
    EXPECT_GT(r["resumed_at_s"].get<double>(), 7.0 * 40 * 0.5) << r.dump();
  }
  // The estimators ran through: never restarted, each re-sent its last instant to the new
  // simulators and dropped the samples sent twice.
  for (const std::string e : {"estimator_ekf_auv1", "estimator_pf_auv1"}) {
    expect_restarted(j, e, 0);
    for (const auto& p : j["processes"])
      if (p["name"] == e) {
        EXPECT_GT(p["republished"].get<long long>(), 0) << p.dump();
        EXPECT_GT(p["inputs_repeated"].get<long long>(), 0) << p.dump();
      }
  }
  // Accounting: what an estimator received beyond what the simulators published (the last
  // instance's plus the samples it replayed silently) is exactly what it dropped as repeats.
  for (const std::string w : {"ekf", "pf"}) {
    long long extra = 0;
    for (const std::string t : {"dvl", "attitude", "depth", "range"}) {
      const auto& m = j["messages"]["rt/sbnav/" + w + "/auv1/" + t];
      extra += m["received"].get<long long>() - m["published"].get<long long>();
    }
    for (const auto& p : j["processes"])
      if (p["name"] == "estimator_" + w + "_auv1") {
        EXPECT_EQ(p["inputs_repeated"].get<long long>(), extra) << w;
      }
    EXPECT_TRUE(j["messages"]["rt/sbnav/" + w + "/auv1/nav"].contains("received_by_earlier_simulators"));
  }
  EXPECT_TRUE(j["gaps"].empty()) << j["gaps"].dump();
  EXPECT_EQ(j["messages_lost"], 0);
  // Every message recorded (the repeats of the resumed simulators twice).
  for (const auto& [topic, m] : j["messages"].items()) EXPECT_GE(m["recorded"], m["published"]) << topic;
  EXPECT_EQ(j["bag"]["unrecorded"], 0);
  for (const auto& f : shm_files()) EXPECT_TRUE(shm_before.count(f)) << "left in /dev/shm: " << f;
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

// kill -9 of the recorder: the launcher restarts it and it continues in mission.1.mcap; the
// cut mission.mcap is recovered (the original kept as mission.cut.mcap), the mission's
// numbers are unchanged and what the recorder missed while dead is reported, not hidden.
TEST(RunOverDds, kill_the_recorder_with_sigkill_and_the_bag_is_recovered_and_continued) {
  const fs::path dir = temp_dir("kill_rec");
  const auto shm_before = shm_files();
  int status = -1;
  std::string output;
  const auto killed = run_killing(dir / "run", {{"recorder", 9.0}}, &status, &output);
  ASSERT_EQ(killed.size(), 1u);
  ASSERT_EQ(status, 0) << output;
  std::string out;
  ASSERT_EQ(run("sim " SBNAV_SOURCE_DIR "/missions/novik_bay_2014.yaml -q --out " + (dir / "sim").string(), &out), 0) << out;
  EXPECT_TRUE(slurp(dir / "run" / "estimates.csv") == slurp(dir / "sim" / "estimates.csv"));
  const auto j = nlohmann::json::parse(slurp(dir / "run" / "summary.json"));
  expect_restarted(j, "recorder", 1);
  EXPECT_EQ(j["bag"]["recorder_restarts"], 1);
  const auto& files = j["bag"]["files"];
  ASSERT_EQ(files.size(), 2u) << files.dump();
  EXPECT_EQ(files[0]["recovered"], true) << files[0].dump();
  EXPECT_TRUE(fs::exists(dir / "run" / "mission.cut.mcap"));
  EXPECT_EQ(files[1]["recovered"], false) << "the second recorder closed its file";
  for (const auto& f : files) EXPECT_GT(f["messages"].get<long long>(), 1000) << f.dump();
  // Lost with the dead recorder: at most the last second of mission time before the kill and
  // what was published until the new one matched (a few seconds at 40x), all of it reported.
  const long long gap = j["bag"]["recording_gap_messages"].get<long long>();
  EXPECT_GT(gap, 0);
  long long published = 0;
  for (const auto& [topic, m] : j["messages"].items()) published += m["published"].get<long long>();
  EXPECT_LT(gap, published / 4) << "the gap is " << gap << " of " << published;
  EXPECT_EQ(j["messages_lost"], 0) << "the estimators and the simulator lost nothing";
  for (const auto& f : shm_files()) EXPECT_TRUE(shm_before.count(f)) << "left in /dev/shm: " << f;
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

}  // namespace
