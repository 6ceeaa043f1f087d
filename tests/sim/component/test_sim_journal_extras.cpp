// The simulator's journal with extra states: they round-trip bit for bit (NaN too, any byte
// in a name), a journal of before extra states still reads, a damaged extra part is refused
// with the line.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "journal.hpp"

namespace fs = std::filesystem;
using sbnav::sim::Journal;
using sbnav::sim::JournalError;
using sbnav::sim::JournalRecord;

namespace {

fs::path temp_file(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sbnav_journal_x_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

JournalRecord with_extras(std::int64_t t) {
  sbnav::estimator::Estimate e;
  e.estimator = "ekf_aug";
  e.stamp_ns = t;
  e.x_m = {1.0 / 3.0, -2.0};
  e.p_m2 << 0.5, 0.0, 0.0, 0.25;
  e.extra = {{"speed_bias_mps", 0.01 / 3.0, 1e-5 / 7.0},
             {"heading_bias_rad", std::nan(""), INFINITY},
             {"odd name %\n\xCE\xA9", -1e-300, 0.0},
             {"", 1.0, 2.0}};
  return {0, "ekf_aug", t, e, false};
}

TEST(SimJournalExtras, extra_states_round_trip_bit_for_bit) {
  const fs::path p = temp_file("extras.txt");
  {
    Journal j(p.string(), "m", 1, "w");
    j.create();
    j.append(with_extras(5));
  }
  Journal j(p.string(), "m", 1, "w");
  const auto r = j.resume();
  ASSERT_EQ(r.size(), 1u);
  ASSERT_TRUE(r[0].estimate);
  const auto& got = r[0].estimate->extra;
  const auto want = with_extras(5).estimate->extra;
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].name, want[i].name);
    if (std::isnan(want[i].value)) EXPECT_TRUE(std::isnan(got[i].value));
    else EXPECT_EQ(got[i].value, want[i].value);
    EXPECT_EQ(got[i].sigma, want[i].sigma);
  }
  fs::remove_all(p.parent_path());
}

TEST(SimJournalExtras, a_journal_without_extras_reads_and_a_damaged_extra_part_is_refused) {
  const fs::path p = temp_file("old.txt");
  Journal j(p.string(), "m", 1, "w");
  const std::string header = "sbnav-sim-journal 1 m 1 w\n";
  std::ofstream(p) << header << "E 0 ekf 5 0x1p+0 0x0p+0 0x1p+0 0x0p+0 0x1p+0 0x0p+0 1 ;\n";
  auto r = j.resume();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(r[0].estimate->extra.empty());
  for (const std::string bad : {"X 2 a 0x1p+0 0x1p+0 ;", "X 1 a 0x1p+0 ;", "X 1 a%z 0x1p+0 0x1p+0 ;",
                                "X 1 a 0x1p+0 0x1p+0 0x1p+0", "X 0 ;"}) {
    std::ofstream(p) << header << "E 0 ekf 5 0x1p+0 0x0p+0 0x1p+0 0x0p+0 0x1p+0 0x0p+0 1 " << bad << "\n";
    Journal k(p.string(), "m", 1, "w");
    EXPECT_THROW(k.resume(), JournalError) << bad;
  }
  fs::remove_all(p.parent_path());
}

}  // namespace
