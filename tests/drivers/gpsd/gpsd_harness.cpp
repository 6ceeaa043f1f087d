#include "gpsd_harness.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "sbnav/drivers/common/text.hpp"

namespace sbnav::gnsstest {

namespace fs = std::filesystem;

bool have_program(const std::string& program) {
  if (program.find('/') != std::string::npos) return ::access(program.c_str(), X_OK) == 0;
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (!dir.empty() && ::access((dir + "/" + program).c_str(), X_OK) == 0) return true;
  }
  // gpsd lives in /usr/sbin, often not on a user's PATH.
  return ::access(("/usr/sbin/" + program).c_str(), X_OK) == 0;
}

std::uint16_t free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  if (s < 0) throw std::runtime_error("socket");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    ::close(s);
    throw std::runtime_error("cannot find a free port");
  }
  ::close(s);
  return ntohs(a.sin_port);
}

TempDir::TempDir() {
  std::string tmpl = (fs::temp_directory_path() / "sbnav_gnss_XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp");
  path_ = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::map<std::int64_t, ShmSegment> shm_segments() {
  // key shmid perms size cpid lpid nattch uid gid cuid cgid atime dtime ctime rss swap
  std::map<std::int64_t, ShmSegment> out;
  std::ifstream f("/proc/sysvipc/shm");
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::istringstream ss(line);
    std::int64_t key = 0, id = 0, perms = 0, size = 0, cpid = 0, lpid = 0, nattch = 0;
    if (ss >> key >> id >> perms >> size >> cpid >> lpid >> nattch)
      out[id] = ShmSegment{key, nattch, static_cast<pid_t>(cpid)};
  }
  return out;
}

bool Process::private_ipc_available() {
  static const bool ok = [] {
    if (!have_program("unshare")) return false;
    const std::string cmd = ::geteuid() == 0 ? "unshare --ipc true" : "unshare -r --ipc true";
    return std::system((cmd + " >/dev/null 2>&1").c_str()) == 0;
  }();
  return ok;
}

Process::Process(const std::vector<std::string>& argv_in, const std::string& log_path,
                 const std::map<std::string, std::string>& env, bool private_ipc) {
  std::vector<std::string> argv;
  if (private_ipc && private_ipc_available()) {
    argv.push_back("unshare");
    if (::geteuid() != 0) argv.push_back("-r");
    argv.push_back("--ipc");
  }
  argv.insert(argv.end(), argv_in.begin(), argv_in.end());
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot open " + log_path);
  pid_ = ::fork();
  if (pid_ < 0) {
    ::close(fd);
    throw std::runtime_error("fork");
  }
  if (pid_ == 0) {
    ::setpgid(0, 0);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, 0);
    for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
    ::setenv("PATH",
             (std::string(std::getenv("PATH") ? std::getenv("PATH") : "/usr/bin:/bin") +
              ":/usr/sbin:/sbin")
                 .c_str(),
             1);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  ::setpgid(pid_, pid_);  // both sides, so signal_group() never races the child
  ::close(fd);
}

Process::~Process() { stop(); }

bool Process::running() {
  if (reaped_) return false;
  const pid_t r = ::waitpid(pid_, &status_, WNOHANG);
  if (r == pid_) reaped_ = true;
  return !reaped_;
}

int Process::wait(std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (running()) {
    if (std::chrono::steady_clock::now() >= until) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status_) ? WEXITSTATUS(status_) : 128 + WTERMSIG(status_);
}

void Process::signal_group(int sig) {
  if (pid_ > 0) ::kill(-pid_, sig);
}

void Process::stop(std::chrono::milliseconds grace) {
  if (pid_ <= 0) return;
  if (running()) {
    signal_group(SIGTERM);
    if (wait(grace) < 0) {
      signal_group(SIGKILL);
      wait(std::chrono::milliseconds(5000));
    }
  }
  // What the child started may outlive it (gpsfake's gpsd): the group goes too.
  ::kill(-pid_, SIGKILL);
}

LogScan scan_log(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot read " + path);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  LogScan out;
  sim::emulators::nmea::generator::Splitter splitter;
  auto angle = [](std::string_view v, std::string_view hemi, int deg_digits, double& deg) {
    if (v.size() <= static_cast<std::size_t>(deg_digits)) return false;
    std::int64_t d = 0;
    double minutes = 0.0;
    if (!drivers::common::parse_int(v.substr(0, static_cast<std::size_t>(deg_digits)), d) ||
        !drivers::common::parse_double(v.substr(static_cast<std::size_t>(deg_digits)), minutes))
      return false;
    deg = static_cast<double>(d) + minutes / 60.0;
    if (hemi == "S" || hemi == "W") deg = -deg;
    return hemi == "N" || hemi == "S" || hemi == "E" || hemi == "W";
  };
  auto on = [&](const sim::emulators::nmea::generator::Sentence& s) {
    if (s.type != "GGA") return;
    std::string_view fld[16];
    const std::size_t n = drivers::common::split(s.fields, ',', fld, 16);
    std::int64_t quality = 0;
    if (n < 6 || !drivers::common::parse_int(fld[5], quality) || quality <= 0) return;
    LogPosition p;
    if (angle(fld[1], fld[2], 2, p.lat_deg) && angle(fld[3], fld[4], 3, p.lon_deg))
      out.gga.push_back(p);
  };
  splitter.feed(bytes, on);
  splitter.flush(on);
  out.counters = splitter.counters();
  return out;
}

Collector::Collector(const std::string& fix_topic, const std::string& component_name)
    : component_(component_name),
      participant_("gnss_test_collector"),
      fix_reader_(participant_, fix_topic,
                  [this](const msg::GnssFix& f) {
                    std::lock_guard<std::mutex> lock(m_);
                    fixes_.push_back(f);
                    cv_.notify_all();
                  }),
      health_reader_(participant_, "rt/sbnav/health", [this](const msg::Health& h) {
        if (h.component_name() != component_) return;
        std::lock_guard<std::mutex> lock(m_);
        health_.push_back(h);
        cv_.notify_all();
      }) {}

std::vector<msg::GnssFix> Collector::fixes() const {
  std::lock_guard<std::mutex> lock(m_);
  return fixes_;
}

std::vector<msg::Health> Collector::health() const {
  std::lock_guard<std::mutex> lock(m_);
  return health_;
}

std::size_t Collector::fix_count() const {
  std::lock_guard<std::mutex> lock(m_);
  return fixes_.size();
}

bool Collector::wait_for(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (pred()) return true;
    if (std::chrono::steady_clock::now() >= until) return false;
    std::unique_lock<std::mutex> lock(m_);
    cv_.wait_for(lock, std::chrono::milliseconds(50));
  }
}

std::uint64_t Collector::last_counter(const std::string& name) const {
  std::lock_guard<std::mutex> lock(m_);
  if (health_.empty()) return 0;
  for (const auto& c : health_.back().counters())
    if (c.name() == name) return c.value();
  return 0;
}

int Collector::last_state() const {
  std::lock_guard<std::mutex> lock(m_);
  return health_.empty() ? -1 : health_.back().state();
}

void use_private_domain() {
  ::setenv("SBNAV_DOMAIN", std::to_string(20 + ::getpid() % 200).c_str(), 1);
}

}  // namespace sbnav::gnsstest
