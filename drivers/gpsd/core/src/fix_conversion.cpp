#include "sbnav/drivers/gpsd/fix_conversion.hpp"

#include "sbnav/common/local_frame.hpp"

#include <cmath>
#include <stdexcept>

namespace sbnav::drivers::gpsd {

namespace {

// gps.h documents gpsd's error estimates as 95 % confidence: per axis 1.96 sigma; a circular
// Gaussian's 95 % radius is sqrt(-2 ln 0.05) = 2.4477 sigma.
constexpr double k95PerAxis = 1.959964;
constexpr double k95Circle = 2.447747;
constexpr int kStatusDgps = 2;      // STATUS_DGPS_FIX
constexpr int kStatusRtkFixed = 3;  // STATUS_RTK_FIX
constexpr int kStatusRtkFloat = 4;  // STATUS_RTK_FLT

bool positive(double v) { return std::isfinite(v) && v > 0.0 && v < 1e5; }

std::uint8_t fix_type(int mode, int status) {
  switch (status) {
    case kStatusDgps:
      return 4;
    case kStatusRtkFloat:
      return 5;
    case kStatusRtkFixed:
      return 6;
    default:
      return static_cast<std::uint8_t>(mode >= 3 ? 3 : 2);
  }
}

void sigma(const TpvInput& in, const ConverterConfig& cfg, FixOutput& out) {
  using S = FixOutput::SigmaSource;
  const double gst_age_s = std::fabs(static_cast<double>(in.time_ns - in.gst_time_ns)) * 1e-9;
  if (in.gst_time_ns != 0 && gst_age_s <= cfg.gst_max_age_s && positive(in.gst_lat_m) &&
      positive(in.gst_lon_m)) {
    out.sigma_h_m = std::sqrt(0.5 * (in.gst_lat_m * in.gst_lat_m + in.gst_lon_m * in.gst_lon_m));
    out.sigma_source = S::kGst;
  } else if (positive(in.epx_m) && positive(in.epy_m)) {
    out.sigma_h_m = std::sqrt(0.5 * (in.epx_m * in.epx_m + in.epy_m * in.epy_m)) / k95PerAxis;
    out.sigma_source = S::kEpxEpy;
  } else if (positive(in.eph_m)) {
    out.sigma_h_m = in.eph_m / k95Circle;
    out.sigma_source = S::kEph;
  } else if (positive(out.hdop) && positive(cfg.uere_m)) {
    out.sigma_h_m = out.hdop * cfg.uere_m;
    out.sigma_source = S::kHdopUere;
  } else {
    out.sigma_h_m = kNaN;
    out.sigma_source = S::kNone;
  }
}

}  // namespace

struct FixConverter::Geo {
  explicit Geo(const Geodetic& datum) : frame(datum) {}
  LocalFrame frame;
};

FixConverter::FixConverter(const ConverterConfig& cfg) : cfg_(cfg) {
  if (cfg.min_mode < 2 || cfg.min_mode > 3)
    throw std::invalid_argument("gnss: min_mode must be 2 or 3");
  if (!std::isnan(cfg.uere_m) && !(cfg.uere_m >= 0.0 && cfg.uere_m < 1e4))
    throw std::invalid_argument("gnss: uere_m must be in 0..1e4");
  if (!(cfg.gst_max_age_s >= 0.0)) throw std::invalid_argument("gnss: gst_max_age_s must be >= 0");
  const bool any = !std::isnan(cfg.datum_lat_deg) || !std::isnan(cfg.datum_lon_deg) ||
                   !std::isnan(cfg.datum_alt_m);
  if (cfg.datum_from_first_fix && any)
    throw std::invalid_argument(
        "gnss: give datum_lat_deg/lon/alt or datum_from_first_fix, not both");
  if (!cfg.datum_from_first_fix) {
    if (!(std::fabs(cfg.datum_lat_deg) <= 90.0) || !(std::fabs(cfg.datum_lon_deg) <= 180.0) ||
        !(std::fabs(cfg.datum_alt_m) <= 1e5))
      throw std::invalid_argument(
          "gnss: datum_lat_deg (-90..90), datum_lon_deg (-180..180) and datum_alt_m are required "
          "unless datum_from_first_fix is true");
    geo_ = std::make_unique<Geo>(Geodetic{cfg.datum_lat_deg, cfg.datum_lon_deg, cfg.datum_alt_m});
  }
}

FixConverter::~FixConverter() = default;

bool FixConverter::has_datum() const { return geo_ != nullptr; }

FixConverter::Verdict FixConverter::convert(const TpvInput& in, FixOutput& out, std::string* why) {
  auto reject = [&](std::uint64_t& counter, const char* reason) {
    ++counter;
    if (why) *why = reason;
    return Verdict::kRejected;
  };
  if (in.mode < cfg_.min_mode) {
    ++counters_.no_fix;
    if (why) *why = "no fix (mode " + std::to_string(in.mode) + ")";
    return Verdict::kNoFix;
  }
  if (!std::isfinite(in.lat_deg) || !std::isfinite(in.lon_deg))
    return reject(counters_.rejected_non_finite, "fix without a finite latitude/longitude");
  if (std::fabs(in.lat_deg) > 90.0 || std::fabs(in.lon_deg) > 180.0)
    return reject(counters_.rejected_range, "latitude/longitude out of range");
  const bool has_alt = in.mode >= 3 && std::isfinite(in.alt_hae_m);
  if (has_alt && std::fabs(in.alt_hae_m) > 1e5)
    return reject(counters_.rejected_range, "altitude out of range");
  if (in.time_ns <= 0) return reject(counters_.rejected_no_time, "fix without a time");

  if (!geo_) {  // datum_from_first_fix
    geo_ = std::make_unique<Geo>(Geodetic{in.lat_deg, in.lon_deg, has_alt ? in.alt_hae_m : 0.0});
  }
  out = FixOutput{};
  out.stamp_ns = in.time_ns;
  out.lat_deg = in.lat_deg;
  out.lon_deg = in.lon_deg;
  out.alt_m = has_alt ? in.alt_hae_m : kNaN;
  const Eigen::Vector3d ned = geo_->frame.to_ned(
      {in.lat_deg, in.lon_deg, has_alt ? in.alt_hae_m : geo_->frame.datum().height_m});
  out.x_m = ned.x();
  out.y_m = ned.y();
  out.fix_type = fix_type(in.mode, in.status);
  out.hdop = std::isfinite(in.hdop) && in.hdop >= 0.0 && in.hdop < 100.0 ? in.hdop : kNaN;
  sigma(in, cfg_, out);
  ++counters_.fixes;
  return Verdict::kFix;
}

}  // namespace sbnav::drivers::gpsd
