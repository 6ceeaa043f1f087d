#pragma once
/// @file
/// The supervisor's state (internal): the processes' runtime beside their reports, and the steps.

#include <sys/types.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <vector>

#include "sbnav/runtime/launch/supervisor.hpp"
#include "signals.hpp"

namespace sbnav::runtime::launch {

using Clock = std::chrono::steady_clock;

/// Longest sleep of the supervision loop: several supervisors share one self-pipe and may
/// take each other's wake-up, so every loop also looks on its own at least this often.
constexpr double kMaxWait_s = 0.1;

inline double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

inline Clock::duration from_seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

ExitStatus from_wait_status(int status);
std::string errno_text(int e);

struct Supervisor::Impl {
  /// Per process, beside its ProcessReport.
  struct Runtime {
    pid_t pid = -1;  ///< running leader, also its process group
    Clock::time_point next_start;
    std::vector<std::string> argv;
    std::vector<std::string> env;  ///< "K=V", without SBNAV_LAUNCH_RESTART
  };

  LaunchSpec spec;
  SupervisorOptions opts;
  ShmCleaner shm;
  std::vector<Runtime> rt;
  int wake[2] = {-1, -1};
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> ran{false};
  mutable bool journal_warned = false;  ///< "no journald here" said once
  mutable std::mutex mutex;  ///< guards report; held by run() except while it waits
  LaunchReport report;
  Clock::time_point t0;
  unsigned terminate_seen = 0;
  int next_participant_id = 0;  // unique_participant_ids

  Impl(LaunchSpec s, SupervisorOptions o);
  ~Impl();

  double elapsed_s() const { return seconds(Clock::now() - t0); }

  /// One event line on opts.log; `warning` marks deaths, restarts, SIGKILLs and failures.
  void log(const std::string& line, bool warning = false) const;

  bool interrupted() const {
    return opts.handle_signals && detail::terminate_count() != terminate_seen;
  }

  void finish(Outcome o, int sig, std::string message) {
    report.outcome = o;
    report.signal = sig;
    report.message = std::move(message);
  }

  /// Sleeps until a signal, request_stop() or `timeout_s` (at most kMaxWait_s); the report is
  /// unlocked meanwhile.
  void wait_events(std::unique_lock<std::mutex>& lk, double timeout_s);
  void prepare();
  int open_output(const ProcessSpec& p) const;
  void start(std::size_t i, int restart);
  void clean_shm(ProcessReport* after);

  /// Records an exit; returns a failure message when the process gave up.
  std::string handle_exit(std::size_t i, const ExitStatus& st, bool stopping);

  /// Reaps the processes that ended; returns the first give-up message. While stopping, a
  /// leader whose group still has live members stays a zombie (which keeps the group id
  /// reserved) until they are gone or `grace_over`: they get the same grace.
  std::string reap(bool stopping, bool grace_over = false);

  bool any_running() const {
    return std::any_of(rt.begin(), rt.end(), [](const Runtime& x) { return x.pid > 0; });
  }

  /// Launch complete: every main exited 0, or with no main, nothing is left to run.
  bool complete() const;

  /// `why`: the reason the launch ends, given to processes that never started.
  void stop_all(std::unique_lock<std::mutex>& lk, const std::string& why);

  /// SIGTERM to the running processes of one stop stage, SIGKILL after the grace period (or at
  /// a second SIGINT / SIGTERM, which also kills every later stage: returns false then).
  bool stop_stage(std::unique_lock<std::mutex>& lk, int stage, bool staged);
  void kill_all_now() noexcept;

  void supervise(std::unique_lock<std::mutex>& lk);
};

}  // namespace sbnav::runtime::launch
