#include "sbnav/drivers/pd6/pd6.hpp"

#include <array>
#include <cmath>

#include "sbnav/drivers/common/civil_time.hpp"
#include "sbnav/drivers/common/text.hpp"

namespace sbnav::drivers::pd6 {

using drivers::common::parse_double;
using drivers::common::parse_int;
using drivers::common::trim;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;
constexpr std::int64_t kInvalid = -32768;
constexpr std::size_t kMaxFields = 8;

enum class Fail { kNone, kFieldCount, kNumber, kStatus, kRange };

struct Parse {
  Fail fail = Fail::kNone;
  bool invalid_marker = false;

  bool ok() const { return fail == Fail::kNone; }
  void set(Fail f) {
    if (fail == Fail::kNone) fail = f;
  }

  double real(std::string_view s) {
    double v = 0.0;
    if (!parse_double(trim(s), v)) {
      set(Fail::kNumber);
      return kNaN;
    }
    return v;
  }
  // A real that may be -32768 (invalid): NaN then.
  double real_or_invalid(std::string_view s) {
    const double v = real(s);
    if (v == static_cast<double>(kInvalid)) {
      invalid_marker = true;
      return kNaN;
    }
    return v;
  }
  // Velocity in mm/s -> m/s; -32768 -> NaN.
  double velocity(std::string_view s, bool& invalid) {
    std::int64_t v = 0;
    if (!parse_int(trim(s), v)) {
      set(Fail::kNumber);
      return kNaN;
    }
    if (v == kInvalid) {
      invalid = true;
      invalid_marker = true;
      return kNaN;
    }
    if (v < kInvalid || v > 32767) set(Fail::kRange);
    return static_cast<double>(v) * 1e-3;
  }
  bool status(std::string_view s) {
    const std::string_view t = trim(s);
    if (t != "A" && t != "V") set(Fail::kStatus);
    return t == "A";
  }
  void range(double v, double lo, double hi) {
    if (!(v >= lo && v <= hi)) set(Fail::kRange);
  }
};

bool parse_time(std::string_view s, std::int64_t& out) {
  s = trim(s);
  if (s.size() != 14) return false;
  std::array<int, 7> v{};
  for (std::size_t i = 0; i < 7; ++i) {
    const char a = s[2 * i];
    const char b = s[2 * i + 1];
    if (a < '0' || a > '9' || b < '0' || b > '9') return false;
    v[i] = (a - '0') * 10 + (b - '0');
  }
  const int year = 2000 + v[0];
  if (!drivers::common::valid_date(year, v[1], v[2]) || v[3] > 23 || v[4] > 59 || v[5] > 59) {
    return false;
  }
  const std::int64_t days = drivers::common::days_from_civil({year, v[1], v[2]});
  const std::int64_t s_of_day = v[3] * 3600 + v[4] * 60 + v[5];
  out = (days * 86400 + s_of_day) * 1'000'000'000 + std::int64_t{v[6]} * 10'000'000;
  return true;
}

}  // namespace

const char* to_string(SentenceId id) {
  switch (id) {
    case SentenceId::kSA:
      return "SA";
    case SentenceId::kTS:
      return "TS";
    case SentenceId::kWI:
      return "WI";
    case SentenceId::kWS:
      return "WS";
    case SentenceId::kWE:
      return "WE";
    case SentenceId::kWD:
      return "WD";
    case SentenceId::kBI:
      return "BI";
    case SentenceId::kBS:
      return "BS";
    case SentenceId::kBE:
      return "BE";
    case SentenceId::kBD:
      return "BD";
  }
  return "?";
}

bool parse_sentence(std::string_view text, Sentence& out, Counters& counters) {
  if (text.size() < 3 || text[0] != ':') {
    ++counters.unknown_sentence;
    return false;
  }
  const std::string_view id = text.substr(1, 2);
  struct Kind {
    std::string_view name;
    SentenceId id;
    std::size_t fields;
  };
  constexpr std::array<Kind, 10> kKinds = {{{"SA", SentenceId::kSA, 3},
                                            {"TS", SentenceId::kTS, 6},
                                            {"WI", SentenceId::kWI, 5},
                                            {"WS", SentenceId::kWS, 4},
                                            {"WE", SentenceId::kWE, 4},
                                            {"WD", SentenceId::kWD, 5},
                                            {"BI", SentenceId::kBI, 5},
                                            {"BS", SentenceId::kBS, 4},
                                            {"BE", SentenceId::kBE, 4},
                                            {"BD", SentenceId::kBD, 5}}};
  const Kind* kind = nullptr;
  for (const auto& k : kKinds) {
    if (k.name == id) kind = &k;
  }
  if (kind == nullptr) {
    ++counters.unknown_sentence;
    return false;
  }
  std::array<std::string_view, kMaxFields> f{};
  const std::size_t n = text.size() > 3 && text[3] == ','
                            ? drivers::common::split(text.substr(4), ',', f.data(), f.size())
                            : 0;
  if (n != kind->fields) {
    ++counters.bad_field_count;
    return false;
  }
  Sentence s;
  s.id = kind->id;
  Parse p;
  switch (kind->id) {
    case SentenceId::kSA: {
      const double pitch = p.real(f[0]);
      const double roll = p.real(f[1]);
      double heading = p.real(f[2]);
      p.range(pitch, -90.0, 90.0);
      p.range(roll, -180.0, 180.0);
      p.range(heading, 0.0, 360.0);
      if (heading == 360.0) heading = 0.0;
      s.attitude = {pitch * kDegToRad, roll * kDegToRad, heading * kDegToRad};
      break;
    }
    case SentenceId::kTS: {
      TimingData& t = s.timing;
      if (!parse_time(f[0], t.time_ns)) p.set(Fail::kRange);
      t.salinity_ppt = p.real(f[1]);
      t.temperature_c = p.real(f[2]);
      t.depth_m = p.real(f[3]);
      t.sound_speed_mps = p.real(f[4]);
      p.range(t.salinity_ppt, 0.0, 50.0);
      p.range(t.temperature_c, -10.0, 60.0);
      p.range(t.depth_m, -100.0, 12000.0);
      p.range(t.sound_speed_mps, 1300.0, 1800.0);
      std::uint64_t bit = 0;
      const std::string_view b = trim(f[5]);
      if (b.size() > 3 || !drivers::common::parse_hex(b, bit)) {
        p.set(Fail::kNumber);
      } else {
        t.bit_errors = static_cast<int>(bit >> 8);
        t.bit_code = static_cast<int>(bit & 0xFF);
      }
      break;
    }
    case SentenceId::kWI:
    case SentenceId::kBI:
    case SentenceId::kWS:
    case SentenceId::kBS:
    case SentenceId::kWE:
    case SentenceId::kBE: {
      const bool instrument = kind->id == SentenceId::kWI || kind->id == SentenceId::kBI;
      VelocityData& v = s.velocity;
      bool invalid = false;
      v.v1_mps = p.velocity(f[0], invalid);
      v.v2_mps = p.velocity(f[1], invalid);
      v.v3_mps = p.velocity(f[2], invalid);
      if (instrument) {
        bool error_invalid = false;  // no error velocity (3-beam solution): the rest stands
        v.error_mps = p.velocity(f[3], error_invalid);
      }
      v.status_good = p.status(f[instrument ? 4 : 3]);
      v.valid = v.status_good && !invalid;
      if (!v.valid) {
        v.v1_mps = v.v2_mps = v.v3_mps = v.error_mps = kNaN;
      }
      break;
    }
    case SentenceId::kWD:
    case SentenceId::kBD: {
      DistanceData& d = s.distance;
      d.east_m = p.real_or_invalid(f[0]);
      d.north_m = p.real_or_invalid(f[1]);
      d.up_m = p.real_or_invalid(f[2]);
      d.range_m = p.real_or_invalid(f[3]);
      d.time_since_good_s = p.real_or_invalid(f[4]);
      if (!std::isnan(d.range_m)) p.range(d.range_m, 0.0, 10000.0);
      if (!std::isnan(d.time_since_good_s)) p.range(d.time_since_good_s, 0.0, 1e9);
      break;
    }
  }
  switch (p.fail) {
    case Fail::kNone:
      break;
    case Fail::kFieldCount:
      ++counters.bad_field_count;
      return false;
    case Fail::kNumber:
      ++counters.bad_number;
      return false;
    case Fail::kStatus:
      ++counters.bad_status;
      return false;
    case Fail::kRange:
      ++counters.out_of_range;
      return false;
  }
  if (p.invalid_marker) ++counters.invalid_values;
  const bool velocity = kind->id != SentenceId::kSA && kind->id != SentenceId::kTS &&
                        kind->id != SentenceId::kWD && kind->id != SentenceId::kBD;
  if (velocity && !s.velocity.status_good) ++counters.status_void;
  ++counters.sentences;
  out = s;
  return true;
}

Decoder::Decoder(DecoderConfig cfg)
    : framer_(drivers::common::FramerConfig{':', cfg.max_line_bytes, '\0'}) {}

bool Decoder::accept(const drivers::common::Fragment& f, Sentence& s) {
  if (f.kind == drivers::common::Fragment::Kind::kGarbage) {
    ++counters_.garbage;
    return false;
  }
  if (f.bad_bytes) {
    ++counters_.bad_bytes;
    return false;
  }
  if (f.too_long) {
    ++counters_.line_too_long;
    return false;
  }
  if (f.interrupted || f.unterminated) {
    // Without a checksum a sentence cut short cannot be told from a complete one.
    ++counters_.run_together;
    return false;
  }
  return parse_sentence(f.text, s, counters_);
}

void Decoder::flush() {
  framer_.flush([&](const drivers::common::Fragment& f) {
    Sentence s;
    accept(f, s);
  });
}

std::optional<Ensemble> EnsembleBuilder::add(const Sentence& s) {
  std::optional<Ensemble> out;
  if (s.id == SentenceId::kSA && any_) {
    out = cur_;
    cur_ = Ensemble{};
    any_ = false;
  }
  any_ = true;
  switch (s.id) {
    case SentenceId::kSA:
      cur_.attitude = s.attitude;
      break;
    case SentenceId::kTS:
      cur_.timing = s.timing;
      break;
    case SentenceId::kWI:
      cur_.water_instrument = s.velocity;
      break;
    case SentenceId::kWS:
      cur_.water_ship = s.velocity;
      break;
    case SentenceId::kWE:
      cur_.water_earth = s.velocity;
      break;
    case SentenceId::kWD:
      cur_.water_distance = s.distance;
      break;
    case SentenceId::kBI:
      cur_.bottom_instrument = s.velocity;
      break;
    case SentenceId::kBS:
      cur_.bottom_ship = s.velocity;
      break;
    case SentenceId::kBE:
      cur_.bottom_earth = s.velocity;
      break;
    case SentenceId::kBD:
      cur_.bottom_distance = s.distance;
      cur_.complete = true;
      out = cur_;
      cur_ = Ensemble{};
      any_ = false;
      break;
  }
  return out;
}

std::optional<Ensemble> EnsembleBuilder::flush() {
  if (!any_) return std::nullopt;
  std::optional<Ensemble> out = cur_;
  cur_ = Ensemble{};
  any_ = false;
  return out;
}

BodyVelocity body_velocity(const VelocityData& ship) {
  BodyVelocity b;
  b.valid = ship.valid;
  if (!ship.valid) return b;
  b.vx_mps = ship.v2_mps;
  b.vy_mps = ship.v1_mps;
  b.vz_mps = -ship.v3_mps;
  return b;
}

}  // namespace sbnav::drivers::pd6
