#include "sbnav/common/paths.hpp"

#include <unistd.h>

#include <array>
#include <cstdlib>
#include <system_error>

namespace sbnav::paths {
namespace fs = std::filesystem;
namespace {

std::optional<fs::path> self_executable() {
  std::array<char, 4096> buf{};
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) return std::nullopt;
  return fs::path(std::string(buf.data(), static_cast<std::size_t>(n)));
}

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool file_exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

}  // namespace

std::optional<fs::path> installed_data_dir() {
  const auto exe = self_executable();
  if (!exe) return std::nullopt;
  const fs::path d = exe->parent_path().parent_path() / "share" / "sbnav";
  if (!is_dir(d)) return std::nullopt;
  return d;
}

std::optional<fs::path> config_dir() {
  if (const char* env = std::getenv("SBNAV_CONFIG_DIR"); env && *env) return fs::path(env);
  const auto exe = self_executable();
  const auto data = installed_data_dir();
  if (!exe || !data) return std::nullopt;
  const fs::path prefix = exe->parent_path().parent_path();
  // FHS: a package under /usr keeps its configuration in /etc; another prefix in its own etc/.
  return prefix == "/usr" ? fs::path("/etc/sbnav") : prefix / "etc" / "sbnav";
}

fs::path data_file(const std::string& relative, const std::string& build_tree_path) {
  if (const auto d = installed_data_dir()) {
    const fs::path p = *d / relative;
    if (file_exists(p)) return p;
  }
  return build_tree_path;
}

std::string resolve_input(const std::string& path) {
  const fs::path p(path);
  if (path.empty() || p.is_absolute() || file_exists(p)) return path;
  for (const auto& base : {config_dir(), installed_data_dir()}) {
    if (base && file_exists(*base / p)) return (*base / p).string();
  }
  return path;
}

}  // namespace sbnav::paths
