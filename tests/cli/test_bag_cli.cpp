// sbnav bag as a user runs it: record in a process killed with -9 and recover; info and cat on
// our bags, on MCAP files written by other tools, and on damaged files.

#include <gtest/gtest.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/runtime/launch/shm_cleaner.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "support/process.hpp"

namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace sbnav;

const bool kDomain = [] {
  ::setenv("SBNAV_DOMAIN", std::to_string(150 + (::getpid() + 41) % 80).c_str(), 1);
  return true;
}();

using test::Outcome;

Outcome sbnav_cmd(const std::string& args) { return test::run_command(std::string(SBNAV_BINARY) + " " + args); }

fs::path temp_dir(const std::string& name) { return test::fresh_temp_dir("sbnav_bag", name); }

/// Waits (at most `limit`) until this process maps no Fast DDS file in /dev/shm. A deleted
/// participant's views of other processes' segments are released by Fast DDS's watchdog
/// thread, up to about a second after the deletion returns. Until then this process itself
/// "uses" a killed peer's segment, so a ShmCleaner keeps it, and nobody removes it later.
void wait_until_no_fastdds_file_is_mapped_here(std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  for (;;) {
    std::ifstream maps("/proc/self/maps");
    bool mapped = false;
    for (std::string line; !mapped && std::getline(maps, line);) {
      mapped = line.find("/dev/shm/fastrtps_") != std::string::npos;
    }
    if (!mapped || std::chrono::steady_clock::now() >= deadline) return;
    std::this_thread::sleep_for(50ms);
  }
}

const fs::path kConformance = fs::path(SBNAV_SOURCE_DIR) / ".." / "shared" / "data" / "mcap_conformance";

TEST(BagCli, recorder_killed_with_sigkill_loses_at_most_the_last_second_of_mission_time) {
  (void)kDomain;
  const fs::path d = temp_dir("kill");
  // The recorder killed below leaves its shared memory behind, as any process killed by -9:
  // removed at the end like the launcher does (only files nobody has open or mapped). Nothing
  // is restarted here, so its ports are removed too, not held.
  runtime::launch::ShmHygiene hygiene;
  hygiene.hold_dead_ports = false;
  runtime::launch::ShmCleaner shm(hygiene);
  shm.snapshot();
  const std::string topic = "rt/sbnav/killtest" + std::to_string(::getpid()) + "/auv1/nav";
  const pid_t rec = ::fork();
  if (rec == 0) {
    ::setpgid(0, 0);
    const std::string out = (d / "cut.mcap").string();
    ::execl(SBNAV_BINARY, SBNAV_BINARY, "bag", "record", topic.c_str(), "-o", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::int64_t last_acked_ns = 0;
  {
    runtime::dds::Participant p("kill_test_writer");
    runtime::dds::Writer<msg::NavEstimate, msg::NavEstimatePubSubType> w(p, topic);
    ASSERT_TRUE(w.wait_for_readers(1, 20s)) << "recorder not discovered";
    // 300 s of mission time at 10 Hz; the recorder acknowledges as it goes.
    for (int k = 0; k < 3000; ++k) {
      msg::NavEstimate e;
      e.stamp_ns(static_cast<long long>(k) * 100'000'000);
      e.estimator("pf");
      e.x_m(k);
      w.write(e);
      if (k % 500 == 499) std::this_thread::sleep_for(20ms);  // a few wall-clock chunks too
    }
    ASSERT_TRUE(w.wait_for_acknowledgments(10s));
    last_acked_ns = 2999ll * 100'000'000;
    std::this_thread::sleep_for(300ms);  // the recorder's callbacks have written them
    ::kill(rec, SIGKILL);
    int st = 0;
    ::waitpid(rec, &st, 0);
    ASSERT_TRUE(WIFSIGNALED(st));
  }
  const fs::path cut = d / "cut.mcap", fixed = d / "fixed.mcap";
  ASSERT_TRUE(fs::exists(cut));
  // The cut file has no summary and no footer: info says so or reads it by scanning, never crashes.
  const Outcome info_cut = sbnav_cmd("bag info " + cut.string());
  EXPECT_NE(info_cut.status, 0) << info_cut.output;  // truncated: exit 1 with the offset
  EXPECT_NE(info_cut.output.find("offset"), std::string::npos) << info_cut.output;
  const Outcome r = sbnav_cmd("bag recover " + cut.string() + " -o " + fixed.string());
  ASSERT_EQ(r.status, 0) << r.output;
  auto reader = recorder::mcap::open_mcap_reader(fixed.string());
  std::vector<std::int64_t> stamps;
  std::uint32_t expect_seq = 1;
  reader->read([&](const recorder::storage::MessageView& m) {
    msg::NavEstimatePubSubType pst;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(m.size));
    std::memcpy(payload.data, m.data, m.size);
    payload.length = static_cast<uint32_t>(m.size);
    msg::NavEstimate e;
    EXPECT_TRUE(pst.deserialize(&payload, &e));
    EXPECT_EQ(m.sequence, expect_seq++);  // a gapless prefix of what was sent
    stamps.push_back(e.stamp_ns());
    return true;
  });
  ASSERT_FALSE(stamps.empty());
  // Everything up to the last second of mission time before the kill survived.
  EXPECT_GE(stamps.back(), last_acked_ns - 1'000'000'000) << "kept " << stamps.size() << " of 3000";
  const Outcome info = sbnav_cmd("bag info " + fixed.string() + " --json");
  ASSERT_EQ(info.status, 0) << info.output;
  wait_until_no_fastdds_file_is_mapped_here(5s);
  shm.clean();
  fs::remove_all(d);
}

// A vehicle's bag folder under its cap: the oldest files go first, a bag being written stays,
// the folders left empty go, and a bad size is a usage error.
TEST(BagCli, prune_removes_the_oldest_files_until_the_folder_fits_its_cap) {
  const fs::path d = temp_dir("prune");
  const auto now = fs::file_time_type::clock::now();
  const auto make = [&](const std::string& rel, std::size_t bytes, double age_h) {
    fs::create_directories((d / rel).parent_path());
    std::ofstream(d / rel, std::ios::binary) << std::string(bytes, 'x');
    fs::last_write_time(d / rel, now - std::chrono::seconds(static_cast<long>(age_h * 3600)));
  };
  make("2026-12-19/auv/mission.mcap", 4000, 72);
  make("2026-12-19/auv/stats-recorder.json", 100, 72);
  make("2026-12-20/auv/mission.mcap", 4000, 48);
  make("2026-12-21/auv/mission.mcap", 4000, 24);
  make("2026-12-22/auv/mission.mcap", 4000, 0);  // being written
  const Outcome dry = sbnav_cmd("bag prune " + d.string() + " --max-size 9000 --dry-run");
  EXPECT_EQ(dry.status, 0) << dry.output;
  EXPECT_NE(dry.output.find("would remove"), std::string::npos) << dry.output;
  EXPECT_TRUE(fs::exists(d / "2026-12-19/auv/mission.mcap")) << "a dry run removes nothing";
  const Outcome r = sbnav_cmd("bag prune " + d.string() + " --max-size 9000");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(d / "2026-12-19")) << "oldest first, and its folder when empty";
  EXPECT_FALSE(fs::exists(d / "2026-12-20/auv/mission.mcap"));
  EXPECT_TRUE(fs::exists(d / "2026-12-21/auv/mission.mcap")) << "8000 B fit the 9000 B cap";
  EXPECT_TRUE(fs::exists(d / "2026-12-22/auv/mission.mcap"));
  // A cap below the bag being written: everything older goes, the recent file stays, exit 1.
  const Outcome over = sbnav_cmd("bag prune " + d.string() + " --max-size 1K");
  EXPECT_EQ(over.status, 1) << over.output;
  EXPECT_NE(over.output.find("still over its cap"), std::string::npos) << over.output;
  EXPECT_FALSE(fs::exists(d / "2026-12-21"));
  EXPECT_TRUE(fs::exists(d / "2026-12-22/auv/mission.mcap"));
  EXPECT_EQ(sbnav_cmd("bag prune " + d.string() + " --max-size 1K --min-age-s 0").status, 0);
  EXPECT_FALSE(fs::exists(d / "2026-12-22/auv/mission.mcap"));
  EXPECT_TRUE(fs::exists(d)) << "never the folder itself";
  for (const std::string bad : {"--max-size 20X", "--max-size -1G", "--max-size ''", "--max-size 1G --min-age-s -5"}) {
    const Outcome b = sbnav_cmd("bag prune " + d.string() + " " + bad);
    EXPECT_EQ(b.status, 2) << bad << ": " << b.output;
  }
  const Outcome missing = sbnav_cmd("bag prune " + (d / "none").string() + " --max-size 1G");
  EXPECT_EQ(missing.status, 2) << missing.output;
  EXPECT_NE(missing.output.find("is not a folder"), std::string::npos) << missing.output;
  EXPECT_EQ(sbnav_cmd("bag prune " + d.string() + " --max-size 20G").status, 0);
  EXPECT_EQ(sbnav_cmd("bag prune " + d.string() + " --max-size 1.5GiB").status, 0);
  fs::remove_all(d);
}

// What sbnav@.service runs before each start: a bag its recorder did not close (the launcher
// killed, a power cut) is recovered in place, the original kept as <stem>.cut.mcap; closed
// bags, other hosts' folders and bags still being written are left alone.
TEST(BagCli, recover_cut_in_repairs_unclosed_bags_in_place_and_leaves_the_rest) {
  const fs::path d = temp_dir("recover_cut_in");
  const fs::path data = fs::path(SBNAV_SOURCE_DIR) / "tests/data/bags";
  fs::create_directories(d / "2026-12-22/auv");
  fs::create_directories(d / "2026-12-22/asv");
  fs::copy_file(data / "small_zstd.mcap", d / "2026-12-22/auv/mission.mcap");
  fs::copy_file(data / "small_truncated.mcap", d / "2026-12-22/auv/mission.1.mcap");
  fs::copy_file(data / "small_truncated.mcap", d / "2026-12-22/asv/mission.mcap");
  // Recent: left alone at the default --min-age-s (a recorder may still be writing it).
  const Outcome fresh = sbnav_cmd("bag recover --cut-in " + d.string());
  EXPECT_EQ(fresh.status, 0) << fresh.output;
  EXPECT_FALSE(fs::exists(d / "2026-12-22/auv/mission.1.cut.mcap")) << fresh.output;
  const Outcome r = sbnav_cmd("bag recover --cut-in " + d.string() + " --folder auv --min-age-s 0");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "2026-12-22/auv/mission.1.cut.mcap")) << r.output;
  EXPECT_EQ(sbnav_cmd("bag info " + (d / "2026-12-22/auv/mission.1.mcap").string()).status, 0) << "recovered in place";
  EXPECT_FALSE(fs::exists(d / "2026-12-22/auv/mission.cut.mcap")) << "a closed bag is left alone";
  EXPECT_FALSE(fs::exists(d / "2026-12-22/asv/mission.cut.mcap")) << "another host's folder is left alone";
  // Run again: nothing left to do, and the .cut.mcap originals are never taken for bags.
  const Outcome again = sbnav_cmd("bag recover --cut-in " + d.string() + " --min-age-s 0 --json");
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_TRUE(fs::exists(d / "2026-12-22/asv/mission.cut.mcap")) << "without --folder, every host's";
  EXPECT_FALSE(fs::exists(d / "2026-12-22/auv/mission.1.cut.cut.mcap"));
  EXPECT_EQ(sbnav_cmd("bag recover --cut-in " + (d / "none").string()).status, 2);
  EXPECT_EQ(sbnav_cmd("bag recover --cut-in " + d.string() + " x.mcap").status, 2);
  EXPECT_EQ(sbnav_cmd("bag recover --cut-in " + d.string() + " --min-age-s -1").status, 2);
  EXPECT_EQ(sbnav_cmd("bag recover").status, 2);
  fs::remove_all(d);
}

TEST(BagCli, info_and_cat_read_files_written_by_other_tools) {
  if (!fs::exists(kConformance)) GTEST_SKIP() << "no " << kConformance << " (../shared beside the checkout)";
  for (const std::string f : {"OneMessage.mcap", "OneMessage-ch-chx-mx-pad-rch-rsh-st-sum.mcap",
                              "TenMessages-ch-chx-mx-rch-rsh-st-sum.mcap",
                              "OneSchemalessMessage-ch-chx-mx-st-sum.mcap"}) {
    const Outcome info = sbnav_cmd("bag info " + (kConformance / f).string() + " --json");
    ASSERT_EQ(info.status, 0) << f << ": " << info.output;
    const auto j = nlohmann::json::parse(info.output);
    EXPECT_EQ(j["message_count"].get<int>(), f.rfind("Ten", 0) == 0 ? 10 : 1) << f;
    // Their schemas are placeholders: cat shows size and bytes, not an error.
    const Outcome cat = sbnav_cmd("bag cat " + (kConformance / f).string() + " --json");
    EXPECT_EQ(cat.status, 0) << f << ": " << cat.output;
    EXPECT_NE(cat.output.find("\"not_decoded\""), std::string::npos) << cat.output;
  }
}

TEST(BagCli, damaged_files_give_a_clear_error_with_the_offset_and_exit_1) {
  const fs::path d = temp_dir("damaged");
  std::ofstream(d / "garbage.mcap") << "this is not an mcap file at all, not even close";
  const Outcome g = sbnav_cmd("bag info " + (d / "garbage.mcap").string());
  EXPECT_EQ(g.status, 1) << g.output;
  EXPECT_NE(g.output.find("offset"), std::string::npos) << g.output;
  std::ofstream(d / "empty.mcap").close();
  EXPECT_EQ(sbnav_cmd("bag info " + (d / "empty.mcap").string()).status, 1);
  EXPECT_EQ(sbnav_cmd("bag info " + (d / "missing.mcap").string()).status, 1);
  EXPECT_EQ(sbnav_cmd("bag cat " + (d / "garbage.mcap").string()).status, 1);
  EXPECT_EQ(sbnav_cmd("bag recover " + (d / "garbage.mcap").string() + " -o " + (d / "x.mcap").string()).status, 1);
  EXPECT_EQ(sbnav_cmd("bag frobnicate").status, 2);
  EXPECT_EQ(sbnav_cmd("bag play " + (d / "garbage.mcap").string()).status, 2);
  EXPECT_EQ(sbnav_cmd("bag record -o " + (d / "r.mcap").string() + " --compression brotli").status, 2);
  for (const std::string c : {"bag --help", "bag record --help", "bag play --help", "bag info --help",
                              "bag cat --help", "bag recover --help", "replay --help", "bench record --help"}) {
    const Outcome h = sbnav_cmd(c);
    EXPECT_EQ(h.status, 0) << c << ": " << h.output;
    EXPECT_NE(h.output.find("usage"), std::string::npos) << c;
  }
  fs::remove_all(d);
}

// Pixels of exactly this colour (RGB) in an image.
int count_colour(const cv::Mat& bgr, int r, int g, int b) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const auto& p = bgr.at<cv::Vec3b>(y, x);
      n += p[0] == b && p[1] == g && p[2] == r;
    }
  return n;
}

const fs::path kTinyBag = fs::path(SBNAV_SOURCE_DIR) / "tests" / "data" / "bags" / "paper_15min.mcap";

TEST(RenderCli, a_recorded_bag_renders_every_series_at_the_size_asked_and_matches_its_golden_image) {
  const fs::path d = temp_dir("render");
  const Outcome r = sbnav_cmd("render " + kTinyBag.string() + " --out " + d.string() + " --size 800x600");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const std::string f : {"trajectory.png", "errors.png"}) {
    const cv::Mat img = cv::imread((d / "auv1" / f).string());
    ASSERT_FALSE(img.empty()) << f;
    EXPECT_EQ(img.cols, 800) << f;
    EXPECT_EQ(img.rows, 600) << f;
  }
  const cv::Mat traj = cv::imread((d / "auv1" / "trajectory.png").string());
  {
    // Okabe-Ito palette: truth black, DR vermillion, EKF blue, PF bluish green. At the default
    // size each series leaves far more of its colour than its legend swatch (~40 pixels).
    ASSERT_EQ(sbnav_cmd("render " + kTinyBag.string() + " --out " + (d / "big").string() + " -q").status, 0);
    const cv::Mat big = cv::imread((d / "big" / "auv1" / "trajectory.png").string());
    ASSERT_FALSE(big.empty());
    EXPECT_GT(count_colour(big, 0, 0, 0), 2000) << "truth";
    EXPECT_GT(count_colour(big, 213, 94, 0), 300) << "DR";
    EXPECT_GT(count_colour(big, 0, 114, 178), 300) << "EKF";
    EXPECT_GT(count_colour(big, 0, 158, 115), 300) << "PF";
  }
  // The golden image, within a tolerance (fonts and anti-aliasing are OpenCV 4.6's).
  const fs::path golden = fs::path(SBNAV_SOURCE_DIR) / "tests" / "data" / "render" / "paper_15min_trajectory_800x600.png";
  if (std::getenv("SBNAV_UPDATE_GOLDEN")) fs::copy_file(d / "auv1" / "trajectory.png", golden, fs::copy_options::overwrite_existing);
  const cv::Mat want = cv::imread(golden.string());
  ASSERT_FALSE(want.empty()) << golden << " (SBNAV_UPDATE_GOLDEN=1 writes it)";
  ASSERT_EQ(want.size(), traj.size());
  cv::Mat diff;
  cv::absdiff(want, traj, diff);
  EXPECT_LT(cv::mean(diff)[0] + cv::mean(diff)[1] + cv::mean(diff)[2], 3.0);
  cv::Mat grey;
  cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
  EXPECT_LT(cv::countNonZero(grey > 48), 800 * 600 / 100) << "more than 1 % of the pixels differ";
  fs::remove_all(d);
}

TEST(RenderCli, a_bag_without_ground_truth_renders_what_it_has_and_warns) {
  const fs::path d = temp_dir("render_notruth");
  const fs::path bag = d / "notruth.mcap";
  const Outcome f = sbnav_cmd("bag filter " + kTinyBag.string() + " -o " + bag.string() + " --exclude '/auv1/truth$'");
  ASSERT_EQ(f.status, 0) << f.output;
  const Outcome r = sbnav_cmd("render " + bag.string() + " --out " + (d / "img").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("no ground truth"), std::string::npos) << r.output;
  const cv::Mat traj = cv::imread((d / "img" / "auv1" / "trajectory.png").string());
  ASSERT_FALSE(traj.empty());
  EXPECT_EQ(traj.cols, 1600);  // the default size
  EXPECT_EQ(traj.rows, 1200);
  EXPECT_GT(count_colour(traj, 0, 114, 178), 100) << "EKF still drawn (beyond its legend swatch)";
  // The true track is what is missing: far less black than with truth (text and axes remain).
  ASSERT_EQ(sbnav_cmd("render " + kTinyBag.string() + " --out " + (d / "with").string() + " -q").status, 0);
  const cv::Mat with = cv::imread((d / "with" / "auv1" / "trajectory.png").string());
  EXPECT_GT(count_colour(with, 0, 0, 0) - count_colour(traj, 0, 0, 0), 1000);
  // An empty or missing topic: a bag of health messages only renders nothing, says why, exit 0.
  const fs::path health = d / "health.mcap";
  ASSERT_EQ(sbnav_cmd("bag filter " + kTinyBag.string() + " -o " + health.string() + " --topics rt/sbnav/health").status, 0);
  const Outcome h = sbnav_cmd("render " + health.string() + " --out " + (d / "h").string());
  EXPECT_EQ(h.status, 0) << h.output;
  EXPECT_NE(h.output.find("no AUV topics"), std::string::npos) << h.output;
  EXPECT_EQ(sbnav_cmd("render " + kTinyBag.string() + " --out " + d.string() + " --size 12x9").status, 2);
  EXPECT_EQ(sbnav_cmd("render " + (d / "missing.mcap").string() + " --out " + d.string()).status, 1);
  fs::remove_all(d);
}

}  // namespace
