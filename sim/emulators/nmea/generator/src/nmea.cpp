#include "sbnav/sim/emulators/nmea/generator/nmea.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "sbnav/drivers/common/civil_time.hpp"
#include "sbnav/drivers/common/text.hpp"

namespace sbnav::sim::emulators::nmea::generator {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kKnotsPerMps = 3600.0 / 1852.0;

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("nmea: " + what); }

std::int64_t pow10(int n) {
  std::int64_t v = 1;
  for (int i = 0; i < n; ++i) v *= 10;
  return v;
}

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

void check(const GeneratorConfig& cfg) {
  if (cfg.talker.size() != 2 || !drivers::common::printable(cfg.talker)) bad("talker must be 2 characters");
  if (cfg.minute_decimals < 4 || cfg.minute_decimals > 8) bad("minute_decimals outside 4..8");
  if (cfg.time_decimals < 0 || cfg.time_decimals > 3) bad("time_decimals outside 0..3");
}

// Locale-free fixed-point text; NaN gives an empty field.
void fixed(std::string& s, double v, int decimals) {
  if (std::isnan(v)) return;
  if (std::isinf(v)) bad("infinite value");
  std::array<char, 48> buf{};
  const auto r =
      std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) bad("value too large");
  s.append(buf.data(), r.ptr);
}

// Non-negative integer, zero-padded to `width`.
void digits(std::string& s, std::int64_t v, int width) {
  std::array<char, 24> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  for (auto len = r.ptr - buf.data(); len < width; ++len) s += '0';
  s.append(buf.data(), r.ptr);
}

struct Utc {
  drivers::common::CivilDate date;
  std::int64_t units_of_day = 0;  // in 10^-decimals s
};

Utc utc(std::int64_t time_ns, int decimals) {
  const std::int64_t per_unit = pow10(9 - decimals);
  const std::int64_t units = floor_div(time_ns, per_unit);
  const std::int64_t per_day = 86400 * pow10(decimals);
  Utc u;
  u.date = drivers::common::civil_from_days(floor_div(units, per_day));
  u.units_of_day = units - floor_div(units, per_day) * per_day;
  return u;
}

// hhmmss[.ss]
void time_field(std::string& s, const Utc& u, int decimals) {
  const std::int64_t scale = pow10(decimals);
  const std::int64_t secs = u.units_of_day / scale;
  digits(s, secs / 3600, 2);
  digits(s, (secs / 60) % 60, 2);
  digits(s, secs % 60, 2);
  if (decimals > 0) {
    s += '.';
    digits(s, u.units_of_day % scale, decimals);
  }
}

// ddmm.mmmmm,N / dddmm.mmmmm,E ; both empty when unknown.
void angle_field(std::string& s, double deg, bool latitude, int decimals) {
  if (std::isnan(deg)) {
    s += ',';
    return;
  }
  const double limit = latitude ? 90.0 : 180.0;
  if (!(std::fabs(deg) <= limit))
    bad(latitude ? "latitude out of range" : "longitude out of range");
  const std::int64_t scale = pow10(decimals);
  const std::int64_t total = std::llround(std::fabs(deg) * 60.0 * static_cast<double>(scale));
  const std::int64_t whole = total / (60 * scale);
  const std::int64_t rest = total % (60 * scale);
  digits(s, whole, latitude ? 2 : 3);
  digits(s, rest / scale, 2);
  s += '.';
  digits(s, rest % scale, decimals);
  s += ',';
  s += latitude ? (deg < 0.0 ? 'S' : 'N') : (deg < 0.0 ? 'W' : 'E');
}

void position(std::string& s, const Fix& fix, const GeneratorConfig& cfg) {
  if (fix.quality > 0 && (std::isnan(fix.lat_deg) || std::isnan(fix.lon_deg))) {
    bad("unknown position with fix quality > 0");
  }
  angle_field(s, fix.lat_deg, true, cfg.minute_decimals);
  s += ',';
  angle_field(s, fix.lon_deg, false, cfg.minute_decimals);
}

// NaN (an empty field) or within [lo, hi].
void in_range(double v, double lo, double hi, const char* name) {
  if (!std::isnan(v) && !(v >= lo && v <= hi)) bad(std::string(name) + " out of range");
}

void check_fix(const Fix& fix) {
  if (fix.quality < 0 || fix.quality > 8) bad("fix quality outside 0..8");
  if (fix.satellites < 0 || fix.satellites > 99) bad("satellites outside 0..99");
  in_range(fix.alt_m, -1e5, 1e5, "altitude");
  in_range(fix.geoid_separation_m, -1e3, 1e3, "geoid separation");
  in_range(fix.hdop, 0.0, 99.99, "hdop");
  in_range(fix.vdop, 0.0, 99.99, "vdop");
  in_range(fix.pdop, 0.0, 99.99, "pdop");
  in_range(fix.course_rad, -1e3, 1e3, "course");
  in_range(fix.sigma_lat_m, 0.0, 1e5, "sigma_lat");
  in_range(fix.sigma_lon_m, 0.0, 1e5, "sigma_lon");
  in_range(fix.sigma_alt_m, 0.0, 1e5, "sigma_alt");
  in_range(fix.range_rms_m, 0.0, 1e5, "range_rms");
  if (!(fix.speed_mps >= 0.0 && fix.speed_mps <= 1e3)) bad("speed outside 0..1000 m/s");
}

std::string begin(const GeneratorConfig& cfg, const char* type) {
  std::string s = cfg.talker;
  s += type;
  s += ',';
  return s;
}

}  // namespace

std::uint8_t checksum(std::string_view body) {
  std::uint8_t c = 0;
  for (const char ch : body) c = static_cast<std::uint8_t>(c ^ static_cast<std::uint8_t>(ch));
  return c;
}

std::string sentence(std::string_view body) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  const std::uint8_t c = checksum(body);
  std::string s = "$";
  s.append(body.data(), body.size());
  s += '*';
  s += kHex[c >> 4];
  s += kHex[c & 0x0F];
  s += "\r\n";
  return s;
}

std::string gga(const Fix& fix, const GeneratorConfig& cfg) {
  check(cfg);
  check_fix(fix);
  std::string s = begin(cfg, "GGA");
  time_field(s, utc(fix.time_ns, cfg.time_decimals), cfg.time_decimals);
  s += ',';
  position(s, fix, cfg);
  s += ',';
  digits(s, fix.quality, 1);
  s += ',';
  digits(s, fix.satellites, 2);
  s += ',';
  fixed(s, fix.hdop, 2);
  s += ',';
  fixed(s, fix.alt_m, 3);
  s += ",M,";
  fixed(s, fix.geoid_separation_m, 3);
  s += ",M,,";
  return sentence(s);
}

std::string rmc(const Fix& fix, const GeneratorConfig& cfg) {
  check(cfg);
  check_fix(fix);
  const Utc u = utc(fix.time_ns, cfg.time_decimals);
  std::string s = begin(cfg, "RMC");
  time_field(s, u, cfg.time_decimals);
  s += fix.quality > 0 ? ",A," : ",V,";
  position(s, fix, cfg);
  s += ',';
  fixed(s, fix.speed_mps * kKnotsPerMps, 3);
  s += ',';
  if (!std::isnan(fix.course_rad)) {
    double deg = std::fmod(fix.course_rad * 180.0 / kPi, 360.0);
    if (deg < 0.0) deg += 360.0;
    if (deg >= 359.995) deg = 0.0;  // would print 360.00
    fixed(s, deg, 2);
  }
  s += ',';
  digits(s, u.date.day, 2);
  digits(s, u.date.month, 2);
  digits(s, u.date.year % 100, 2);
  s += ",,,";
  char mode = 'A';
  switch (fix.quality) {
    case 0:
      mode = 'N';
      break;
    case 2:
      mode = 'D';
      break;
    case 4:
      mode = 'R';
      break;
    case 5:
      mode = 'F';
      break;
    case 6:
      mode = 'E';
      break;
    default:
      break;
  }
  s += mode;
  return sentence(s);
}

std::string gst(const Fix& fix, const GeneratorConfig& cfg) {
  check(cfg);
  check_fix(fix);
  std::string s = begin(cfg, "GST");
  time_field(s, utc(fix.time_ns, cfg.time_decimals), cfg.time_decimals);
  s += ',';
  fixed(s, fix.range_rms_m, 3);
  s += ',';
  // Error ellipse from the two sigmas, taken as uncorrelated.
  const bool both = !std::isnan(fix.sigma_lat_m) && !std::isnan(fix.sigma_lon_m);
  if (both) {
    const bool north = fix.sigma_lat_m >= fix.sigma_lon_m;
    fixed(s, north ? fix.sigma_lat_m : fix.sigma_lon_m, 3);
    s += ',';
    fixed(s, north ? fix.sigma_lon_m : fix.sigma_lat_m, 3);
    s += ',';
    fixed(s, north ? 0.0 : 90.0, 1);
  } else {
    s += ",,";
  }
  s += ',';
  fixed(s, fix.sigma_lat_m, 3);
  s += ',';
  fixed(s, fix.sigma_lon_m, 3);
  s += ',';
  fixed(s, fix.sigma_alt_m, 3);
  return sentence(s);
}

std::string gsa(const Fix& fix, const GeneratorConfig& cfg) {
  check(cfg);
  check_fix(fix);
  std::string s = begin(cfg, "GSA");
  const int mode = fix.quality == 0 ? 1 : (std::isnan(fix.alt_m) ? 2 : 3);
  s += "A,";
  digits(s, mode, 1);
  bool ended = false;
  for (const int prn : fix.prns) {
    s += ',';
    if (prn == 0) ended = true;
    if (ended) continue;
    if (prn < 1 || prn > 999) bad("satellite number outside 1..999");
    digits(s, prn, 2);
  }
  s += ',';
  fixed(s, fix.pdop, 2);
  s += ',';
  fixed(s, fix.hdop, 2);
  s += ',';
  fixed(s, fix.vdop, 2);
  return sentence(s);
}

Splitter::Splitter(SplitterConfig cfg)
    : framer_(drivers::common::FramerConfig{'$', cfg.max_length, cfg.skip_comments ? '#' : '\0'}) {}

bool Splitter::check(const drivers::common::Fragment& f, Sentence& s) {
  if (f.kind == drivers::common::Fragment::Kind::kGarbage) {
    ++counters_.garbage;
    return false;
  }
  if (f.bad_bytes) {
    ++counters_.bad_bytes;
    return false;
  }
  if (f.too_long) {
    ++counters_.too_long;
    return false;
  }
  const std::string_view text = f.text;  // "$...*hh"
  const std::size_t star = text.find('*');
  if (star == std::string_view::npos) {
    ++counters_.no_checksum;
    return false;
  }
  const std::string_view tail = text.substr(star + 1);
  std::uint64_t sum = 0;
  if (tail.size() != 2 || !drivers::common::parse_hex(tail, sum)) {
    ++counters_.bad_checksum_field;
    return false;
  }
  const std::string_view body = text.substr(1, star - 1);
  if (checksum(body) != sum) {
    ++counters_.checksum_mismatch;
    return false;
  }
  const std::size_t comma = body.find(',');
  const std::string_view address = body.substr(0, comma);
  bool alnum = address.size() >= 3;
  for (const char c : address) {
    alnum = alnum && ((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'));
  }
  if (!alnum) {
    ++counters_.bad_address;
    return false;
  }
  s.body = body;
  const bool proprietary = address[0] == 'P';
  s.talker = address.substr(0, proprietary ? 1 : 2);
  s.type = address.substr(proprietary ? 1 : 2);
  s.fields = comma == std::string_view::npos ? std::string_view() : body.substr(comma + 1);
  ++counters_.good;
  return true;
}

}  // namespace sbnav::sim::emulators::nmea::generator
