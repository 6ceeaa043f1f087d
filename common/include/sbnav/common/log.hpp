#pragma once
/// @file
/// The logs of sbnav's components and tools, on spdlog: one logger per process, on stderr
/// (which `sbnav run` and `sbnav launch` send to `logs/<process>.log`, and systemd to the
/// journal), one format with the time (UTC), the level and the process name:
///
///     2026-12-20T07:11:03.123Z info estimator_ekf_auv1: rt/sbnav/ekf/auv1/nav: 2 readers matched
///
/// When stderr is a journald stream (systemd sets $JOURNAL_STREAM to its device:inode for a
/// service, and `sbnav launch` for a process with `output: journal`), a line is the message
/// behind its syslog level prefix instead (`<4>DVL /dev/ttyUSB0 not connected: ...`): journald
/// stamps the time itself, names the process, and files warnings at priority 4.
///
/// The level comes from $SBNAV_LOG (debug, info, warning or error). Pure cores never log:
/// they report through return values and counters, and the components log what they did.

#include <spdlog/spdlog.h>

#include <string>

namespace sbnav::log {

/// The level named by $SBNAV_LOG, or `fallback` when it is unset or empty. Throws
/// std::invalid_argument naming the value when it is not debug, info, warning or error.
spdlog::level::level_enum level_from_env(spdlog::level::level_enum fallback);

/// Makes the process's logger (spdlog's default logger) write to stderr as `process_name`,
/// at level_from_env(fallback). Call once, early in main(); later calls rename the process.
void init(const std::string& process_name,
          spdlog::level::level_enum fallback = spdlog::level::info);

/// Whether stderr is the journald stream $JOURNAL_STREAM names.
bool stderr_is_journal();

/// The process name the logger shows.
std::string process_name();

}  // namespace sbnav::log
