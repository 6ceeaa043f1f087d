#pragma once
/// @file
/// From one gpsd TPV report (as libgps decodes it) to a GnssFix: validation, fix type, local
/// NED position (GeographicLib::LocalCartesian) and the horizontal sigma. Pure: no libgps, no
/// DDS, so it is tested without a daemon.

#include <cstdint>
#include <limits>
#include <memory>
#include <string>

namespace sbnav::drivers::gpsd {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// What the driver takes from libgps for one TPV report (NaN: field absent).
struct TpvInput {
  int mode = 0;              ///< gps_fix_t::mode: 0 not seen, 1 no fix, 2 2-D, 3 3-D
  int status = 0;            ///< gps_fix_t::status (STATUS_*: 2 DGPS, 3 RTK fixed, 4 RTK float)
  std::int64_t time_ns = 0;  ///< UTC, ns since the Unix epoch; 0 when gpsd sent no time
  double lat_deg = kNaN;
  double lon_deg = kNaN;
  double alt_hae_m = kNaN;       ///< height above the WGS84 ellipsoid (gpsd altHAE)
  double eph_m = kNaN;           ///< gpsd's horizontal error estimate
  double epx_m = kNaN;           ///< gpsd's longitude error estimate
  double epy_m = kNaN;           ///< gpsd's latitude error estimate
  double hdop = kNaN;            ///< from the latest SKY report (gpsd puts DOPs there, not in TPV)
  double gst_lat_m = kNaN;       ///< latest GST report: latitude 1-sigma
  double gst_lon_m = kNaN;       ///< latest GST report: longitude 1-sigma
  std::int64_t gst_time_ns = 0;  ///< time of that GST report (0: none)
};

/// A fix ready to publish (fields of sbnav::msg::GnssFix).
struct FixOutput {
  std::int64_t stamp_ns = 0;  ///< UTC epoch ns of the fix (receiver time, not arrival time)
  double lat_deg = kNaN;
  double lon_deg = kNaN;
  double alt_m = kNaN;        ///< height above the ellipsoid; NaN for a 2-D fix
  double x_m = kNaN;          ///< north of the datum
  double y_m = kNaN;          ///< east of the datum
  std::uint8_t fix_type = 0;  ///< GnssFix.idl: 2 2-D, 3 3-D, 4 DGPS, 5 RTK float, 6 RTK fixed
  double hdop = kNaN;
  double sigma_h_m = kNaN;  ///< per-axis horizontal 1-sigma (NaN: unknown)
  enum class SigmaSource {
    kNone,
    kGst,
    kEpxEpy,
    kEph,
    kHdopUere
  } sigma_source = SigmaSource::kNone;
};

struct ConverterConfig {
  int min_mode = 2;  ///< 2 or 3
  /// Local NED origin (height above the ellipsoid); NaN with datum_from_first_fix.
  double datum_lat_deg = kNaN;
  double datum_lon_deg = kNaN;
  double datum_alt_m = kNaN;
  bool datum_from_first_fix = false;
  double uere_m = kNaN;  ///< per-axis 1-sigma range error; sigma = hdop * uere_m (last resort)
  double gst_max_age_s = 1.5;  ///< a GST report older than this (vs. the fix) is not used
};

struct ConverterCounters {
  std::uint64_t fixes = 0;
  std::uint64_t no_fix = 0;               ///< mode below min_mode
  std::uint64_t rejected_non_finite = 0;  ///< NaN/infinite latitude or longitude with a fix
  std::uint64_t rejected_range = 0;       ///< latitude, longitude, altitude or sigma out of range
  std::uint64_t rejected_no_time = 0;     ///< a fix without a time
  std::uint64_t rejected() const { return rejected_non_finite + rejected_range + rejected_no_time; }
};

class FixConverter {
 public:
  enum class Verdict { kFix, kNoFix, kRejected };

  /// std::invalid_argument on a bad configuration (no datum without datum_from_first_fix, a
  /// datum out of range, min_mode outside 2..3, negative uere_m).
  explicit FixConverter(const ConverterConfig& cfg);
  ~FixConverter();
  FixConverter(const FixConverter&) = delete;
  FixConverter& operator=(const FixConverter&) = delete;

  /// kFix fills `out`; otherwise `why` (if given) says what was wrong. Counts every verdict.
  Verdict convert(const TpvInput& in, FixOutput& out, std::string* why = nullptr);

  bool has_datum() const;
  const ConverterCounters& counters() const { return counters_; }

 private:
  struct Geo;
  ConverterConfig cfg_;
  std::unique_ptr<Geo> geo_;
  ConverterCounters counters_;
};

}  // namespace sbnav::drivers::gpsd
