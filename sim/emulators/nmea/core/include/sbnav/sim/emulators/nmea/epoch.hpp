#pragma once
/// @file
/// The emulator's `epoch_utc` parameter.

#include <cstdint>
#include <string_view>

namespace sbnav::sim::emulators::nmea {

/// "YYYY-MM-DDTHH:MM:SS[.fraction]Z" (UTC, up to 9 fraction digits) to ns since the Unix
/// epoch; std::invalid_argument otherwise.
std::int64_t parse_utc(std::string_view s);

}  // namespace sbnav::sim::emulators::nmea
