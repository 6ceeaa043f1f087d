// sbnav bag as a user runs it: record in a process killed with -9 and recover; info and cat on
// our bags, on MCAP files written by other tools, and on damaged files.

#include <gtest/gtest.h>
#include <sbnav/msg/NavEstimatePubSubTypes.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "sbnav/bag/mcap.hpp"
#include "sbnav/runtime/dds.hpp"

namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace sbnav;

const bool kDomain = [] {
  ::setenv("SBNAV_DOMAIN", std::to_string(150 + (::getpid() + 41) % 80).c_str(), 1);
  return true;
}();

struct Outcome {
  int status;
  std::string output;
};

Outcome sbnav_cmd(const std::string& args) {
  const std::string cmd = std::string(SBNAV_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sbnav_bag_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

const fs::path kConformance = fs::path(SBNAV_SOURCE_DIR) / ".." / "shared" / "data" / "mcap_conformance";

TEST(BagCli, recorder_killed_with_sigkill_loses_at_most_the_last_second_of_mission_time) {
  (void)kDomain;
  const fs::path d = temp_dir("kill");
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
    rt::Participant p("kill_test_writer");
    rt::Writer<msg::NavEstimate, msg::NavEstimatePubSubType> w(p, topic);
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
  auto reader = bag::open_mcap_reader(fixed.string());
  std::vector<std::int64_t> stamps;
  std::uint32_t expect_seq = 1;
  reader->read([&](const bag::MessageView& m) {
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

}  // namespace
