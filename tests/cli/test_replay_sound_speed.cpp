// A bag with a sound speed cast published during the mission (`sbnav soundspeed publish`, the
// CTD stand-in, into a paced `sbnav run`) replays bit for bit: the estimators apply the cast
// from its stamp on, and replay plays the bag's casts before the sensors.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "support/process.hpp"

namespace {
namespace fs = std::filesystem;

TEST(ReplaySoundSpeed, a_cast_published_mid_run_replays_with_zero_divergence) {
  ASSERT_EQ(setenv("SBNAV_DOMAIN", std::to_string(::getpid() % 200 + 10).c_str(), 1), 0);
  const fs::path dir = sbnav::test::fresh_temp_dir("sbnav_ssp", "replay");
  fs::create_directories(dir / "profiles");
  fs::copy_file(SBNAV_SOURCE_DIR "/missions/profiles/fig6_like.csv", dir / "profiles/fig6_like.csv");
  // missions/sound_speed.yaml, 30 min, its filters waiting for a CTD cast (`ctd`).
  std::string m = sbnav::test::slurp(SBNAV_SOURCE_DIR "/missions/sound_speed.yaml");
  m.replace(m.find("duration_s: 21600"), 17, "duration_s: 1800");
  const std::string plain = "range_model: {sigma_m: 0.0, fraction: 0.001}";
  for (std::size_t at; (at = m.find(plain)) != std::string::npos;)
    m.replace(at, plain.size(),
              "range_model: {sigma_m: 0.0, fraction: 0.001, sound_speed_assumed_mps: 1500, "
              "sound_speed_profile: ctd}");
  std::ofstream(dir / "mission.yaml") << m;

  const std::string bin = SBNAV_BINARY;
  sbnav::test::Outcome run;
  // 30 x real time: mission time 1200 s, the cast's stamp, comes about 40 s after the start.
  std::thread runner([&] {
    run = sbnav::test::run_command(bin + " run " + (dir / "mission.yaml").string() + " --out " +
                                   (dir / "run").string() + " --no-render --quiet --rate 30");
  });
  std::this_thread::sleep_for(std::chrono::seconds(3));
  for (const std::string world : {"ekf", "pf"}) {
    // The estimator of the world and the recorder.
    const auto sent = sbnav::test::run_command(
        bin + " soundspeed publish " + (dir / "profiles/fig6_like.csv").string() + " --auv auv1 --ns " +
        world + " --stamp-ns 1200000000000 --readers 2 --timeout 30");
    EXPECT_EQ(sent.status, 0) << world << ": " << sent.output;
  }
  runner.join();
  ASSERT_EQ(run.status, 0) << run.output;
  const auto replay = sbnav::test::run_command(bin + " replay " + (dir / "run/mission.mcap").string() +
                                               " --out " + (dir / "replay").string());
  EXPECT_EQ(replay.status, 0) << replay.output;
  EXPECT_NE(replay.output.find("played 2 sound speed profiles first"), std::string::npos) << replay.output;
  EXPECT_NE(replay.output.find("divergence within the tolerance (0 m)"), std::string::npos) << replay.output;
  fs::remove_all(dir);
}

}  // namespace
