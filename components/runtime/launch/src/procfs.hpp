#pragma once
// Reading /proc (internal). Processes come and go while they are read: every function here
// treats a vanished or unreadable entry as absent and never throws for it.

#include <sys/types.h>

#include <set>
#include <string>

namespace sbnav::runtime::launch::detail {

/// The whole content of a (small, /proc) file; "" if it cannot be read.
std::string read_file_quietly(const std::string& path);

/// True when a process other than `leader`, and not a zombie, is in process group `pgid`.
bool group_has_others(pid_t pgid, pid_t leader);

/// Paths under `dir` (canonical, no trailing '/') that a readable process has open
/// (/proc/<pid>/fd) or mapped (/proc/<pid>/maps).
std::set<std::string> files_in_use(const std::string& dir);

}  // namespace sbnav::runtime::launch::detail
