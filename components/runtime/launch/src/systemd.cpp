#include "sbnav/runtime/launch/systemd.hpp"

#include <systemd/sd-daemon.h>

#include <cstdlib>

namespace sbnav::runtime::launch {

ServiceHealth service_health(const LaunchReport& r) {
  ServiceHealth h;
  int running = 0, restarts = 0;
  bool all_started = true, failed = false, all_well = true;
  std::string down;
  for (const auto& p : r.processes) {
    restarts += p.restarts;
    if (p.starts == 0) all_started = false;
    switch (p.state) {
      case ProcessState::kRunning: ++running; break;
      case ProcessState::kExited: break;
      case ProcessState::kFailed:
        failed = true;
        all_well = false;
        down += (down.empty() ? "" : ", ") + p.name + " failed";
        break;
      case ProcessState::kPending:
        all_well = false;
        if (p.starts > 0) down += (down.empty() ? "" : ", ") + p.name + " restarting";
        break;
      case ProcessState::kNotStarted:
      case ProcessState::kStopping:
      case ProcessState::kStopped:
        all_well = false;
        down += (down.empty() ? "" : ", ") + p.name + " stopping";
        break;
    }
  }
  h.ready = all_started && !failed;
  h.healthy = h.ready && all_well;
  h.status = std::to_string(running) + "/" + std::to_string(r.processes.size()) + " running";
  if (!all_started && !failed) h.status += " (starting)";
  if (!down.empty()) h.status += ": " + down;
  h.status += ", " + std::to_string(restarts) + (restarts == 1 ? " restart" : " restarts");
  return h;
}

SystemdNotifier::SystemdNotifier() {
  const char* sock = std::getenv("NOTIFY_SOCKET");
  active_ = sock != nullptr && *sock != '\0';
  std::uint64_t usec = 0;
  if (active_ && sd_watchdog_enabled(0, &usec) > 0) watchdog_usec_ = usec;
}

void SystemdNotifier::send(const std::string& state) {
  if (active_) sd_notify(0, state.c_str());
}

void SystemdNotifier::pass(const LaunchReport& r) {
  if (!active_) return;
  const ServiceHealth h = service_health(r);
  std::string msg;
  if (h.status != last_status_) {
    msg += "STATUS=" + h.status + "\n";
    last_status_ = h.status;
  }
  if (h.ready && !ready_sent_) {
    msg += "READY=1\n";
    ready_sent_ = true;
  }
  const auto now = std::chrono::steady_clock::now();
  if (watchdog_usec_ > 0 && h.healthy &&
      now - last_ping_ >= std::chrono::microseconds(watchdog_usec_ / 3)) {
    msg += "WATCHDOG=1\n";
    last_ping_ = now;
  }
  if (!msg.empty()) send(msg);
}

void SystemdNotifier::stopping(const std::string& why) { send("STOPPING=1\nSTATUS=stopping: " + why); }

}  // namespace sbnav::runtime::launch
