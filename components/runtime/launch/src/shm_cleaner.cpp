#include "sbnav/launch/shm_cleaner.hpp"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "procfs.hpp"

namespace sbnav::launch {

namespace fs = std::filesystem;

ShmCleaner::ShmCleaner(ShmHygiene cfg) : cfg_(std::move(cfg)) {}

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
  before_.clear();
  armed_ = false;
  if (!cfg_.enabled) return;
  std::error_code ec;
  const fs::path canon = fs::weakly_canonical(cfg_.dir, ec);
  dir_ = ec ? cfg_.dir : canon.string();
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  for (auto& n : list()) before_.insert(std::move(n));
  armed_ = true;
}

std::vector<std::string> ShmCleaner::clean() {
  std::vector<std::string> removed;
  if (!armed_) return removed;
  std::vector<std::string> fresh;
  for (auto& n : list()) {
    if (!before_.count(n)) fresh.push_back(std::move(n));
  }
  if (fresh.empty()) return removed;
  const std::set<std::string> used =
      cfg_.keep_in_use ? detail::files_in_use(dir_) : std::set<std::string>{};
  for (const auto& n : fresh) {
    const std::string path = dir_ + "/" + n;
    if (used.count(path)) continue;
    std::error_code ec;
    if (fs::remove(path, ec) && !ec) removed.push_back(n);
  }
  return removed;
}

}  // namespace sbnav::launch
