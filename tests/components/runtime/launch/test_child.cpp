// sbnav_test_child: a scriptable child process for the launch tests. Runs its actions in order:
//   --pidfile DIR        write DIR/$SBNAV_PROCESS_NAME.$SBNAV_LAUNCH_RESTART.pid (its pid)
//   --touch PATH         create PATH ("%p" becomes the pid) and close it
//   --hold PATH          create PATH and keep it open
//   --port-lock SHM FIRST DIR
//                        take a port as Fast DDS 2.9's SHM transport does: flock SHM/fastrtps_port<N>_el
//                        (created if missing) for N = FIRST, FIRST+2, ... until one is free; keep
//                        it and write N in DIR/$SBNAV_PROCESS_NAME.$SBNAV_LAUNCH_RESTART.port
//   --ignore-term        ignore SIGTERM
//   --grandchild DIR     fork a child in the same process group that sleeps 30 s even when
//                        orphaned, and writes its pid in DIR/$SBNAV_PROCESS_NAME.grandchild.pid
//                        once its SIGTERM handler is in place (waited for); on SIGTERM it
//                        creates DIR/$SBNAV_PROCESS_NAME.grandchild.term and exits
//   --print-env NAME     print NAME=value (or NAME unset) on stdout
//   --wait-for PATH      wait until PATH exists (exit 3 after 30 s)
//   --sleep S            sleep S seconds
//   --crash              die by SIGSEGV (no core file)
//   --exit N             exit with status N
// then exits 0. Whenever it waits, it exits 4 as soon as its parent has changed, so a test
// that dies cannot leave it running (the grandchild excepted: the tests kill it by pid).

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace {

pid_t g_parent = 0;
char g_term_marker[4096];

extern "C" void mark_and_exit(int) {
  const int fd = ::open(g_term_marker, O_WRONLY | O_CREAT, 0644);
  if (fd >= 0) ::close(fd);
  ::_exit(0);
}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v == nullptr ? std::string() : std::string(v);
}

std::string with_pid(std::string s) {
  const auto at = s.find("%p");
  if (at != std::string::npos) s.replace(at, 2, std::to_string(::getpid()));
  return s;
}

void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  FILE* f = std::fopen(tmp.c_str(), "w");
  if (f == nullptr) std::exit(5);
  std::fputs(text.c_str(), f);
  std::fclose(f);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) std::exit(5);
}

void nap(double s, bool orphan_exits = true) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
  while (std::chrono::steady_clock::now() < end) {
    if (orphan_exits && ::getppid() != g_parent) std::_Exit(4);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

int main(int argc, char** argv) {
  g_parent = ::getppid();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const std::string arg = i + 1 < argc ? argv[i + 1] : "";
    if (a == "--pidfile") {
      write_atomically(
          arg + "/" + env("SBNAV_PROCESS_NAME") + "." + env("SBNAV_LAUNCH_RESTART") + ".pid",
          std::to_string(::getpid()) + "\n");
      ++i;
    } else if (a == "--touch" || a == "--hold") {
      const int fd = ::open(with_pid(arg).c_str(), O_WRONLY | O_CREAT, 0644);
      if (fd < 0) return 5;
      if (a == "--touch") ::close(fd);
      ++i;
    } else if (a == "--port-lock") {
      if (i + 3 >= argc) return 2;
      const std::string dir = argv[i + 3];
      int port = std::atoi(argv[i + 2]);
      for (;; port += 2) {
        if (port > 65535) return 5;
        const std::string lock = arg + "/fastrtps_port" + std::to_string(port) + "_el";
        const int fd = ::open(lock.c_str(), O_RDONLY | O_CREAT, 0666);
        if (fd < 0) return 5;
        if (::flock(fd, LOCK_EX | LOCK_NB) == 0) break;  // kept open and locked until exit
        ::close(fd);
      }
      write_atomically(dir + "/" + env("SBNAV_PROCESS_NAME") + "." + env("SBNAV_LAUNCH_RESTART") + ".port",
                       std::to_string(port) + "\n");
      i += 3;
    } else if (a == "--ignore-term") {
      ::signal(SIGTERM, SIG_IGN);
    } else if (a == "--grandchild") {
      const std::string pidfile = arg + "/" + env("SBNAV_PROCESS_NAME") + ".grandchild.pid";
      const pid_t pid = ::fork();
      if (pid == 0) {
        std::snprintf(g_term_marker, sizeof g_term_marker, "%s/%s.grandchild.term", arg.c_str(),
                      env("SBNAV_PROCESS_NAME").c_str());
        ::signal(SIGTERM, mark_and_exit);
        write_atomically(pidfile, std::to_string(::getpid()) + "\n");  // ready for SIGTERM
        nap(30.0, false);
        std::_Exit(0);
      }
      if (pid < 0) return 5;
      while (::access(pidfile.c_str(), F_OK) != 0) nap(0.005);
      ++i;
    } else if (a == "--print-env") {
      const char* v = std::getenv(arg.c_str());
      std::printf("%s%s%s\n", arg.c_str(), v ? "=" : " unset", v ? v : "");
      std::fflush(stdout);
      ++i;
    } else if (a == "--wait-for") {
      for (int k = 0; ::access(arg.c_str(), F_OK) != 0; ++k) {
        if (k > 1500) return 3;
        nap(0.02);
      }
      ++i;
    } else if (a == "--sleep") {
      nap(std::atof(arg.c_str()));
      ++i;
    } else if (a == "--crash") {
      const rlimit none{0, 0};
      ::setrlimit(RLIMIT_CORE, &none);
      ::signal(SIGSEGV, SIG_DFL);
      ::raise(SIGSEGV);
    } else if (a == "--exit") {
      return std::atoi(arg.c_str());
    } else {
      std::fprintf(stderr, "sbnav_test_child: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  return 0;
}
