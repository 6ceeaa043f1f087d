#include "sbnav/common/log.hpp"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_sinks.h>

#include <cstdlib>
#include <stdexcept>

namespace sbnav::log {

spdlog::level::level_enum level_from_env(spdlog::level::level_enum fallback) {
  const char* env = std::getenv("SBNAV_LOG");
  if (!env || !*env) return fallback;
  const std::string v = env;
  if (v == "debug") return spdlog::level::debug;
  if (v == "info") return spdlog::level::info;
  if (v == "warning") return spdlog::level::warn;
  if (v == "error") return spdlog::level::err;
  throw std::invalid_argument("SBNAV_LOG must be debug, info, warning or error, not '" + v + "'");
}

void init(const std::string& process_name, spdlog::level::level_enum fallback) {
  auto logger = std::make_shared<spdlog::logger>(
      process_name, std::make_shared<spdlog::sinks::stderr_sink_mt>());
  // UTC, so that the logs of the ASV, the AUV and the simulator line up.
  logger->set_formatter(std::make_unique<spdlog::pattern_formatter>(
      "%Y-%m-%dT%H:%M:%S.%eZ %l %n: %v", spdlog::pattern_time_type::utc));
  logger->set_level(level_from_env(fallback));
  // Warnings and errors reach the file at once (a process killed with -9 keeps them).
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(std::move(logger));
}

std::string process_name() { return spdlog::default_logger_raw()->name(); }

}  // namespace sbnav::log
