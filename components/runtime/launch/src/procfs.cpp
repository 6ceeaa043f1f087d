#include "procfs.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <functional>
#include <sstream>

namespace sbnav::runtime::launch::detail {
namespace {

/// Calls `f` with the names of the entries of `dir` (without "." and "..").
void for_each_entry(const std::string& dir, const std::function<void(const char*)>& f) {
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return;
  while (const dirent* e = ::readdir(d)) {
    if (e->d_name[0] == '.') continue;
    f(e->d_name);
  }
  ::closedir(d);
}

bool is_pid(const char* name) {
  if (*name == '\0') return false;
  for (const char* c = name; *c != '\0'; ++c) {
    if (*c < '0' || *c > '9') return false;
  }
  return true;
}

}  // namespace

std::string read_file_quietly(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return {};
  std::string out;
  char buf[8192];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) {
      out.append(buf, static_cast<std::size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;
    }
  }
  ::close(fd);
  return out;
}

bool group_has_others(pid_t pgid, pid_t leader) {
  bool found = false;
  for_each_entry("/proc", [&](const char* name) {
    if (found || !is_pid(name) || std::atol(name) == static_cast<long>(leader)) return;
    const std::string stat = read_file_quietly(std::string("/proc/") + name + "/stat");
    const std::size_t close = stat.rfind(')');
    if (close == std::string::npos) return;
    std::istringstream fields(stat.substr(close + 1));
    char state = 0;
    long ppid = 0, pgrp = 0;
    if (!(fields >> state >> ppid >> pgrp)) return;
    found = pgrp == static_cast<long>(pgid) && state != 'Z' && state != 'X';
  });
  return found;
}

std::set<std::string> files_in_use(const std::string& dir) {
  std::set<std::string> used;
  const std::string prefix = dir + "/";
  for_each_entry("/proc", [&](const char* pid) {
    if (!is_pid(pid)) return;
    const std::string base = std::string("/proc/") + pid;
    for_each_entry(base + "/fd", [&](const char* fd) {
      char target[4096];
      const ssize_t n = ::readlink((base + "/fd/" + fd).c_str(), target, sizeof target - 1);
      if (n <= 0) return;
      const std::string t(target, static_cast<std::size_t>(n));
      if (t.rfind(prefix, 0) == 0) used.insert(t);
    });
    std::istringstream maps(read_file_quietly(base + "/maps"));
    std::string line;
    while (std::getline(maps, line)) {
      const std::size_t at = line.find(prefix);
      if (at == std::string::npos) continue;
      std::string path = line.substr(at);
      const std::string deleted = " (deleted)";
      if (path.size() > deleted.size() &&
          path.compare(path.size() - deleted.size(), deleted.size(), deleted) == 0) {
        path.resize(path.size() - deleted.size());
      }
      used.insert(path);
    }
  });
  return used;
}

}  // namespace sbnav::runtime::launch::detail
