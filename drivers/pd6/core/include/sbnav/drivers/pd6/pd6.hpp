#pragma once
/// @file
/// Parser of the Teledyne RDI PD6 ASCII output (Doppler velocity logs: Workhorse, Pathfinder,
/// Tasman...), written from Teledyne's published format description. One ensemble is
///
///   :SA,±PP.PP,±RR.RR,HHH.HH                              pitch, roll, heading (deg)
///   :TS,YYMMDDHHmmsshh,SS.S,±TT.T,DDDD.D,CCCC.C,BBB      time, salinity (ppt), temperature
///                                                         (C), depth (m), sound speed
///                                                         (m/s), built-in-test code
///   :WI / :BI,±X,±Y,±Z,±E,S      water / bottom track, instrument frame, mm/s, status A/V
///   :WS / :BS,±T,±L,±N,S         ship frame: transverse (+ starboard), longitudinal
///                                (+ forward), normal (+ away from the bottom), mm/s
///   :WE / :BE,±E,±N,±U,S         earth frame: east, north, up, mm/s
///   :WD / :BD,±E,±N,±U,R,T       distance made good east, north, up (m), range to the
///                                bottom or water layer (m), time since the last good
///                                velocity (s)
///
/// fields padded with spaces, each line ending with CR LF. -32768 marks an invalid value and
/// never becomes a number: a velocity with any -32768 component (the error velocity
/// excepted: NaN then) or status V is not valid and its components are NaN. PD6 has no
/// checksum: a line run into the next one, cut short, too long or holding NUL bytes is
/// rejected whole. Outputs are SI: m/s, radians, metres, ns.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>

#include "sbnav/drivers/common/sentence_framer.hpp"

namespace sbnav::drivers::pd6 {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

enum class SentenceId : std::uint8_t { kSA, kTS, kWI, kWS, kWE, kWD, kBI, kBS, kBE, kBD };

const char* to_string(SentenceId id);

struct AttitudeData {
  double pitch_rad = kNaN;
  double roll_rad = kNaN;
  double heading_rad = kNaN;  ///< 0 = north, positive towards east, [0, 2 pi)
};

struct TimingData {
  std::int64_t time_ns = 0;  ///< the DVL clock, as UTC ns since the Unix epoch (years 2000-2099)
  double salinity_ppt = kNaN;
  double temperature_c = kNaN;
  double depth_m = kNaN;  ///< transducer depth
  double sound_speed_mps = kNaN;
  int bit_errors = 0;  ///< number of built-in-test errors
  int bit_code = 0;    ///< the built-in-test error code
};

/// Velocity of the DVL relative to the bottom (B*) or the water layer (W*).
struct VelocityData {
  double v1_mps = kNaN;      ///< I: x; S: transverse (+ starboard); E: east
  double v2_mps = kNaN;      ///< I: y; S: longitudinal (+ forward); E: north
  double v3_mps = kNaN;      ///< I: z; S: normal (+ away from the bottom); E: up
  double error_mps = kNaN;   ///< I only
  bool status_good = false;  ///< status A
  bool valid = false;        ///< status A and no -32768 in v1..v3
};

struct DistanceData {
  double east_m = kNaN;
  double north_m = kNaN;
  double up_m = kNaN;
  double range_m = kNaN;  ///< BD: range to the bottom (altitude); WD: to the water layer
  double time_since_good_s = kNaN;
};

struct Sentence {
  SentenceId id = SentenceId::kSA;
  AttitudeData attitude;  ///< kSA
  TimingData timing;      ///< kTS
  VelocityData velocity;  ///< kWI, kWS, kWE, kBI, kBS, kBE
  DistanceData distance;  ///< kWD, kBD
};

struct DecoderConfig {
  std::size_t max_line_bytes = 128;
};

struct Counters {
  std::uint64_t bytes = 0;
  std::uint64_t sentences = 0;     ///< parsed and handed out
  std::uint64_t garbage = 0;       ///< text outside a sentence (no ':' start)
  std::uint64_t run_together = 0;  ///< cut by the next ':', or without line end at flush()
  std::uint64_t line_too_long = 0;
  std::uint64_t bad_bytes = 0;  ///< NUL or non-ASCII
  std::uint64_t unknown_sentence = 0;
  std::uint64_t bad_field_count = 0;  ///< truncated lines, mostly
  std::uint64_t bad_number = 0;
  std::uint64_t bad_status = 0;      ///< status neither A nor V
  std::uint64_t out_of_range = 0;    ///< e.g. heading 400, month 13
  std::uint64_t invalid_values = 0;  ///< sentences with a -32768 (handed out, not valid)
  std::uint64_t status_void = 0;     ///< velocities with status V (handed out, not valid)

  template <typename F>
  void for_each(F&& f) const {
    f("bytes", bytes);
    f("sentences", sentences);
    f("garbage", garbage);
    f("run_together", run_together);
    f("line_too_long", line_too_long);
    f("bad_bytes", bad_bytes);
    f("unknown_sentence", unknown_sentence);
    f("bad_field_count", bad_field_count);
    f("bad_number", bad_number);
    f("bad_status", bad_status);
    f("out_of_range", out_of_range);
    f("invalid_values", invalid_values);
    f("status_void", status_void);
  }
};

/// Parses one sentence (from its ':' up to, not including, the line end). Returns false, and
/// counts the reason in `counters`, if it is not a well-formed PD6 sentence.
bool parse_sentence(std::string_view text, Sentence& out, Counters& counters);

class Decoder {
 public:
  explicit Decoder(DecoderConfig cfg = {});

  /// Consumes bytes (any split); calls on_sentence(const Sentence&) for each good sentence.
  template <typename F>
  void feed(std::string_view bytes, F&& on_sentence) {
    counters_.bytes += bytes.size();
    framer_.feed(bytes, [&](const drivers::common::Fragment& f) {
      Sentence s;
      if (accept(f, s)) on_sentence(static_cast<const Sentence&>(s));
    });
  }

  /// End of input: a last line without its line end is counted, never parsed.
  void flush();
  void reset() { framer_.reset(); }

  const Counters& counters() const { return counters_; }

 private:
  bool accept(const drivers::common::Fragment& f, Sentence& s);

  drivers::common::SentenceFramer framer_;
  Counters counters_;
};

/// The sentences of one ensemble, `:SA` to `:BD`.
struct Ensemble {
  std::optional<AttitudeData> attitude;
  std::optional<TimingData> timing;
  std::optional<VelocityData> water_instrument, water_ship, water_earth;
  std::optional<DistanceData> water_distance;
  std::optional<VelocityData> bottom_instrument, bottom_ship, bottom_earth;
  std::optional<DistanceData> bottom_distance;
  bool complete = false;  ///< ended by :BD; false when the next :SA came first
};

/// Groups sentences into ensembles: an ensemble ends with :BD, or when a :SA begins the next
/// one (handed out incomplete).
class EnsembleBuilder {
 public:
  /// Adds a sentence; returns the ensemble it completes, if any.
  std::optional<Ensemble> add(const Sentence& s);
  /// The ensemble in progress, if it has anything (end of input).
  std::optional<Ensemble> flush();

 private:
  Ensemble cur_;
  bool any_ = false;
};

/// Velocity over the bottom in the vehicle's body frame (x forward, y starboard, z down),
/// from a bottom-track ship-frame velocity (:BS).
struct BodyVelocity {
  double vx_mps = kNaN;
  double vy_mps = kNaN;
  double vz_mps = kNaN;
  bool valid = false;
};

BodyVelocity body_velocity(const VelocityData& ship);

}  // namespace sbnav::drivers::pd6
