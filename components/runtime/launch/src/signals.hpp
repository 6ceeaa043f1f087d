#pragma once
// Process-wide signal plumbing for the supervisor (internal). The only global state of the
// launch library; see supervisor.hpp.

namespace sbnav::runtime::launch::detail {

/// While alive, SIGCHLD (and with `terminate`, SIGINT and SIGTERM) write a byte to the
/// self-pipe. Reference-counted across concurrent scopes; the last one restores the
/// handlers it found.
class SignalScope {
 public:
  explicit SignalScope(bool terminate);
  ~SignalScope();
  SignalScope(const SignalScope&) = delete;
  SignalScope& operator=(const SignalScope&) = delete;

 private:
  bool terminate_;
};

/// The self-pipe's read end (non-blocking; created on first use, never closed).
int signal_pipe_fd();
/// Reads whatever is in a non-blocking pipe.
void drain(int fd);
/// SIGINT/SIGTERM received while some scope handled them, and the number of the last one.
unsigned terminate_count();
int last_terminate_signal();

}  // namespace sbnav::runtime::launch::detail
