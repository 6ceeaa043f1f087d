/// @file
/// Spawning a supervised process: its output file, fork and exec in its own process group.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#include <sys/stat.h>
#include <syslog.h>
#include <systemd/sd-journal.h>
#endif

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "supervisor_impl.hpp"

namespace sbnav::runtime::launch {
namespace {

/// An fd closed on scope exit.
class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  ~Fd() { reset(); }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

/// Everything the child needs after fork(), prepared before it: only async-signal-safe calls
/// happen between fork() and execve().
struct ExecPlan {
  std::vector<std::string> argv_s, envp_s;
  std::vector<char*> argv, envp;
  int stdin_fd = -1;
  int out_fd = -1;  ///< -1: inherit
  int err_pipe = -1;
  pid_t parent = 0;
};

[[noreturn]] void exec_child(const ExecPlan& plan) {
  ::setpgid(0, 0);
#ifdef __linux__
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != plan.parent) ::_exit(127);  // the launcher died before prctl
#endif
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGQUIT, SIGCHLD, SIGPIPE}) ::sigaction(sig, &dfl, nullptr);
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  ::dup2(plan.stdin_fd, 0);
  if (plan.out_fd >= 0) {
    ::dup2(plan.out_fd, 1);
    ::dup2(plan.out_fd, 2);
  }
  ::execve(plan.argv[0], plan.argv.data(), plan.envp.data());
  const int e = errno;
  const ssize_t w = ::write(plan.err_pipe, &e, sizeof e);
  (void)w;
  ::_exit(127);
}

}  // namespace

ExitStatus from_wait_status(int status) {
  ExitStatus st;
  if (WIFEXITED(status)) {
    st.kind = ExitStatus::Kind::kExited;
    st.code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    st.kind = ExitStatus::Kind::kSignaled;
    st.signal = WTERMSIG(status);
  }
  return st;
}

std::string errno_text(int e) { return std::system_category().message(e); }

int Supervisor::Impl::open_output(const ProcessSpec& p) const {
  if (p.output == Output::kInherit) return -1;
  if (p.output == Output::kJournal) {
    // A stream of its own, so journald names the lines by the process (SYSLOG_IDENTIFIER) and
    // takes their "<N>" level prefixes. Connected here, in the launcher: journald then records
    // the launcher's pid as _PID (the child's is in the launcher's "started pid" line), but
    // nothing runs between fork and exec that is not async-signal-safe.
    const int fd = sd_journal_stream_fd(p.name.c_str(), LOG_INFO, 1);
    if (fd >= 0) {
      ::fcntl(fd, F_SETFD, FD_CLOEXEC);
      return fd;
    }
    if (!journal_warned) {
      log("no journald here (" + errno_text(-fd) + "): output journal falls back to inherit", true);
      journal_warned = true;
    }
    return -1;
  }
  if (p.output == Output::kDiscard) return ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  const std::filesystem::path parent = std::filesystem::path(p.output_path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  const int fd = ::open(p.output_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw LaunchError("process '" + p.name + "': cannot open output file '" + p.output_path +
                      "': " + errno_text(errno));
  }
  return fd;
}

void Supervisor::Impl::start(std::size_t i, int restart) {
  const ProcessSpec& p = spec.processes[i];
  ProcessReport& r = report.processes[i];
  ExecPlan plan;
  plan.argv_s = rt[i].argv;
  plan.envp_s = rt[i].env;
  plan.envp_s.push_back("SBNAV_LAUNCH_RESTART=" + std::to_string(restart));
  // Ids 0..119 keep the ports inside the domain's range (participant id gain 2, 250 ports
  // per domain); past that, Fast DDS picks (only a launch with 120 starts gets there).
  if (spec.unique_participant_ids && next_participant_id < 120)
    plan.envp_s.push_back("SBNAV_PARTICIPANT_ID=" + std::to_string(next_participant_id++));
  Fd out(open_output(p));
  if (out.get() >= 0) {
    // What a child's log compares with its stderr to know it writes to the journal
    // (systemd.exec(5), $JOURNAL_STREAM): set for a journal stream, dropped for a file.
    plan.envp_s.erase(std::remove_if(plan.envp_s.begin(), plan.envp_s.end(),
                                     [](const std::string& e) { return e.rfind("JOURNAL_STREAM=", 0) == 0; }),
                      plan.envp_s.end());
    struct stat sb {};
    if (p.output == Output::kJournal && ::fstat(out.get(), &sb) == 0)
      plan.envp_s.push_back("JOURNAL_STREAM=" + std::to_string(sb.st_dev) + ":" + std::to_string(sb.st_ino));
  }
  for (auto& s : plan.argv_s) plan.argv.push_back(s.data());
  plan.argv.push_back(nullptr);
  for (auto& s : plan.envp_s) plan.envp.push_back(s.data());
  plan.envp.push_back(nullptr);
  if (p.output != Output::kInherit && p.output != Output::kJournal && out.get() < 0) {
    throw LaunchError("process '" + p.name + "': cannot open /dev/null: " + errno_text(errno));
  }
  Fd in(::open("/dev/null", O_RDONLY | O_CLOEXEC));
  if (in.get() < 0) throw LaunchError("cannot open /dev/null: " + errno_text(errno));
  int err[2];
  if (::pipe2(err, O_CLOEXEC) != 0) throw LaunchError("pipe2: " + errno_text(errno));
  Fd err_read(err[0]), err_write(err[1]);
  plan.stdin_fd = in.get();
  plan.out_fd = out.get();
  plan.err_pipe = err_write.get();
  plan.parent = ::getpid();

  const pid_t pid = ::fork();
  if (pid < 0) throw LaunchError("process '" + p.name + "': fork: " + errno_text(errno));
  if (pid == 0) exec_child(plan);
  ::setpgid(pid, pid);  // also done by the child; whichever runs first
  err_write.reset();
  int child_errno = 0;
  ssize_t n = 0;
  do {
    n = ::read(err_read.get(), &child_errno, sizeof child_errno);
  } while (n < 0 && errno == EINTR);
  r.pids.push_back(pid);
  ++r.starts;
  r.restarts = restart;
  if (n == static_cast<ssize_t>(sizeof child_errno)) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    r.last = from_wait_status(status);
    r.state = ProcessState::kFailed;
    throw LaunchError("process '" + p.name + "': cannot execute '" + plan.argv_s[0] +
                      "': " + errno_text(child_errno));
  }
  rt[i].pid = pid;
  r.state = ProcessState::kRunning;
  log(p.name + ": started pid " + std::to_string(pid) +
      (restart > 0 ? " (restart " + std::to_string(restart) + ")" : ""));
}

}  // namespace sbnav::runtime::launch
