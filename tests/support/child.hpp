#pragma once
// A child process for tests that start other programs (servers, processes in network
// namespaces): stdout and stderr into a log file, extra environment, killed with the test
// (PR_SET_PDEATHSIG) and stopped and reaped when it goes out of scope.

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "process.hpp"

namespace sbnav::test {

class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::filesystem::path& log,
        const std::vector<std::pair<std::string, std::string>>& env = {})
      : log_(log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlives a test killed by its timeout
      for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      std::perror(args[0]);
      ::_exit(127);
    }
  }
  ~Child() { stop(SIGTERM, std::chrono::seconds(5)); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  /// Sends `sig`, then SIGKILL after `grace`; the exit status, -1 if killed or not running.
  int stop(int sig, std::chrono::milliseconds grace) {
    if (pid_ <= 0) return status_;
    ::kill(pid_, sig);
    return reap(grace, true);
  }
  /// The exit status once it ends by itself, or -1 if it did not within `timeout` (then
  /// killed).
  int wait(std::chrono::milliseconds timeout) {
    if (pid_ <= 0) return status_;
    return reap(timeout, true);
  }
  bool running() {
    if (pid_ <= 0) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == 0) return true;
    pid_ = -1;
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return false;
  }
  pid_t pid() const { return pid_; }
  std::string output() const { return slurp(log_); }

 private:
  int reap(std::chrono::milliseconds limit, bool kill_after) {
    const auto until = std::chrono::steady_clock::now() + limit;
    int st = 0;
    pid_t r = 0;
    while ((r = ::waitpid(pid_, &st, WNOHANG)) == 0) {
      if (std::chrono::steady_clock::now() > until) {
        if (!kill_after) return -1;
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &st, 0);
        pid_ = -1;
        return status_ = -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    pid_ = -1;
    status_ = r > 0 && WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return status_;
  }

  pid_t pid_ = -1;
  int status_ = -1;
  std::filesystem::path log_;
};

}  // namespace sbnav::test
