// The recorder's output names: {date} folders of a vehicle, and the next free file of a restart.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "recorder_component.hpp"

namespace {
namespace fs = std::filesystem;
using sbnav::recorder::expand_date;
using sbnav::recorder::next_free_path;

TEST(RecorderPaths, date_is_the_utc_day_of_the_start) {
  // 2026-12-22T23:59:59Z and one second later.
  EXPECT_EQ(expand_date("/var/lib/sbnav/bags/{date}/auv/mission.mcap", 1797983999),
            "/var/lib/sbnav/bags/2026-12-22/auv/mission.mcap");
  EXPECT_EQ(expand_date("{date}/{date}.json", 1797984000), "2026-12-23/2026-12-23.json");
  EXPECT_EQ(expand_date("bags/auv/mission.mcap", 1797984000), "bags/auv/mission.mcap");
  EXPECT_EQ(expand_date("{dat}/x", 0), "{dat}/x");
}

TEST(RecorderPaths, a_restart_continues_in_the_next_free_file) {
  const fs::path d = fs::temp_directory_path() / ("sbnav_recorder_paths_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  EXPECT_EQ(next_free_path((d / "mission.mcap").string()), (d / "mission.mcap").string());
  std::ofstream(d / "mission.mcap") << "x";
  EXPECT_EQ(next_free_path((d / "mission.mcap").string()), (d / "mission.1.mcap").string());
  std::ofstream(d / "mission.1.mcap") << "x";
  EXPECT_EQ(next_free_path((d / "mission.mcap").string()), (d / "mission.2.mcap").string());
  fs::remove_all(d);
}

}  // namespace
