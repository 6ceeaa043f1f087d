// sbnav launch as a systemd service: the sd_notify(3) protocol (READY, WATCHDOG, STATUS,
// STOPPING) read from the socket systemd would listen on, the journald output's fallback off
// systemd, and the host-role check of /etc/default/sbnav. The test plays systemd's part: it
// binds $NOTIFY_SOCKET and reads it, which shows the timing (no ping during a back-off) that
// the systemd-nspawn test (package.systemd_*, with systemd as PID 1) cannot see from outside.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "launch_test_util.hpp"
#include "sbnav/runtime/launch/systemd.hpp"
#include "support/process.hpp"

namespace sbnav::runtime::launch {
namespace {

using test::TempDir;
using Clock = std::chrono::steady_clock;

ProcessReport proc(const std::string& name, ProcessState s, int starts, int restarts = 0) {
  ProcessReport p;
  p.name = name;
  p.state = s;
  p.starts = starts;
  p.restarts = restarts;
  return p;
}

TEST(LaunchSystemd, health_is_ready_once_everything_started_and_healthy_while_all_run) {
  LaunchReport r;
  r.processes = {proc("recorder", ProcessState::kRunning, 1), proc("dvl", ProcessState::kPending, 0)};
  ServiceHealth h = service_health(r);
  EXPECT_FALSE(h.ready);  // dvl waits for its start delay
  EXPECT_FALSE(h.healthy);
  EXPECT_EQ(h.status, "1/2 running (starting), 0 restarts");
  r.processes[1] = proc("dvl", ProcessState::kRunning, 1);
  h = service_health(r);
  EXPECT_TRUE(h.ready);
  EXPECT_TRUE(h.healthy);
  EXPECT_EQ(h.status, "2/2 running, 0 restarts");
  r.processes[1] = proc("dvl", ProcessState::kPending, 2, 1);  // in its restart back-off
  h = service_health(r);
  EXPECT_TRUE(h.ready);
  EXPECT_FALSE(h.healthy);
  EXPECT_EQ(h.status, "1/2 running: dvl restarting, 1 restart");
  r.processes[1] = proc("dvl", ProcessState::kFailed, 101, 100);
  h = service_health(r);
  EXPECT_FALSE(h.ready);
  EXPECT_FALSE(h.healthy);
  EXPECT_EQ(h.status, "1/2 running: dvl failed, 100 restarts");
  r.processes[1] = proc("dvl", ProcessState::kExited, 1);  // a main that completed
  EXPECT_TRUE(service_health(r).healthy);
}

/// The receiving end of $NOTIFY_SOCKET: datagrams with their arrival times.
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
    ok_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    timeval tv{0, 50 * 1000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~NotifySocket() {
    if (fd_ >= 0) ::close(fd_);
    ::unlink(path_.c_str());
  }
  bool ok() const { return ok_; }
  struct Message {
    Clock::time_point at;
    std::string text;
  };
  /// Reads until `pred` holds for a message or `timeout_s` passes; every message is kept.
  bool wait_for(const std::function<bool(const std::string&)>& pred, double timeout_s = 10.0) {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      char buf[4096];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) continue;
      all.push_back({Clock::now(), std::string(buf, static_cast<std::size_t>(n))});
      if (pred(all.back().text)) return true;
    }
    return false;
  }
  std::vector<Message> all;

 private:
  std::string path_;
  int fd_ = -1;
  bool ok_ = false;
};

bool has(const std::string& msg, const std::string& line) {
  return ("\n" + msg + "\n").find("\n" + line + "\n") != std::string::npos ||
         ("\n" + msg).find("\n" + line) != std::string::npos;
}

TEST(LaunchSystemd, sbnav_launch_tells_systemd_ready_feeds_the_watchdog_only_while_healthy_and_stops) {
  TempDir d;
  // Short: a socket path must fit sockaddr_un's 108 bytes, the test's folder name does not.
  const std::string sock_path = "/tmp/sbnav-notify-" + std::to_string(::getpid()) + ".sock";
  NotifySocket sock(sock_path);
  ASSERT_TRUE(sock.ok());
  std::ofstream(d / "l.yaml") << "launch: svc\ngrace_s: 1\nprocesses:\n"
                              << "  - name: a\n    command: [" << test::kChild << ", --pidfile, " << d.str()
                              << ", --sleep, '60']\n    restart: {max_restarts: 5, backoff_s: 1.5}\n"
                              << "  - name: b\n    command: [" << test::kChild << ", --pidfile, " << d.str()
                              << ", --sleep, '60']\n    start_delay_s: 0.5\n";
  const std::string file = d / "l.yaml", shm = d.str();
  const auto t0 = Clock::now();
  const pid_t launcher = ::fork();
  ASSERT_GE(launcher, 0);
  if (launcher == 0) {
    ::setenv("NOTIFY_SOCKET", sock_path.c_str(), 1);
    ::setenv("WATCHDOG_USEC", "300000", 1);  // WatchdogSec=0.3: a ping every 0.1 s
    ::execl(test::kSbnav.c_str(), test::kSbnav.c_str(), "launch", file.c_str(), "--quiet", "--shm-dir",
            shm.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  struct Reap {
    pid_t pid;
    ~Reap() {
      if (pid > 0 && ::waitpid(pid, nullptr, WNOHANG) == 0) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, nullptr, 0);
      }
    }
  } reap{launcher};

  // READY=1 only once b, started after its 0.5 s delay, runs.
  ASSERT_TRUE(sock.wait_for([](const std::string& m) { return has(m, "READY=1"); })) << "no READY=1";
  EXPECT_GE(sock.all.back().at - t0, std::chrono::milliseconds(450));
  EXPECT_TRUE(d.pid("b.0.pid", 1.0)) << "READY before b started";
  for (std::size_t i = 0; i + 1 < sock.all.size(); ++i)
    EXPECT_EQ(sock.all[i].text.find("WATCHDOG=1"), std::string::npos) << "a ping before READY";
  // A healthy stack pings at a third of the interval.
  const std::size_t before = sock.all.size();
  sock.wait_for([](const std::string&) { return false; }, 0.6);
  int pings = 0;
  for (std::size_t i = before; i < sock.all.size(); ++i) pings += has(sock.all[i].text, "WATCHDOG=1");
  EXPECT_GE(pings, 3) << "0.6 s of a healthy stack with WatchdogSec=0.3";

  // a dies: STATUS says it restarts, and no ping comes during its 1.5 s back-off.
  const auto a0 = d.pid("a.0.pid");
  ASSERT_TRUE(a0);
  ::kill(*a0, SIGKILL);
  ASSERT_TRUE(sock.wait_for([](const std::string& m) { return m.find("STATUS=1/2 running: a restarting") != std::string::npos; }))
      << "no STATUS for the restart";
  const auto down_at = sock.all.back().at;
  ASSERT_TRUE(sock.wait_for([](const std::string& m) { return has(m, "WATCHDOG=1"); }, 5.0)) << "pings never resumed";
  EXPECT_GE(sock.all.back().at - down_at, std::chrono::milliseconds(1300)) << "pinged while a was down";
  EXPECT_TRUE(d.pid("a.1.pid", 1.0)) << "pings resumed before a restarted";
  bool status_back = false;
  for (const auto& m : sock.all) status_back = status_back || m.text.find("STATUS=2/2 running, 1 restart") != std::string::npos;
  EXPECT_TRUE(status_back);

  // systemctl stop: SIGTERM, STOPPING=1, exit 143 (SuccessExitStatus=143 in the unit).
  ::kill(launcher, SIGTERM);
  EXPECT_TRUE(sock.wait_for([](const std::string& m) { return has(m, "STOPPING=1"); })) << "no STOPPING=1";
  int status = 0;
  ASSERT_EQ(::waitpid(launcher, &status, 0), launcher);
  reap.pid = -1;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 143) << status;
}

TEST(LaunchSystemd, journal_output_falls_back_to_the_launchers_stderr_without_journald) {
  if (::access("/run/systemd/journal/stdout", F_OK) == 0) GTEST_SKIP() << "journald runs here";
  TempDir d;
  std::ofstream(d / "l.yaml") << "launch: j\nprocesses:\n"
                                 "  - {name: say, command: [sh, -c, 'echo said-by-child'], role: main, output: journal}\n";
  const auto r = sbnav::test::run_command(test::kSbnav + " launch " + (d / "l.yaml") + " --shm-dir " + d.str());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("said-by-child"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no journald here"), std::string::npos) << r.output;
}

TEST(LaunchSystemd, a_launch_for_the_other_host_refuses_with_exit_2) {
  TempDir d;
  std::ofstream(d / "l.yaml") << "launch: h\nprocesses:\n  - {name: v, command: [sbnav, --version], role: main}\n";
  const std::string cmd = test::kSbnav + " launch " + (d / "l.yaml") + " --quiet --shm-dir " + d.str() + " --host auv";
  const auto wrong = sbnav::test::run_command("SBNAV_HOST=asv " + cmd);
  EXPECT_EQ(wrong.status, 2) << wrong.output;
  EXPECT_NE(wrong.output.find("this host is 'asv'"), std::string::npos) << wrong.output;
  EXPECT_EQ(sbnav::test::run_command("SBNAV_HOST=auv " + cmd).status, 0);
  EXPECT_EQ(sbnav::test::run_command("SBNAV_HOST= " + cmd).status, 0) << "an empty SBNAV_HOST: any launch";
}

}  // namespace
}  // namespace sbnav::runtime::launch
