#include "sbnav/sim/emulators/nmea/epoch.hpp"

#include <stdexcept>

#include "sbnav/drivers/common/civil_time.hpp"
#include "sbnav/drivers/common/text.hpp"

namespace sbnav::sim::emulators::nmea {

std::int64_t parse_utc(std::string_view s) {
  auto bad = [&]() -> std::int64_t {
    throw std::invalid_argument("'" + std::string(s) +
                                "' is not a UTC time YYYY-MM-DDTHH:MM:SS[.fraction]Z");
  };
  if (s.size() < 20 || s.back() != 'Z' || s[4] != '-' || s[7] != '-' || s[10] != 'T' ||
      s[13] != ':' || s[16] != ':')
    return bad();
  auto field = [&](std::size_t at, std::size_t n) {
    std::int64_t v = 0;
    const std::string_view f = s.substr(at, n);
    for (const char c : f)
      if (c < '0' || c > '9') bad();
    if (!drivers::common::parse_int(f, v)) bad();
    return v;
  };
  const auto year = field(0, 4), month = field(5, 2), day = field(8, 2);
  const auto hour = field(11, 2), minute = field(14, 2), second = field(17, 2);
  if (!drivers::common::valid_date(static_cast<int>(year), static_cast<int>(month),
                           static_cast<int>(day)) ||
      hour > 23 || minute > 59 || second > 59)
    return bad();
  std::int64_t frac_ns = 0;
  const std::string_view rest = s.substr(19, s.size() - 20);
  if (!rest.empty()) {
    if (rest[0] != '.' || rest.size() < 2 || rest.size() > 10) return bad();
    std::int64_t scale = 100'000'000;
    for (const char c : rest.substr(1)) {
      if (c < '0' || c > '9') return bad();
      frac_ns += (c - '0') * scale;
      scale /= 10;
    }
  }
  const std::int64_t days = drivers::common::days_from_civil(
      {static_cast<int>(year), static_cast<int>(month), static_cast<int>(day)});
  return ((days * 24 + hour) * 60 + minute) * 60'000'000'000 + second * 1'000'000'000 + frac_ns;
}

}  // namespace sbnav::sim::emulators::nmea
