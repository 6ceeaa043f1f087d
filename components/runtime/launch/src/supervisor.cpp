#include "sbnav/launch/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "procfs.hpp"
#include "signals.hpp"

namespace sbnav::launch {
namespace {

using Clock = std::chrono::steady_clock;

/// Longest sleep of the supervision loop: several supervisors share one self-pipe and may
/// take each other's wake-up, so every loop also looks on its own at least this often.
constexpr double kMaxWait_s = 0.1;

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

Clock::duration from_seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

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

std::string ExitStatus::describe() const {
  switch (kind) {
    case Kind::kNone:
      return "-";
    case Kind::kExited:
      return "exit " + std::to_string(code);
    case Kind::kSignaled: {
      std::string s = "signal " + std::to_string(signal);
      const char* abbrev = sigabbrev_np(signal);
      if (abbrev != nullptr) s += std::string(" (") + abbrev + ")";
      return s;
    }
  }
  return "-";
}

const char* to_string(ProcessState s) {
  switch (s) {
    case ProcessState::kPending:
      return "pending";
    case ProcessState::kRunning:
      return "running";
    case ProcessState::kStopping:
      return "stopping";
    case ProcessState::kExited:
      return "exited";
    case ProcessState::kFailed:
      return "failed";
    case ProcessState::kStopped:
      return "stopped";
  }
  return "?";
}

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kRunning:
      return "running";
    case Outcome::kCompleted:
      return "completed";
    case Outcome::kStopped:
      return "stopped";
    case Outcome::kInterrupted:
      return "interrupted";
    case Outcome::kFailed:
      return "failed";
  }
  return "?";
}

int LaunchReport::exit_status() const {
  switch (outcome) {
    case Outcome::kCompleted:
    case Outcome::kStopped:
      return 0;
    case Outcome::kInterrupted:
      return 128 + signal;
    case Outcome::kRunning:
    case Outcome::kFailed:
      return 1;
  }
  return 1;
}

const ProcessReport* LaunchReport::find(const std::string& name) const {
  for (const auto& p : processes) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

std::string LaunchReport::table() const {
  std::ostringstream os;
  char line[256];
  std::snprintf(line, sizeof line, "launch %s %s after %.1f s", launch.c_str(), to_string(outcome),
                wall_s);
  os << line << (message.empty() ? "" : ": " + message) << "\n";
  std::snprintf(line, sizeof line, "%-16s %-7s %-8s %6s %8s  %-18s %4s  %s\n", "process", "role",
                "state", "starts", "restarts", "last", "shm", "pids");
  os << line;
  for (const auto& p : processes) {
    std::string pids;
    for (const pid_t pid : p.pids) pids += (pids.empty() ? "" : ",") + std::to_string(pid);
    std::snprintf(line, sizeof line, "%-16s %-7s %-8s %6d %8d  %-18s %4d  ", p.name.c_str(),
                  p.role == Role::kMain ? "main" : "service", to_string(p.state), p.starts,
                  p.restarts, p.last.describe().c_str(), p.shm_removed);
    os << line << (pids.empty() ? "-" : pids) << "\n";
  }
  if (!shm_removed.empty()) {
    os << "removed " << shm_removed.size() << " leftover shared-memory file"
       << (shm_removed.size() == 1 ? "" : "s") << "\n";
  }
  return os.str();
}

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
  mutable std::mutex mutex;  ///< guards report; held by run() except while it waits
  LaunchReport report;
  Clock::time_point t0;
  unsigned terminate_seen = 0;
  int next_participant_id = 0;  // unique_participant_ids

  Impl(LaunchSpec s, SupervisorOptions o)
      : spec(std::move(s)), opts(std::move(o)), shm(opts.shm), rt(spec.processes.size()) {
    report.launch = spec.name;
    for (const auto& p : spec.processes) {
      ProcessReport r;
      r.name = p.name;
      r.role = p.role;
      report.processes.push_back(r);
    }
    if (::pipe2(wake, O_CLOEXEC | O_NONBLOCK) != 0) {
      throw std::system_error(errno, std::system_category(), "launch: pipe2");
    }
  }
  ~Impl() {
    for (int fd : wake) {
      if (fd >= 0) ::close(fd);
    }
  }

  double elapsed_s() const { return seconds(Clock::now() - t0); }

  void log(const std::string& line) const {
    if (opts.log == nullptr) return;
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%7.3f", elapsed_s());
    *opts.log << "[launch " << spec.name << " " << stamp << "] " << line << std::endl;
  }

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
  void wait_events(std::unique_lock<std::mutex>& lk, double timeout_s) {
    const int sig_fd = detail::signal_pipe_fd();
    lk.unlock();
    pollfd fds[2] = {{wake[0], POLLIN, 0}, {sig_fd, POLLIN, 0}};
    const double t = std::clamp(timeout_s, 0.0, kMaxWait_s);
    ::poll(fds, 2, static_cast<int>(std::ceil(t * 1000.0)));
    detail::drain(wake[0]);
    detail::drain(sig_fd);
    lk.lock();
  }

  void prepare() {
    const auto base = current_environment();
    std::set<int> domains;
    bool uses_sbnav = false;
    for (const auto& p : spec.processes) uses_sbnav = uses_sbnav || p.command.front() == "sbnav";
    const std::string exe =
        opts.sbnav_executable.empty() && uses_sbnav ? self_executable() : opts.sbnav_executable;
    for (std::size_t i = 0; i < spec.processes.size(); ++i) {
      const ProcessSpec& p = spec.processes[i];
      const auto env = process_environment(spec, p, base);
      const auto path = env.find("PATH");
      try {
        rt[i].argv = resolve_command(
            p, exe, path == env.end() ? "/usr/local/bin:/usr/bin:/bin" : path->second);
      } catch (const LaunchError&) {
        report.processes[i].state = ProcessState::kFailed;
        throw;
      }
      for (const auto& [k, v] : env) rt[i].env.push_back(k + "=" + v);
      // The DDS domain this child's participants join (sbnav's components: $SBNAV_DOMAIN, else
      // 0): only those domains' dead ports are held.
      const auto dom = env.find("SBNAV_DOMAIN");
      char* end = nullptr;
      const long d = dom == env.end() || dom->second.empty() ? 0 : std::strtol(dom->second.c_str(), &end, 10);
      if (dom == env.end() || dom->second.empty() || (*end == '\0' && d >= 0 && d <= 232)) domains.insert(static_cast<int>(d));
    }
    shm.hold_only_domains(domains);
  }

  int open_output(const ProcessSpec& p) const {
    if (p.output == Output::kInherit) return -1;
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

  void start(std::size_t i, int restart) {
    const ProcessSpec& p = spec.processes[i];
    ProcessReport& r = report.processes[i];
    ExecPlan plan;
    plan.argv_s = rt[i].argv;
    plan.envp_s = rt[i].env;
    plan.envp_s.push_back("SBNAV_LAUNCH_RESTART=" + std::to_string(restart));
    plan.envp_s.push_back("SBNAV_PROCESS_NAME=" + p.name);  // the name its log lines show
    // Ids 0..119 keep the ports inside the domain's range (participant id gain 2, 250 ports
    // per domain); past that, Fast DDS picks (only a launch with 120 starts gets there).
    if (spec.unique_participant_ids && next_participant_id < 120)
      plan.envp_s.push_back("SBNAV_PARTICIPANT_ID=" + std::to_string(next_participant_id++));
    for (auto& s : plan.argv_s) plan.argv.push_back(s.data());
    plan.argv.push_back(nullptr);
    for (auto& s : plan.envp_s) plan.envp.push_back(s.data());
    plan.envp.push_back(nullptr);
    Fd out(open_output(p));
    if (p.output != Output::kInherit && out.get() < 0) {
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

  void clean_shm(ProcessReport* after) {
    const auto removed = shm.clean();
    // Ports are held only after a death (the final clean comes after release()).
    if (const auto& held = shm.last_held(); after != nullptr && !held.empty()) {
      std::string ports;
      for (const unsigned port : held) ports += (ports.empty() ? "" : ", ") + std::to_string(port);
      after->shm_ports_held.insert(after->shm_ports_held.end(), held.begin(), held.end());
      log("holding the shared-memory port(s) " + ports + " of " + after->name +
          " until the end: no later participant takes them over");
    }
    if (removed.empty()) return;
    if (after != nullptr) after->shm_removed += static_cast<int>(removed.size());
    report.shm_removed.insert(report.shm_removed.end(), removed.begin(), removed.end());
    log("removed " + std::to_string(removed.size()) + " shared-memory file(s) from " +
        shm.config().dir);
  }

  /// Records an exit; returns a failure message when the process gave up.
  std::string handle_exit(std::size_t i, const ExitStatus& st, bool stopping) {
    const ProcessSpec& p = spec.processes[i];
    ProcessReport& r = report.processes[i];
    r.last = st;
    rt[i].pid = -1;
    log(p.name + ": pid " + std::to_string(r.pids.back()) + " ended, " + st.describe());
    if (stopping) {
      r.state = ProcessState::kStopped;
      return {};
    }
    if (st.kind == ExitStatus::Kind::kSignaled) clean_shm(&r);
    if (st.success()) {
      r.state = ProcessState::kExited;
      return {};
    }
    if (r.restarts < p.restart.max_restarts) {
      const double delay = backoff_delay_s(p.restart, r.restarts + 1);
      r.state = ProcessState::kPending;
      rt[i].next_start = Clock::now() + from_seconds(delay);
      char msg[96];
      std::snprintf(msg, sizeof msg, ": restart %d of %d in %.2f s", r.restarts + 1,
                    p.restart.max_restarts, delay);
      log(p.name + msg);
      return {};
    }
    r.state = ProcessState::kFailed;
    return p.name + " gave up after " + std::to_string(r.restarts) + " restart" +
           (r.restarts == 1 ? "" : "s") + " (last: " + st.describe() + ")";
  }

  /// Reaps the processes that ended; returns the first give-up message. While stopping, a
  /// leader whose group still has live members stays a zombie (which keeps the group id
  /// reserved) until they are gone or `grace_over`: they get the same grace.
  std::string reap(bool stopping, bool grace_over = false) {
    std::string failure;
    for (std::size_t i = 0; i < rt.size(); ++i) {
      const pid_t pid = rt[i].pid;
      if (pid <= 0) continue;
      siginfo_t info{};
      if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0) {
        if (errno == EINTR) continue;
        // ECHILD: someone else reaped it (SIGCHLD ignored, or a waitpid(-1) elsewhere).
        log(spec.processes[i].name + ": pid " + std::to_string(pid) +
            " vanished (reaped elsewhere)");
        const std::string f = handle_exit(i, ExitStatus{}, stopping);
        if (failure.empty()) failure = f;
        continue;
      }
      if (info.si_pid == 0) continue;
      if (stopping && !grace_over && detail::group_has_others(pid, pid)) continue;
      // The leader is a zombie and keeps its id reserved: nothing else can own this group.
      ::kill(-pid, SIGKILL);
      int status = 0;
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      const std::string f = handle_exit(i, from_wait_status(status), stopping);
      if (failure.empty()) failure = f;
    }
    return failure;
  }

  bool any_running() const {
    return std::any_of(rt.begin(), rt.end(), [](const Runtime& x) { return x.pid > 0; });
  }

  /// Launch complete: every main exited 0, or with no main, nothing is left to run.
  bool complete() const {
    bool has_main = false, mains_done = true, all_done = true;
    for (const auto& r : report.processes) {
      if (r.role == Role::kMain) {
        has_main = true;
        mains_done = mains_done && r.state == ProcessState::kExited;
      }
      all_done = all_done && r.state == ProcessState::kExited;
    }
    return has_main ? mains_done : all_done;
  }

  void stop_all(std::unique_lock<std::mutex>& lk) {
    for (std::size_t i = 0; i < rt.size(); ++i) {
      ProcessReport& r = report.processes[i];
      if (rt[i].pid <= 0 && r.state == ProcessState::kPending && r.starts > 0)
        r.state = ProcessState::kStopped;  // a restart that will not happen
    }
    std::set<int> stages;
    for (const auto& p : spec.processes) stages.insert(p.stop_stage);
    for (int stage : stages) {
      if (!stop_stage(lk, stage, stages.size() > 1)) return;  // a second signal: all killed
    }
  }

  /// SIGTERM to the running processes of one stop stage, SIGKILL after the grace period (or at
  /// a second SIGINT / SIGTERM, which also kills every later stage: returns false then).
  bool stop_stage(std::unique_lock<std::mutex>& lk, int stage, bool staged) {
    auto in_stage = [&](std::size_t i) { return spec.processes[i].stop_stage == stage; };
    auto stage_running = [&] {
      for (std::size_t i = 0; i < rt.size(); ++i)
        if (in_stage(i) && rt[i].pid > 0) return true;
      return false;
    };
    for (std::size_t i = 0; i < rt.size(); ++i) {
      if (!in_stage(i) || rt[i].pid <= 0) continue;
      ::kill(-rt[i].pid, SIGTERM);
      report.processes[i].state = ProcessState::kStopping;
    }
    if (!stage_running()) return true;
    char msg[96];
    if (staged)
      std::snprintf(msg, sizeof msg, "stopping stage %d: SIGTERM sent, grace %g s", stage, spec.grace_s);
    else
      std::snprintf(msg, sizeof msg, "stopping: SIGTERM sent, grace %g s", spec.grace_s);
    log(msg);
    const auto deadline = Clock::now() + from_seconds(spec.grace_s);
    const unsigned signals_at = detail::terminate_count();
    bool killed = false, again = false;
    for (;;) {
      reap(true, killed);
      if (!(again ? any_running() : stage_running())) break;
      again = again || (opts.handle_signals && detail::terminate_count() != signals_at);
      if (!killed && (Clock::now() >= deadline || again)) {
        for (std::size_t i = 0; i < rt.size(); ++i) {
          if (rt[i].pid <= 0 || !(again || in_stage(i))) continue;
          log(spec.processes[i].name + ": still running, SIGKILL");
          ::kill(-rt[i].pid, SIGKILL);
          report.processes[i].state = ProcessState::kStopping;
        }
        killed = true;
      }
      wait_events(lk, killed ? kMaxWait_s : seconds(deadline - Clock::now()));
    }
    return !again;
  }

  void kill_all_now() noexcept {
    for (auto& x : rt) {
      if (x.pid <= 0) continue;
      ::kill(-x.pid, SIGKILL);
      while (::waitpid(x.pid, nullptr, 0) < 0 && errno == EINTR) {
      }
      x.pid = -1;
    }
  }

  void supervise(std::unique_lock<std::mutex>& lk) {
    try {
      prepare();
    } catch (const LaunchError& e) {
      finish(Outcome::kFailed, 0, e.what());
      return;
    }
    if (stop_requested.load()) {
      finish(Outcome::kStopped, 0, "stop requested before the start");
      return;
    }
    shm.snapshot();
    std::string failure;
    try {
      const auto begin = Clock::now();
      for (std::size_t i = 0; i < rt.size(); ++i) {
        if (spec.processes[i].start_delay_s > 0.0) {
          rt[i].next_start = begin + from_seconds(spec.processes[i].start_delay_s);
          char delay[32];
          std::snprintf(delay, sizeof delay, "%.3g", spec.processes[i].start_delay_s);
          log(spec.processes[i].name + ": starts in " + delay + " s");
        } else {
          start(i, 0);
        }
      }
    } catch (const LaunchError& e) {
      failure = e.what();
    }
    Outcome outcome = Outcome::kFailed;
    int sig = 0;
    std::string why = failure;
    while (failure.empty()) {
      failure = reap(false);
      if (!failure.empty()) {
        why = failure;
        break;
      }
      if (interrupted()) {
        outcome = Outcome::kInterrupted;
        sig = detail::last_terminate_signal();
        why = std::string("interrupted by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM");
        break;
      }
      if (stop_requested.load()) {
        outcome = Outcome::kStopped;
        why = "stop requested";
        break;
      }
      if (complete()) {
        outcome = Outcome::kCompleted;
        bool has_main = false;
        for (const auto& p : spec.processes) has_main = has_main || p.role == Role::kMain;
        why = has_main ? "every main process exited 0" : "every process exited 0";
        break;
      }
      double timeout = kMaxWait_s;
      const auto now = Clock::now();
      try {
        for (std::size_t i = 0; i < rt.size(); ++i) {
          ProcessReport& r = report.processes[i];
          if (r.state != ProcessState::kPending) continue;
          if (rt[i].next_start <= now) {
            start(i, r.starts == 0 ? 0 : r.restarts + 1);  // a delayed first start, or a restart
          } else {
            timeout = std::min(timeout, seconds(rt[i].next_start - now));
          }
        }
      } catch (const LaunchError& e) {
        failure = why = e.what();
        break;
      }
      wait_events(lk, timeout);
    }
    log(why);
    stop_all(lk);
    shm.release();  // every child has stopped: the held ports go with the rest
    clean_shm(nullptr);
    finish(outcome, sig, why);
  }
};

Supervisor::Supervisor(LaunchSpec spec, SupervisorOptions opts) {
  validate(spec);
  impl_ = std::make_unique<Impl>(std::move(spec), std::move(opts));
}

Supervisor::~Supervisor() = default;

LaunchReport Supervisor::run() {
  Impl& m = *impl_;
  if (m.ran.exchange(true)) throw std::logic_error("launch: Supervisor::run() called twice");
  detail::SignalScope signals(m.opts.handle_signals);
  std::unique_lock<std::mutex> lk(m.mutex);
  m.t0 = Clock::now();
  m.terminate_seen = detail::terminate_count();
  try {
    m.supervise(lk);
  } catch (...) {
    if (!lk.owns_lock()) lk.lock();
    m.kill_all_now();
    throw;
  }
  m.report.wall_s = m.elapsed_s();
  return m.report;
}

void Supervisor::request_stop() noexcept {
  impl_->stop_requested.store(true);
  const char b = 1;
  const ssize_t w = ::write(impl_->wake[1], &b, 1);
  (void)w;
}

LaunchReport Supervisor::status() const {
  std::lock_guard<std::mutex> lk(impl_->mutex);
  LaunchReport r = impl_->report;
  if (impl_->t0 != Clock::time_point{}) r.wall_s = impl_->elapsed_s();
  return r;
}

}  // namespace sbnav::launch
