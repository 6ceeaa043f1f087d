/// @file
/// Supervising a launch: starting in order, reaping, restarting with back-off, staged stops.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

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
#include <stdexcept>
#include <system_error>

#include "procfs.hpp"
#include "signals.hpp"
#include "supervisor_impl.hpp"

namespace sbnav::runtime::launch {

namespace {
/// The processes that run: `enabled: false` ones are left out here, once, for everything after.
LaunchSpec enabled_only(LaunchSpec s) {
  s.processes.erase(std::remove_if(s.processes.begin(), s.processes.end(), [](const ProcessSpec& p) { return !p.enabled; }),
                    s.processes.end());
  return s;
}
}  // namespace

Supervisor::Impl::Impl(LaunchSpec s, SupervisorOptions o)
    : spec(enabled_only(std::move(s))), opts(std::move(o)), shm(opts.shm), rt(spec.processes.size()) {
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

Supervisor::Impl::~Impl() {
  for (int fd : wake) {
    if (fd >= 0) ::close(fd);
  }
}

void Supervisor::Impl::log(const std::string& line, bool warning) const {
  if (opts.log == nullptr) return;
  char stamp[32];
  std::snprintf(stamp, sizeof stamp, "%7.3f", elapsed_s());
  if (opts.syslog_prefix) *opts.log << (warning ? "<4>" : "<6>");
  *opts.log << "[launch " << spec.name << " " << stamp << "] " << line << std::endl;
}

void Supervisor::Impl::wait_events(std::unique_lock<std::mutex>& lk, double timeout_s) {
  const int sig_fd = detail::signal_pipe_fd();
  lk.unlock();
  pollfd fds[2] = {{wake[0], POLLIN, 0}, {sig_fd, POLLIN, 0}};
  const double t = std::clamp(timeout_s, 0.0, kMaxWait_s);
  ::poll(fds, 2, static_cast<int>(std::ceil(t * 1000.0)));
  detail::drain(wake[0]);
  detail::drain(sig_fd);
  lk.lock();
}

void Supervisor::Impl::prepare() {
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

void Supervisor::Impl::clean_shm(ProcessReport* after) {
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

std::string Supervisor::Impl::handle_exit(std::size_t i, const ExitStatus& st, bool stopping) {
  const ProcessSpec& p = spec.processes[i];
  ProcessReport& r = report.processes[i];
  r.last = st;
  rt[i].pid = -1;
  log(p.name + ": pid " + std::to_string(r.pids.back()) + " ended, " + st.describe(),
      !stopping && !st.success());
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
    log(p.name + msg, true);
    return {};
  }
  r.state = ProcessState::kFailed;
  return p.name + " gave up after " + std::to_string(r.restarts) + " restart" +
         (r.restarts == 1 ? "" : "s") + " (last: " + st.describe() + ")";
}

std::string Supervisor::Impl::reap(bool stopping, bool grace_over) {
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

bool Supervisor::Impl::complete() const {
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

void Supervisor::Impl::stop_all(std::unique_lock<std::mutex>& lk, const std::string& why) {
  for (std::size_t i = 0; i < rt.size(); ++i) {
    ProcessReport& r = report.processes[i];
    if (rt[i].pid > 0 || r.state != ProcessState::kPending) continue;
    if (r.starts > 0) {
      r.state = ProcessState::kStopped;  // a restart that will not happen
      continue;
    }
    // A delayed first start the launch outlived: "pending" would read as if it still might.
    char text[160];
    std::snprintf(text, sizeof text, " after %.3g s, before its start delay of %.3g s ended",
                  elapsed_s(), spec.processes[i].start_delay_s);
    r.state = ProcessState::kNotStarted;
    r.why = "the launch ended (" + why + ")" + text;
    log(spec.processes[i].name + ": not started: " + r.why);
  }
  std::set<int> stages;
  for (const auto& p : spec.processes) stages.insert(p.stop_stage);
  for (int stage : stages) {
    if (!stop_stage(lk, stage, stages.size() > 1)) return;  // a second signal: all killed
  }
}

bool Supervisor::Impl::stop_stage(std::unique_lock<std::mutex>& lk, int stage, bool staged) {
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
        log(spec.processes[i].name + ": still running, SIGKILL", true);
        ::kill(-rt[i].pid, SIGKILL);
        report.processes[i].state = ProcessState::kStopping;
      }
      killed = true;
    }
    wait_events(lk, killed ? kMaxWait_s : seconds(deadline - Clock::now()));
  }
  return !again;
}

void Supervisor::Impl::kill_all_now() noexcept {
  for (auto& x : rt) {
    if (x.pid <= 0) continue;
    ::kill(-x.pid, SIGKILL);
    while (::waitpid(x.pid, nullptr, 0) < 0 && errno == EINTR) {
    }
    x.pid = -1;
  }
}

void Supervisor::Impl::supervise(std::unique_lock<std::mutex>& lk) {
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
    if (opts.on_pass) opts.on_pass(report);
    wait_events(lk, timeout);
  }
  log(why, outcome == Outcome::kFailed);
  if (opts.on_stopping) opts.on_stopping(why);
  stop_all(lk, why);
  shm.release();  // every child has stopped: the held ports go with the rest
  clean_shm(nullptr);
  finish(outcome, sig, why);
}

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

}  // namespace sbnav::runtime::launch
