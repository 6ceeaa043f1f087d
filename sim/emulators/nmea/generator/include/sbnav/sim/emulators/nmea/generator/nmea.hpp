#pragma once
/// @file
/// NMEA 0183: a sentence generator (GGA, RMC, GST, GSA) for the GNSS emulator that gpsd reads,
/// and a splitter that frames a byte stream into sentences and checks their checksums.
///
/// The generator writes NMEA 2.3 style sentences (RMC and GGA as every receiver since 2001
/// does, RMC with the mode indicator) with `$`, the XOR checksum and CR LF. Time is truncated,
/// not rounded, to the sentence's decimals, so a time just before midnight never shows the
/// next day's date; latitude and longitude are rounded in integer units of the last minute
/// decimal, so 59.99999 minutes carry into the degrees instead of printing "60.00000".

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "sbnav/drivers/common/sentence_framer.hpp"

namespace sbnav::sim::emulators::nmea::generator {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// XOR of every byte (the part between '$' and '*').
std::uint8_t checksum(std::string_view body);

/// `$<body>*hh\r\n`.
std::string sentence(std::string_view body);

/// What a GNSS receiver knows at one epoch.
struct Fix {
  std::int64_t time_ns = 0;  ///< UTC, ns since the Unix epoch
  int quality = 1;           ///< GGA fix quality: 0 none, 1 GPS, 2 DGPS, 4 RTK fixed, 5 RTK float
  double lat_deg = kNaN;     ///< may be NaN only with quality 0
  double lon_deg = kNaN;
  double alt_m = kNaN;  ///< above mean sea level (NaN: empty field)
  double geoid_separation_m = kNaN;
  int satellites = 0;
  double hdop = kNaN;
  double vdop = kNaN;
  double pdop = kNaN;
  double speed_mps = 0.0;    ///< over ground
  double course_rad = kNaN;  ///< over ground, from north towards east (NaN: empty)
  // GST, 1-sigma (NaN: empty field):
  double sigma_lat_m = kNaN;
  double sigma_lon_m = kNaN;
  double sigma_alt_m = kNaN;
  double range_rms_m = kNaN;
  // GSA: satellites used (0 ends the list), at most 12.
  int prns[12] = {};
};

struct GeneratorConfig {
  std::string talker = "GP";  ///< "GP", "GN", ...
  int minute_decimals = 5;    ///< of latitude and longitude minutes (4..8)
  int time_decimals = 2;      ///< of the seconds (0..3)
};

/// Each returns one complete sentence, `$` to CR LF. std::invalid_argument if the fix cannot
/// be written (NaN position with quality > 0, latitude outside +-90, bad config).
std::string gga(const Fix& fix, const GeneratorConfig& cfg = {});
std::string rmc(const Fix& fix, const GeneratorConfig& cfg = {});
std::string gst(const Fix& fix, const GeneratorConfig& cfg = {});
std::string gsa(const Fix& fix, const GeneratorConfig& cfg = {});

/// A checked sentence.
struct Sentence {
  std::string_view body;    ///< between '$' and '*'
  std::string_view talker;  ///< "GP", "GN", ...; "P" for proprietary ($PLCS: talker P)
  std::string_view type;    ///< "GGA", "RMC", ...; for proprietary the rest of the address
  std::string_view fields;  ///< after the address and its comma (split with drivers::common::split)
};

struct SplitterCounters {
  std::uint64_t bytes = 0;
  std::uint64_t good = 0;
  std::uint64_t checksum_mismatch = 0;
  std::uint64_t no_checksum = 0;         ///< no '*': truncated or run into the next sentence
  std::uint64_t bad_checksum_field = 0;  ///< '*' not followed by exactly two hex digits
  std::uint64_t bad_bytes = 0;           ///< NUL or non-ASCII
  std::uint64_t too_long = 0;
  std::uint64_t garbage = 0;        ///< text outside a sentence
  std::uint64_t bad_address = 0;    ///< checksum good but no talker/type field
  std::uint64_t comment_lines = 0;  ///< '#' lines (gpsd test-log headers), not errors

  std::uint64_t bad() const {
    return checksum_mismatch + no_checksum + bad_checksum_field + bad_bytes + too_long + garbage +
           bad_address;
  }

  template <typename F>
  void for_each(F&& f) const {
    f("bytes", bytes);
    f("good", good);
    f("checksum_mismatch", checksum_mismatch);
    f("no_checksum", no_checksum);
    f("bad_checksum_field", bad_checksum_field);
    f("bad_bytes", bad_bytes);
    f("too_long", too_long);
    f("garbage", garbage);
    f("bad_address", bad_address);
    f("comment_lines", comment_lines);
  }
};

struct SplitterConfig {
  std::size_t max_length = 128;  ///< NMEA says 82; receivers with 7-decimal minutes exceed it
  bool skip_comments = true;     ///< skip lines beginning with '#'
};

/// Sentences begin at '$' and end at CR/LF or at the next '$' (run together: the checksum
/// decides whether the interrupted one is complete).
class Splitter {
 public:
  explicit Splitter(SplitterConfig cfg = {});

  template <typename F>
  void feed(std::string_view bytes, F&& on_sentence) {
    counters_.bytes += bytes.size();
    framer_.feed(bytes, [&](const drivers::common::Fragment& f) {
      Sentence s;
      if (check(f, s)) on_sentence(static_cast<const Sentence&>(s));
    });
    counters_.comment_lines = framer_.counters().comment_lines;
  }

  /// End of input: the last sentence may lack its line end (still checked).
  template <typename F>
  void flush(F&& on_sentence) {
    framer_.flush([&](const drivers::common::Fragment& f) {
      Sentence s;
      if (check(f, s)) on_sentence(static_cast<const Sentence&>(s));
    });
  }

  const SplitterCounters& counters() const { return counters_; }

 private:
  bool check(const drivers::common::Fragment& f, Sentence& s);

  drivers::common::SentenceFramer framer_;
  SplitterCounters counters_;
};

}  // namespace sbnav::sim::emulators::nmea::generator
