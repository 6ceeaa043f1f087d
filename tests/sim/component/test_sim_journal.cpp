// The simulator's journal (sim/component/journal.hpp): exact round trip, a record cut by a
// kill, and refusal of a foreign or corrupt journal.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "journal.hpp"

namespace fs = std::filesystem;
using sbnav::sim::Journal;
using sbnav::sim::JournalError;
using sbnav::sim::JournalRecord;

namespace {

fs::path temp_file(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sbnav_journal_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

JournalRecord estimate(std::size_t auv, const std::string& name, std::int64_t t, double x) {
  sbnav::estimator::Estimate e;
  e.estimator = name;
  e.stamp_ns = t;
  e.x_m = {x, -x / 3.0};  // not exact in decimal
  e.p_m2 << 0.1 + x, 1e-300, 1e-300, 7.0 / 3.0;
  e.n_eff = name == "pf" ? 1234.5678 : std::nan("");
  e.initialised = x > 0.5;
  return {auv, name, t, e, false};
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SimJournal, records_round_trip_bit_for_bit_and_appending_continues) {
  const fs::path p = temp_file("round_trip.txt");
  {
    Journal j(p.string(), "novik", 7, "ekf");
    j.create();
    j.append(estimate(0, "ekf", 5'000'000'000, 0.123456789012345678));
    j.append({1, "pf", 10'000'000'000, std::nullopt, true});
    j.append(estimate(1, "pf", -20, 1e17 / 3.0));
  }
  Journal j(p.string(), "novik", 7, "ekf");
  auto r = j.resume();
  ASSERT_EQ(r.size(), 3u);
  const auto want = estimate(0, "ekf", 5'000'000'000, 0.123456789012345678);
  ASSERT_TRUE(r[0].estimate);
  EXPECT_EQ(r[0].auv, 0u);
  EXPECT_EQ(r[0].estimator, "ekf");
  EXPECT_EQ(r[0].t_ns, 5'000'000'000);
  EXPECT_EQ(r[0].estimate->x_m, want.estimate->x_m);
  EXPECT_EQ(r[0].estimate->p_m2, want.estimate->p_m2);
  EXPECT_TRUE(std::isnan(r[0].estimate->n_eff));
  EXPECT_TRUE(r[0].estimate->initialised == want.estimate->initialised);
  EXPECT_FALSE(r[1].estimate);
  EXPECT_TRUE(r[1].restart);
  EXPECT_EQ(r[1].t_ns, 10'000'000'000);
  ASSERT_TRUE(r[2].estimate);
  EXPECT_EQ(r[2].estimate->x_m.x(), 1e17 / 3.0);
  EXPECT_EQ(r[2].estimate->n_eff, 1234.5678);
  EXPECT_EQ(r[2].t_ns, -20);
  // A resumed journal goes on where it ended.
  j.append({0, "ekf", 15'000'000'000, std::nullopt, false});
  Journal again(p.string(), "novik", 7, "ekf");
  EXPECT_EQ(again.resume().size(), 4u);
  fs::remove_all(p.parent_path());
}

// kill -9 in the middle of a write leaves a last line without its newline: dropped, and cut
// off the file so that the next record starts on a line of its own.
TEST(SimJournal, a_record_cut_by_a_kill_is_dropped_and_cut_off) {
  const fs::path p = temp_file("cut.txt");
  {
    Journal j(p.string(), "m", 1, "shared");
    j.create();
    j.append(estimate(0, "ekf", 1, 1.0));
  }
  std::ofstream(p, std::ios::app) << "E 0 pf 1 0x1p+0";  // no newline
  {
    Journal j(p.string(), "m", 1, "shared");
    EXPECT_EQ(j.resume().size(), 1u);
    j.append(estimate(0, "pf", 1, 2.0));
  }
  Journal j(p.string(), "m", 1, "shared");
  const auto r = j.resume();
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[1].estimator, "pf");
  EXPECT_EQ(r[1].estimate->x_m.x(), 2.0);
  fs::remove_all(p.parent_path());
}

TEST(SimJournal, a_missing_or_empty_journal_starts_a_new_one) {
  const fs::path p = temp_file("missing.txt");
  fs::remove(p);
  {
    Journal j(p.string(), "m", 1, "w");
    EXPECT_TRUE(j.resume().empty());
    j.append(estimate(0, "ekf", 1, 1.0));
  }
  EXPECT_EQ(slurp(p).rfind("sbnav-sim-journal 1 m 1 w\n", 0), 0u) << slurp(p);
  std::ofstream(p, std::ios::trunc) << "sbnav-sim-jou";  // the header itself cut
  Journal j(p.string(), "m", 1, "w");
  EXPECT_TRUE(j.resume().empty());
  EXPECT_EQ(slurp(p), "sbnav-sim-journal 1 m 1 w\n");
  fs::remove_all(p.parent_path());
}

TEST(SimJournal, a_journal_of_another_run_or_a_corrupt_one_is_refused_with_the_line) {
  const fs::path p = temp_file("foreign.txt");
  {
    Journal j(p.string(), "m", 1, "w");
    j.create();
    j.append(estimate(0, "ekf", 1, 1.0));
  }
  for (const auto& [mission, seed, world] : {std::tuple<std::string, int, std::string>{"other", 1, "w"}, {"m", 2, "w"}, {"m", 1, "pf"}}) {
    Journal j(p.string(), mission, static_cast<std::uint64_t>(seed), world);
    try {
      j.resume();
      ADD_FAILURE() << "accepted a journal of mission m seed 1 world w as " << mission << " " << seed << " " << world;
    } catch (const JournalError& e) {
      EXPECT_NE(std::string(e.what()).find("another run"), std::string::npos) << e.what();
    }
  }
  const std::string good = slurp(p);
  for (const std::string bad : {"E 0 ekf 1 0x1p+0\n", "X 1 2 3\n", "E 0 ekf 1 zero 0 0 0 0 0 0 ;\n",
                                "S 0 ekf 99999999999999999999 0\n", "E -1 ekf 1 0 0 0 0 0 0 0 ;\n",
                                "E 0 ekf 1 0 0 0 0 0 0 2 ;\n", "S 0  1 0\n", "E 0 ekf 1 0 0 0 0 0 0 1 x\n"}) {
    std::ofstream(p, std::ios::trunc) << good << bad << good.substr(good.find('\n') + 1);
    Journal j(p.string(), "m", 1, "w");
    try {
      j.resume();
      ADD_FAILURE() << "accepted " << bad;
    } catch (const JournalError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string() + ":3:"), std::string::npos) << bad << ": " << e.what();
    }
  }
  Journal j(p.string(), "m", 1, "w");
  j.create();
  EXPECT_THROW(j.append({0, "bad name", 1, std::nullopt, false}), JournalError);
  fs::remove_all(p.parent_path());
}

}  // namespace
