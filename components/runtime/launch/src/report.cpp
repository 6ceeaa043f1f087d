/// @file
/// Reporting a launch: exit statuses, states and outcomes as text, and the report table.

#include <cstdio>
#include <cstring>
#include <sstream>

#include "sbnav/runtime/launch/supervisor.hpp"

namespace sbnav::runtime::launch {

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
    case ProcessState::kNotStarted:
      return "not started";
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
  std::snprintf(line, sizeof line, "%-16s %-7s %-11s %6s %8s  %-18s %4s  %s\n", "process", "role",
                "state", "starts", "restarts", "last", "shm", "pids");
  os << line;
  for (const auto& p : processes) {
    std::string pids;
    for (const pid_t pid : p.pids) pids += (pids.empty() ? "" : ",") + std::to_string(pid);
    std::snprintf(line, sizeof line, "%-16s %-7s %-11s %6d %8d  %-18s %4d  ", p.name.c_str(),
                  p.role == Role::kMain ? "main" : "service", to_string(p.state), p.starts,
                  p.restarts, p.last.describe().c_str(), p.shm_removed);
    os << line << (pids.empty() ? "-" : pids) << "\n";
  }
  for (const auto& p : processes) {
    if (!p.why.empty()) os << p.name << ": " << to_string(p.state) << ": " << p.why << "\n";
  }
  if (!shm_removed.empty()) {
    os << "removed " << shm_removed.size() << " leftover shared-memory file"
       << (shm_removed.size() == 1 ? "" : "s") << "\n";
  }
  return os.str();
}

}  // namespace sbnav::runtime::launch
