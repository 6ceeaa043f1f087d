// sbnav bag prune: keep a bag folder under a size cap, oldest files removed first.
//
// A vehicle records for months into /var/lib/sbnav/bags/<date>/; this is the cap the systemd
// units apply (ExecStartPre of sbnav@.service and the hourly sbnav-bag-prune.timer). Neither
// tmpfiles.d (age only) nor logrotate (rotates, does not cap a tree) says "at most 20 GiB,
// oldest first", so this is ours.

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "options.hpp"

namespace sbnav::cli {
namespace {
namespace fs = std::filesystem;

/// "20G", "512M", "1.5T", "1000000": bytes (K, M, G, T are powers of 1024); nullopt if bad.
std::optional<std::uint64_t> parse_size(const std::string& s) {
  if (s.empty()) return std::nullopt;
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  std::string unit = s.substr(used);
  if (!unit.empty() && (unit.back() == 'B' || unit.back() == 'b')) unit.pop_back();
  if (unit.size() == 2 && (unit[1] == 'i' || unit[1] == 'I')) unit.pop_back();  // GiB
  double scale = 1.0;
  if (unit.empty()) {
  } else if (unit == "K" || unit == "k") {
    scale = 1024.0;
  } else if (unit == "M") {
    scale = 1024.0 * 1024.0;
  } else if (unit == "G") {
    scale = 1024.0 * 1024.0 * 1024.0;
  } else if (unit == "T") {
    scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
  } else {
    return std::nullopt;
  }
  if (!std::isfinite(v) || v < 0.0 || v * scale > 1.8e19) return std::nullopt;
  return static_cast<std::uint64_t>(v * scale);
}

std::string human(std::uint64_t b) {
  char buf[32];
  if (b >= (1ull << 30))
    std::snprintf(buf, sizeof buf, "%.2f GiB", static_cast<double>(b) / (1ull << 30));
  else if (b >= (1ull << 20))
    std::snprintf(buf, sizeof buf, "%.2f MiB", static_cast<double>(b) / (1ull << 20));
  else
    std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(b));
  return buf;
}

struct Entry {
  fs::path path;
  std::uint64_t bytes = 0;
  std::int64_t mtime_ns = 0;
};

}  // namespace

int bag_prune(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("dir", po::value<std::string>()->required(), "folder of bags (searched recursively)")(
      "max-size", po::value<std::string>()->required(), "cap on the folder's total size: 20G, 512M, ...")(
      "min-age-s", po::value<double>()->default_value(600.0),
      "never remove a file modified less than this long ago (a bag being written)")(
      "dry-run,n", po::bool_switch(), "print what would be removed, remove nothing");
  po::positional_options_description pos;
  pos.add("dir", 1);
  auto p = parse_options(argc, argv, "sbnav bag prune DIR --max-size SIZE [--min-age-s S] [--dry-run]", desc,
                         pos,
                         "Removes the oldest files under DIR (by modification time, then name) until\n"
                         "the folder holds at most SIZE bytes, then the folders left empty. Files\n"
                         "modified within --min-age-s are kept, however old the rest. Exit status: 0\n"
                         "under the cap, 1 still over it (only recent files left, or a file could not\n"
                         "be removed), 2 bad usage or DIR not a folder.");
  if (p.exit_status) return *p.exit_status;
  const fs::path dir = p.vm["dir"].as<std::string>();
  const auto cap = parse_size(p.vm["max-size"].as<std::string>());
  const double min_age_s = p.vm["min-age-s"].as<double>();
  const bool dry = p.vm["dry-run"].as<bool>();
  if (!cap) {
    std::cerr << "sbnav bag prune: --max-size '" << p.vm["max-size"].as<std::string>()
              << "' is not a size (bytes, or a number with K, M, G or T: 20G)\n";
    return 2;
  }
  if (!std::isfinite(min_age_s) || min_age_s < 0.0) {
    std::cerr << "sbnav bag prune: --min-age-s must be >= 0\n";
    return 2;
  }
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    std::cerr << "sbnav bag prune: " << dir.string() << " is not a folder\n";
    return 2;
  }
  std::vector<Entry> files;
  std::uint64_t total = 0;
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    struct stat st {};
    if (::lstat(it->path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    Entry e;
    e.path = it->path();
    e.bytes = static_cast<std::uint64_t>(st.st_size);
    e.mtime_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
    total += e.bytes;
    files.push_back(std::move(e));
  }
  if (ec) {
    std::cerr << "sbnav bag prune: cannot read " << dir.string() << ": " << ec.message() << "\n";
    return 1;
  }
  std::sort(files.begin(), files.end(), [](const Entry& a, const Entry& b) {
    return a.mtime_ns != b.mtime_ns ? a.mtime_ns < b.mtime_ns : a.path < b.path;
  });
  const std::int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                  std::chrono::system_clock::now().time_since_epoch()).count();
  const auto young_ns = static_cast<std::int64_t>(min_age_s * 1e9);
  const std::uint64_t before = total;
  int removed = 0, failed = 0;
  for (const Entry& e : files) {
    if (total <= *cap) break;
    if (now_ns - e.mtime_ns < young_ns) continue;
    if (!dry && !fs::remove(e.path, ec)) {
      std::cerr << "sbnav bag prune: cannot remove " << e.path.string() << ": " << ec.message() << "\n";
      ++failed;
      continue;
    }
    std::printf("%s %s (%s)\n", dry ? "would remove" : "removed", e.path.string().c_str(), human(e.bytes).c_str());
    total -= e.bytes;
    ++removed;
  }
  if (!dry) {
    // Folders left empty, deepest first; never DIR itself.
    std::vector<fs::path> dirs;
    for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (it->is_directory(ec) && !it->is_symlink(ec)) dirs.push_back(it->path());
    }
    std::sort(dirs.rbegin(), dirs.rend());
    for (const auto& d : dirs) {
      if (fs::is_empty(d, ec)) fs::remove(d, ec);
    }
  }
  std::printf("%s: %s before, %s after (cap %s), %d file%s %s\n", dir.string().c_str(), human(before).c_str(),
              human(total).c_str(), human(*cap).c_str(), removed, removed == 1 ? "" : "s",
              dry ? "would be removed" : "removed");
  if (total > *cap) {
    std::cerr << "sbnav bag prune: " << dir.string() << " is still over its cap: "
              << (failed > 0 ? "files could not be removed" : "what is left was modified within --min-age-s")
              << "\n";
    return 1;
  }
  return failed > 0 ? 1 : 0;
}

}  // namespace sbnav::cli
