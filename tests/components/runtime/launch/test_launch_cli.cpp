// `sbnav launch` as a user runs it.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "launch_test_util.hpp"

namespace sbnav::runtime::launch {
namespace {

using test::alive;
using test::TempDir;
using test::wait_until;

struct Outcome {
  int status;
  std::string output;
};

/// Runs `sbnav launch ARGS` to completion, stdout and stderr together.
Outcome sbnav_launch(const std::string& args) {
  const std::string cmd = test::kSbnav + " launch " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int st = ::pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

TEST(LaunchCli, help_exits_0) {
  const Outcome r = sbnav_launch("--help");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("usage: sbnav launch"), std::string::npos) << r.output;
}

TEST(LaunchCli, bad_files_and_usage_exit_2) {
  TempDir d;
  std::ofstream(d / "bad.yaml") << "launch: bad\nprocesses:\n  - name: a\n    command: [x]\n"
                                   "    restart: {max_restarts: -3}\n";
  const Outcome bad = sbnav_launch(d / "bad.yaml");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad.yaml:5:"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("processes[0].restart.max_restarts"), std::string::npos) << bad.output;
  const Outcome missing = sbnav_launch(d / "none.yaml");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.output.find("cannot open"), std::string::npos) << missing.output;
  EXPECT_EQ(sbnav_launch("").status, 2);
  EXPECT_EQ(sbnav_launch(d / "bad.yaml --colour").status, 2);
}

TEST(LaunchCli, dry_run_prints_the_resolved_commands) {
  TempDir d;
  std::ofstream(d / "l.yaml")
      << "launch: dry\nenv: {X: 1}\nprocesses:\n"
         "  - {name: comp, command: [sbnav, component, estimator, --params, p.yaml]}\n"
         "  - {name: shell, command: [sh, -c, 'echo hi'], role: main}\n";
  const Outcome r = sbnav_launch((d / "l.yaml") + " --dry-run --shm-dir " + d.str());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(test::kSbnav + " component estimator --params p.yaml"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("/sh -c 'echo hi'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("X=1"), std::string::npos) << r.output;
  std::ofstream(d / "nf.yaml")
      << "launch: nf\nprocesses:\n  - {name: a, command: [no_such_program_sbnav]}\n";
  const Outcome nf = sbnav_launch((d / "nf.yaml") + " --dry-run");
  EXPECT_EQ(nf.status, 1) << nf.output;
  EXPECT_NE(nf.output.find("not found on PATH"), std::string::npos) << nf.output;
}

TEST(LaunchCli, completed_launch_exits_0_and_prints_the_table) {
  TempDir d;
  std::ofstream(d / "l.yaml") << "launch: ok\ngrace_s: 1\nprocesses:\n"
                                 "  - {name: svc, command: ["
                              << test::kChild
                              << ", --sleep, '30']}\n"
                                 "  - {name: version, command: [sbnav, --version], role: main}\n";
  const Outcome r = sbnav_launch((d / "l.yaml") + " --shm-dir " + d.str());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("sbnav 0."), std::string::npos) << "sbnav is the running executable";
  EXPECT_NE(r.output.find("launch ok completed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("signal 15 (TERM)"), std::string::npos) << r.output;
}

TEST(LaunchCli, failing_launch_exits_1) {
  TempDir d;
  std::ofstream(d / "l.yaml") << "launch: fail\nprocesses:\n  - name: bad\n    command: ["
                              << test::kChild
                              << ", --exit, '1']\n"
                                 "    restart: {max_restarts: 1, backoff_s: 0.01}\n";
  const Outcome r = sbnav_launch((d / "l.yaml") + " --shm-dir " + d.str());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("bad gave up after 1 restart"), std::string::npos) << r.output;
}

TEST(LaunchCli, sigterm_to_sbnav_launch_stops_a_stubborn_child_and_exits_143) {
  TempDir d;
  std::ofstream(d / "l.yaml") << "launch: term\ngrace_s: 0.3\nprocesses:\n"
                                 "  - name: stubborn\n    command: ["
                              << test::kChild << ", --ignore-term, --pidfile, " << d.str()
                              << ", --sleep, '30']\n"
                              << "    output: " << (d / "stubborn.log") << "\n";
  const std::string file = d / "l.yaml";
  const std::string shm = d.str();
  const pid_t launcher = ::fork();
  ASSERT_GE(launcher, 0);
  if (launcher == 0) {
    ::execl(test::kSbnav.c_str(), test::kSbnav.c_str(), "launch", file.c_str(), "--quiet",
            "--shm-dir", shm.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto child = d.pid("stubborn.0.pid");
  if (!child) ::kill(launcher, SIGKILL);
  ASSERT_TRUE(child);
  EXPECT_EQ(::getpgid(*child), *child) << "its own process group";
  ASSERT_EQ(::kill(launcher, SIGTERM), 0);
  int status = 0;
  bool exited = wait_until([&] { return ::waitpid(launcher, &status, WNOHANG) == launcher; });
  if (!exited) {
    ::kill(launcher, SIGKILL);
    ::waitpid(launcher, &status, 0);
  }
  ASSERT_TRUE(exited) << "sbnav launch did not exit";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 143);
  EXPECT_FALSE(alive(*child)) << "the child ignoring SIGTERM is still running";
}

}  // namespace
}  // namespace sbnav::runtime::launch
