#pragma once
// Helpers of the launch tests: temporary folders, waiting with a deadline, pid files written
// by sbnav_test_child, and a Supervisor running on a thread that is always stopped.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sbnav/runtime/launch/supervisor.hpp"

namespace sbnav::runtime::launch::test {

namespace fs = std::filesystem;

inline const std::string kChild = SBNAV_TEST_CHILD;
inline const std::string kSbnav = SBNAV_BINARY;

/// Generous: waiting, never a performance bound.
constexpr double kTimeout_s = 10.0;

/// True while `pid` exists and is not a zombie (an orphan may wait for a PID 1 that does not
/// reap).
inline bool alive(pid_t pid) {
  if (pid <= 0 || ::kill(pid, 0) != 0) return false;
  // Plain read(2): a process that vanishes meanwhile makes libstdc++ streams throw.
  char stat[512];
  const int fd = ::open(("/proc/" + std::to_string(pid) + "/stat").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const ssize_t n = ::read(fd, stat, sizeof stat - 1);
  ::close(fd);
  if (n <= 0) return false;
  const std::string all(stat, static_cast<std::size_t>(n));
  const auto close = all.rfind(')');
  return close == std::string::npos || close + 2 >= all.size() || all[close + 2] != 'Z';
}

inline bool wait_until(const std::function<bool()>& pred, double timeout_s = kTimeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Makes this process the parent of orphaned descendants (a grandchild whose parent died), so
/// that a test can reap them instead of leaving them to PID 1.
inline void become_subreaper() { ::prctl(PR_SET_CHILD_SUBREAPER, 1); }

/// Reaps `pid` if it is a child of this process (an orphan adopted as subreaper), waiting a
/// little for it to exit; returns false if it is still running.
inline bool reap(pid_t pid, double timeout_s = 1.0) {
  return wait_until(
      [&] {
        const pid_t r = ::waitpid(pid, nullptr, WNOHANG);
        return r == pid || (r < 0 && errno == ECHILD);
      },
      timeout_s);
}

/// A fresh folder named after the test and this process, removed with everything in it; on
/// destruction every pid found in its *.pid files is killed first.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("sbnav_launch_" + std::string(info ? info->name() : "x") +
                                         "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    for (const pid_t pid : all_pids()) {
      if (alive(pid)) ::kill(pid, SIGKILL);
      reap(pid);
    }
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const fs::path& path() const { return path_; }
  std::string str() const { return path_.string(); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

  /// The pid in NAME.pid, once the file exists.
  std::optional<pid_t> pid(const std::string& file, double timeout_s = kTimeout_s) const {
    const fs::path p = path_ / file;
    if (!wait_until([&] { return fs::exists(p); }, timeout_s)) return std::nullopt;
    return static_cast<pid_t>(std::stol(slurp(p)));
  }

  std::vector<pid_t> all_pids() const {
    std::vector<pid_t> pids;
    std::error_code ec;
    for (fs::directory_iterator it(path_, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() != ".pid") continue;
      try {
        pids.push_back(static_cast<pid_t>(std::stol(slurp(it->path()))));
      } catch (const std::exception&) {
      }
    }
    return pids;
  }

 private:
  fs::path path_;
};

/// A process of sbnav_test_child with `args`.
inline ProcessSpec child(const std::string& name, std::vector<std::string> args,
                         Role role = Role::kService) {
  ProcessSpec p;
  p.name = name;
  p.command = {kChild};
  p.command.insert(p.command.end(), args.begin(), args.end());
  p.role = role;
  p.restart.backoff_s = 0.02;
  p.restart.backoff_max_s = 0.1;
  return p;
}

inline LaunchSpec launch_of(std::vector<ProcessSpec> processes, double grace_s = 2.0) {
  LaunchSpec l;
  l.name = "test";
  l.grace_s = grace_s;
  l.processes = std::move(processes);
  return l;
}

/// Options for tests: no signal handlers, shared-memory cleaning off unless asked.
inline SupervisorOptions test_options() {
  SupervisorOptions o;
  o.handle_signals = false;
  o.shm.enabled = false;
  return o;
}

/// Supervisor::run() on a thread; the destructor stops and joins it if the test did not.
class Running {
 public:
  explicit Running(LaunchSpec spec, SupervisorOptions opts = test_options())
      : sup_(std::move(spec), std::move(opts)), thread_([this] { report_ = sup_.run(); }) {}
  ~Running() { join(); }
  Running(const Running&) = delete;
  Running& operator=(const Running&) = delete;

  Supervisor& supervisor() { return sup_; }
  /// Stops the launch and returns its report.
  const LaunchReport& stop() {
    sup_.request_stop();
    return join();
  }
  /// Waits for run() to return (request_stop() after kTimeout_s, then fails the test).
  const LaunchReport& join() {
    if (thread_.joinable()) {
      if (!wait_until([&] { return sup_.status().outcome != Outcome::kRunning; })) {
        ADD_FAILURE() << "launch did not end within " << kTimeout_s << " s";
        sup_.request_stop();
      }
      thread_.join();
    }
    return report_;
  }

 private:
  Supervisor sup_;
  LaunchReport report_;
  std::thread thread_;
};

}  // namespace sbnav::runtime::launch::test
