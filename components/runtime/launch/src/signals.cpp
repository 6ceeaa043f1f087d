#include "signals.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <mutex>
#include <system_error>

namespace sbnav::runtime::launch::detail {
namespace {

// Touched by the handlers: lock-free atomics only.
std::atomic<int> g_pipe_write{-1};
std::atomic<unsigned> g_terminate_count{0};
std::atomic<int> g_last_terminate{0};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<unsigned>::is_always_lock_free);

// Touched only by SignalScope, under g_mutex.
int g_pipe_read = -1;
std::mutex g_mutex;
int g_chld_users = 0;
int g_term_users = 0;
struct sigaction g_old_chld {};
struct sigaction g_old_int {};
struct sigaction g_old_term {};

extern "C" void on_signal(int sig) {
  const int saved = errno;
  if (sig == SIGINT || sig == SIGTERM) {
    g_last_terminate.store(sig);
    g_terminate_count.fetch_add(1);
  }
  const int fd = g_pipe_write.load();
  if (fd >= 0) {
    const char b = static_cast<char>(sig);
    const ssize_t r = ::write(fd, &b, 1);  // full pipe: a wake-up is pending anyway
    (void)r;
  }
  errno = saved;
}

void create_pipe_locked() {
  if (g_pipe_read >= 0) return;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC | O_NONBLOCK) != 0) {
    throw std::system_error(errno, std::system_category(), "launch: pipe2");
  }
  g_pipe_read = fds[0];
  g_pipe_write.store(fds[1]);
}

void install(int sig, struct sigaction* old) {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART | (sig == SIGCHLD ? SA_NOCLDSTOP : 0);
  if (::sigaction(sig, &sa, old) != 0) {
    throw std::system_error(errno, std::system_category(), "launch: sigaction");
  }
}

}  // namespace

SignalScope::SignalScope(bool terminate) : terminate_(terminate) {
  std::lock_guard<std::mutex> lk(g_mutex);
  create_pipe_locked();
  if (g_chld_users == 0) install(SIGCHLD, &g_old_chld);
  ++g_chld_users;
  if (terminate_) {
    if (g_term_users == 0) {
      install(SIGINT, &g_old_int);
      install(SIGTERM, &g_old_term);
    }
    ++g_term_users;
  }
}

SignalScope::~SignalScope() {
  std::lock_guard<std::mutex> lk(g_mutex);
  if (terminate_ && --g_term_users == 0) {
    ::sigaction(SIGINT, &g_old_int, nullptr);
    ::sigaction(SIGTERM, &g_old_term, nullptr);
  }
  if (--g_chld_users == 0) ::sigaction(SIGCHLD, &g_old_chld, nullptr);
}

int signal_pipe_fd() {
  std::lock_guard<std::mutex> lk(g_mutex);
  create_pipe_locked();
  return g_pipe_read;
}

void drain(int fd) {
  char buf[256];
  while (::read(fd, buf, sizeof buf) > 0) {
  }
}

unsigned terminate_count() { return g_terminate_count.load(); }
int last_terminate_signal() { return g_last_terminate.load(); }

}  // namespace sbnav::runtime::launch::detail
