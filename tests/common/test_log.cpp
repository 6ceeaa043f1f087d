// The process log's two faces: the UTC line of a terminal or a log file, and the `<N>`-prefixed
// message of a journald stream ($JOURNAL_STREAM naming stderr).

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "sbnav/common/log.hpp"

namespace {
namespace fs = std::filesystem;

/// Runs `body` with stderr sent to a fresh file, with $JOURNAL_STREAM naming that file (or
/// not), and returns what was written.
std::string capture_stderr(bool as_journal, const std::function<void()>& body) {
  const fs::path f = fs::temp_directory_path() / ("sbnav_log_test_" + std::to_string(::getpid()));
  std::FILE* out = std::fopen(f.c_str(), "w");
  EXPECT_NE(out, nullptr);
  std::fflush(stderr);
  const int saved = ::dup(2);
  ::dup2(::fileno(out), 2);
  struct stat st {};
  ::fstat(2, &st);
  if (as_journal)
    ::setenv("JOURNAL_STREAM", (std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino)).c_str(), 1);
  else
    ::setenv("JOURNAL_STREAM", "1:2", 1);  // another stream: the service's, not this stderr
  body();
  spdlog::default_logger()->flush();
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::fclose(out);
  ::unsetenv("JOURNAL_STREAM");
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(f);
  return ss.str();
}

TEST(Log, a_journal_stream_gets_the_message_behind_its_syslog_priority) {
  const std::string text = capture_stderr(true, [] {
    EXPECT_TRUE(sbnav::log::stderr_is_journal());
    sbnav::log::init("dvl", spdlog::level::info);
    spdlog::warn("DVL /dev/ttyUSB0 not connected: retry in 1 s");
    spdlog::info("connected");
    spdlog::error("gave up");
    spdlog::debug("not at info");
  });
  EXPECT_EQ(text, "<4>DVL /dev/ttyUSB0 not connected: retry in 1 s\n<6>connected\n<3>gave up\n");
}

TEST(Log, another_stderr_gets_the_utc_line_with_level_and_process) {
  const std::string text = capture_stderr(false, [] {
    EXPECT_FALSE(sbnav::log::stderr_is_journal());
    sbnav::log::init("dvl", spdlog::level::info);
    spdlog::warn("lost");
  });
  EXPECT_TRUE(std::regex_match(text, std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z warning dvl: lost\n)")))
      << text;
}

}  // namespace
