#include "sbnav/runtime/launch/shm_cleaner.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <system_error>

#include "procfs.hpp"

namespace sbnav::runtime::launch {

namespace fs = std::filesystem;

ShmCleaner::ShmCleaner(ShmHygiene cfg) : cfg_(std::move(cfg)) {}

ShmCleaner::~ShmCleaner() { release(); }

namespace {

/// N of "fastrtps_port<N>_el", or nothing.
std::optional<unsigned> port_lock_number(const std::string& name) {
  static const std::string head = "fastrtps_port", tail = "_el";
  if (name.size() <= head.size() + tail.size() || name.rfind(head, 0) != 0 ||
      name.compare(name.size() - tail.size(), tail.size(), tail) != 0)
    return std::nullopt;
  const std::string digits = name.substr(head.size(), name.size() - head.size() - tail.size());
  if (digits.size() > 5 || digits.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  const unsigned long n = std::stoul(digits);
  if (n > 65535) return std::nullopt;
  return static_cast<unsigned>(n);
}

/// The segment of a port's or segment's named mutex: "fastrtps_port7411" of
/// "sem.fastrtps_port7411_mutex" (boost::interprocess::named_mutex), or nothing.
std::optional<std::string> mutex_segment(const std::string& name) {
  static const std::string head = "sem.", tail = "_mutex";
  if (name.size() <= head.size() + tail.size() || name.rfind(head, 0) != 0 ||
      name.compare(name.size() - tail.size(), tail.size(), tail) != 0)
    return std::nullopt;
  return name.substr(head.size(), name.size() - head.size() - tail.size());
}

}  // namespace

std::vector<unsigned> ShmCleaner::held() const {
  std::vector<unsigned> ports;
  for (const auto& [port, fd] : held_) ports.push_back(port);
  return ports;
}

void ShmCleaner::release() {
  for (const auto& [port, fd] : held_) {
    ::flock(fd, LOCK_UN);
    ::close(fd);
  }
  held_.clear();
  last_held_.clear();
  holding_ = false;
}

bool ShmCleaner::matches(const std::string& name) const {
  for (const auto& p : cfg_.prefixes) {
    if (!p.empty() && name.rfind(p, 0) == 0) return true;
  }
  return false;
}

std::vector<std::string> ShmCleaner::list() const {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (matches(name)) names.push_back(name);
  }
  return names;
}

void ShmCleaner::snapshot() {
  release();
  before_.clear();
  armed_ = false;
  if (!cfg_.enabled) return;
  std::error_code ec;
  const fs::path canon = fs::weakly_canonical(cfg_.dir, ec);
  dir_ = ec ? cfg_.dir : canon.string();
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  for (auto& n : list()) before_.insert(std::move(n));
  armed_ = true;
  holding_ = cfg_.hold_dead_ports;
}

std::vector<std::string> ShmCleaner::clean() {
  std::vector<std::string> removed;
  last_held_.clear();
  if (!armed_) return removed;
  std::vector<std::string> fresh;
  for (auto& n : list()) {
    if (!before_.count(n)) fresh.push_back(std::move(n));
  }
  if (fresh.empty()) return removed;
  const std::set<std::string> used =
      cfg_.keep_in_use ? detail::files_in_use(dir_) : std::set<std::string>{};
  const std::vector<std::string> all = list();
  const std::set<std::string> present(all.begin(), all.end());
  // Whether this pass removes `segment` (a segment is never a port's `_el` lock).
  const auto goes = [&](const std::string& segment) {
    return !before_.count(segment) && !(cfg_.keep_in_use && used.count(dir_ + "/" + segment));
  };
  for (const auto& n : fresh) {
    const std::string path = dir_ + "/" + n;
    if (used.count(path)) continue;
    // A port's named mutex is open only while it is locked, so it looks unused while its port
    // lives. Fast DDS's ~Port opens it to remove the port segment and, finding it gone, keeps
    // the segment for good: the fastrtps_port<N> files that -j2 test runs left behind (a
    // launcher's clean removed a concurrent test's mutexes). It goes with its segment only.
    if (const auto segment = mutex_segment(n); segment && present.count(*segment) && !goes(*segment)) continue;
    const auto port = port_lock_number(n);
    const bool in_our_domains = port && (cfg_.port_domains.empty() ||
                                         (*port >= 7400 && cfg_.port_domains.count(static_cast<int>((*port - 7400) / 250))));
    if (port && holding_ && !in_our_domains) continue;  // a concurrent launch's: neither held nor removed
    if (port && holding_) {
      // Nobody has it open, so nobody holds it: its owner died. Hold it in the owner's place.
      // A participant that took the port since the listing holds the lock, and keeps it.
      const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0) continue;
      if (const auto it = held_.find(*port); it != held_.end()) {
        // Held already, unless the file we hold was removed and this is a new one (Fast DDS's
        // zombie test creates and removes `_el` files of ports nobody owns).
        struct stat now{}, held{};
        if (::fstat(fd, &now) != 0 || ::fstat(it->second, &held) != 0 || now.st_ino == held.st_ino) {
          ::close(fd);
          continue;
        }
        ::close(it->second);
        held_.erase(it);
      }
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        ::close(fd);
        continue;
      }
      held_[*port] = fd;
      last_held_.push_back(*port);
      continue;
    }
    std::error_code ec;
    if (fs::remove(path, ec) && !ec) removed.push_back(n);
  }
  std::sort(last_held_.begin(), last_held_.end());
  return removed;
}

}  // namespace sbnav::runtime::launch
