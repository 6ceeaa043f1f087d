#pragma once
/// @file
/// Starts the processes of a LaunchSpec, supervises them and stops them. POSIX only (fork,
/// execve, waitid, kill, poll) plus Linux's /proc; no DDS.
///
/// Each process runs in its own process group, stdin from /dev/null, with the launcher's
/// environment + the launch's `env` + its own `env` + `SBNAV_PROCESS_NAME` and
/// `SBNAV_LAUNCH_RESTART` (0 for the first start). It gets SIGTERM if the launcher dies
/// (PR_SET_PDEATHSIG). When a process's leader exits, whatever is left of its group is killed.
///
/// Process-wide state (only what signal handling needs, in supervisor.cpp): one self-pipe that
/// the SIGCHLD / SIGINT / SIGTERM handlers write a byte to (created on first use, never
/// closed), an atomic count and number of the last SIGINT/SIGTERM, and, under a mutex, how
/// many run() calls are active with the handlers they replaced (restored when the last one
/// returns). Handlers only store atomics and write(2).

#include <sys/types.h>

#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "sbnav/runtime/launch/shm_cleaner.hpp"
#include "sbnav/runtime/launch/spec.hpp"

namespace sbnav::runtime::launch {

/// How a process ended.
struct ExitStatus {
  enum class Kind { kNone, kExited, kSignaled };
  Kind kind = Kind::kNone;
  int code = 0;    ///< kExited
  int signal = 0;  ///< kSignaled
  bool success() const { return kind == Kind::kExited && code == 0; }
  /// "exit 0", "signal 9 (KILL)", "-".
  std::string describe() const;
};

enum class ProcessState {
  kPending,  ///< not started yet, or waiting for its restart back-off
  kRunning,
  kStopping,  ///< SIGTERM (then SIGKILL) sent
  kExited,    ///< exited 0 and is not restarted
  kFailed,    ///< could not start, or died after max_restarts restarts
  kStopped,   ///< stopped by the launcher
  /// The launch ended before its start delay did: it never ran (ProcessReport::why says so).
  /// Distinct from kPending, which a finished report would otherwise show for ever.
  kNotStarted,
};
const char* to_string(ProcessState s);

struct ProcessReport {
  std::string name;
  Role role = Role::kService;
  ProcessState state = ProcessState::kPending;
  std::vector<pid_t> pids;  ///< one per start, in order
  int starts = 0;
  int restarts = 0;
  ExitStatus last;
  int shm_removed = 0;  ///< shared-memory files removed after this process died by a signal
  /// Fast DDS SHM ports this process held when it died by a signal; the launcher holds them
  /// until it ends, so no later participant takes them over (ShmHygiene::hold_dead_ports).
  std::vector<unsigned> shm_ports_held;
  /// kNotStarted: why it never started (the launch's end, and its start delay).
  std::string why;
};

enum class Outcome {
  kRunning,      ///< status() while run() is in progress
  kCompleted,    ///< every main exited 0 (or, with no main, every process exited 0)
  kStopped,      ///< request_stop()
  kInterrupted,  ///< SIGINT or SIGTERM to the launcher
  kFailed,       ///< a process could not start or gave up
};
const char* to_string(Outcome o);

struct LaunchReport {
  std::string launch;
  Outcome outcome = Outcome::kRunning;
  int signal = 0;       ///< kInterrupted: SIGINT or SIGTERM
  std::string message;  ///< why it ended
  double wall_s = 0.0;
  std::vector<ProcessReport> processes;
  std::vector<std::string> shm_removed;  ///< every shared-memory file removed, in order

  bool ok() const { return outcome == Outcome::kCompleted || outcome == Outcome::kStopped; }
  /// 0 completed or stopped, 1 failed, 128 + signal interrupted (130 SIGINT, 143 SIGTERM).
  int exit_status() const;
  const ProcessReport* find(const std::string& name) const;
  /// A short fixed-width table, one line per process, and the shared-memory count.
  std::string table() const;
};

struct SupervisorOptions {
  std::string sbnav_executable;  ///< what a first word "sbnav" runs; "" = /proc/self/exe
  ShmHygiene shm;
  /// SIGINT / SIGTERM to this process during run() stop the launch (and a second one skips
  /// the grace period). Off: only request_stop() does.
  bool handle_signals = true;
  std::ostream* log = nullptr;  ///< one line per event (start, exit, restart, stop)
  /// Prefix each event line with its syslog level, `<4>` (warning: a death, a restart, a
  /// SIGKILL, a failure) or `<6>` (info), for a log that is a journald stream (systemd reads
  /// the prefix, SyslogLevelPrefix=yes by default).
  bool syslog_prefix = false;
  /// Called by run()'s loop on every pass (at least every 0.1 s while supervising) with the
  /// current report, under the launcher's lock: keep it short, never call status() from it.
  /// `sbnav launch` feeds systemd's watchdog from it (a pass proves the loop is alive).
  std::function<void(const LaunchReport&)> on_pass;
  /// Called once when the launch starts stopping, with the reason, before any SIGTERM.
  std::function<void(const std::string& why)> on_stopping;
};

class Supervisor {
 public:
  /// Validates the spec (throws LaunchError); starts nothing, never blocks.
  explicit Supervisor(LaunchSpec spec, SupervisorOptions opts = {});
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// Starts every process and supervises them until the launch completes, fails, is stopped or
  /// interrupted; every process is stopped and reaped before it returns. Blocks; call once
  /// (a second call throws std::logic_error). The Supervisor must outlive it.
  LaunchReport run();
  /// Ends run() from any thread or a signal handler (an atomic store and a write(2)); before
  /// run(), run() returns at once without starting anything.
  void request_stop() noexcept;
  /// A copy of the current report (pids, starts, states); thread-safe.
  LaunchReport status() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sbnav::runtime::launch
