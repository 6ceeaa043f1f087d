#pragma once
/// @file
/// `sbnav launch` as a systemd service (Type=notify, sd_notify(3) from Debian's libsystemd).
///
/// - READY=1 once every process has started (after its start_delay_s) and none has failed:
///   units ordered after sbnav@auv start when the stack is up, not when the launcher forked.
/// - WATCHDOG=1, at a third of WatchdogSec, only while every process is healthy (running, or
///   exited 0 as a main); and only from the supervision loop itself, so a launcher whose loop
///   hangs stops feeding it too. A process in its restart back-off stops the feed: the
///   launcher's own restarts get their chance first (the shipped units set WatchdogSec above
///   the launch files' backoff_max_s), and a stack that stays down longer gets restarted
///   whole by systemd (Restart=on-failure takes the watchdog's SIGABRT as a failure).
/// - STATUS= one line, on every change ("4/4 running, 2 restarts" or
///   "3/4 running: dvl restarting, 3 restarts"), which `systemctl status sbnav@auv` shows.
/// - STOPPING=1 with the reason, when the launch stops.
/// Off systemd ($NOTIFY_SOCKET unset) every call is a no-op.

#include <chrono>
#include <cstdint>
#include <string>

#include "sbnav/runtime/launch/supervisor.hpp"

namespace sbnav::runtime::launch {

/// What a report says to systemd.
struct ServiceHealth {
  bool ready = false;    ///< every process started at least once, none failed
  bool healthy = false;  ///< ready, and every process running or exited 0
  std::string status;    ///< the STATUS= line
};
ServiceHealth service_health(const LaunchReport& r);

class SystemdNotifier {
 public:
  /// Reads $NOTIFY_SOCKET and the watchdog interval (sd_watchdog_enabled).
  SystemdNotifier();
  /// Whether systemd listens ($NOTIFY_SOCKET set).
  bool active() const { return active_; }
  /// The watchdog interval, 0 when systemd set none.
  std::uint64_t watchdog_usec() const { return watchdog_usec_; }
  /// Supervisor::on_pass.
  void pass(const LaunchReport& r);
  /// Supervisor::on_stopping.
  void stopping(const std::string& why);

 private:
  void send(const std::string& state);
  bool active_ = false;
  bool ready_sent_ = false;
  std::uint64_t watchdog_usec_ = 0;
  std::chrono::steady_clock::time_point last_ping_{};
  std::string last_status_;
};

}  // namespace sbnav::runtime::launch
