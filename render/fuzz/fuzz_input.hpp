// The render fuzzers' input: a scene and its options decoded from bytes, as a bag decoder might
// produce them: any values (NaN, infinities, 1e308, INT64 extremes, unsorted stamps, negative
// covariances, long names). fuzz_render.cpp lays the scene out, fuzz_render_pixels.cpp draws it.
//
// Bytes: [flags] [size] then records [kind] [fields...] until the input ends.
//   flags: bit 0 truth, 1 two vehicles, 2 end inset, 3 tiny ellipse interval,
//          bits 4-5 range circles (0, 1, 3, 1000), bit 6 a long mission name, bit 7 the size
//          byte applies; without it the smallest image the renderer allows, 320 x 240 (drawing
//          is most of an input's time, and pixels cost: half the inputs draw small ones)
//   size:  width 320 + 24 * (low nibble), height 240 + 18 * (high nibble)
//   kind:  low 3 bits the series (0 truth, 1 dr, 2 ekf, 3 pf, 4 gnss, 5 beacon, 6 range,
//          7 a series named by the next byte); bit 3 vehicle 2; bit 4 raw values (8-byte
//          doubles and stamps) instead of small ones (int16 / 2 m, stamps +uint8 / 10 s);
//          bit 5 with a covariance (3 values)
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

#include "sbnav/render/render.hpp"

namespace sbnav::render::fuzz {

struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  bool empty() const { return n == 0; }
  std::uint8_t byte() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  template <typename T>
  T raw() {
    T v{};
    std::uint8_t b[sizeof(T)] = {};
    for (auto& x : b) x = byte();
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  double small() { return raw<std::int16_t>() * 0.5; }
};

struct FuzzInput {
  Scene scene;
  Options opt;
};

inline FuzzInput decode(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  const std::uint8_t flags = in.byte();
  const std::uint8_t dims = in.byte();
  Scene scene;
  scene.mission_name = (flags & 0x40) ? std::string(300, 'm') : "fuzz";
  const int vehicles = (flags & 0x02) ? 2 : 1;
  for (int i = 0; i < vehicles; ++i) {
    VehicleData v;
    v.vehicle = "auv" + std::to_string(i + 1);
    if (flags & 0x01) v.truth = Series{"truth", {}};
    for (const char* name : {"dr", "ekf", "pf"}) v.estimates.push_back(Series{name, {}});
    scene.vehicles.push_back(v);
  }
  scene.beacons.push_back(BeaconTrack{"asv1", Series{"asv1", {}}});
  std::int64_t stamp = 0;
  std::size_t records = 0;
  while (!in.empty() && records++ < 20000) {
    const std::uint8_t kind = in.byte();
    VehicleData& v = scene.vehicles[(kind & 0x08) && vehicles > 1 ? 1 : 0];
    const bool raw = kind & 0x10;
    TrackPoint p;
    stamp = raw ? in.raw<std::int64_t>()
                : static_cast<std::int64_t>(static_cast<std::uint64_t>(stamp) +
                                            in.byte() * 100'000'000ULL);
    p.stamp_ns = stamp;
    p.x_m = raw ? in.raw<double>() : in.small();
    p.y_m = raw ? in.raw<double>() : in.small();
    if (kind & 0x20) {
      p.has_cov = true;
      p.cov_xx_m2 = raw ? in.raw<double>() : in.small();
      p.cov_xy_m2 = raw ? in.raw<double>() : in.small() * 0.1;
      p.cov_yy_m2 = raw ? in.raw<double>() : in.small();
    }
    switch (kind & 0x07) {
      case 0:
        if (v.truth) v.truth->pts.push_back(p);
        break;
      case 1:
      case 2:
      case 3:
        v.estimates[(kind & 0x07) - 1u].pts.push_back(p);
        break;
      case 4:
        v.gnss_fixes.push_back(p);
        break;
      case 5:
        scene.beacons[0].track.pts.push_back(p);
        break;
      case 6: {
        RangeCycle r;
        r.stamp_ns = p.stamp_ns;
        r.beacon_x_m = p.x_m;
        r.beacon_y_m = p.y_m;
        r.horizontal_range_m = raw ? in.raw<double>() : std::abs(in.small());
        r.accepted = in.byte() & 1;
        v.ranges.push_back(r);
        break;
      }
      default: {
        const std::string name(1 + in.byte() % 40, static_cast<char>('a' + kind % 26));
        bool found = false;
        for (auto& s : v.estimates) {
          if (s.name == name) {
            s.pts.push_back(p);
            found = true;
          }
        }
        if (!found && v.estimates.size() < 12) v.estimates.push_back(Series{name, {p}});
        break;
      }
    }
  }
  Options opt;
  const bool sized = (flags & 0x80) != 0;
  opt.width_px = 320 + (sized ? 24 * (dims & 0x0f) : 0);
  opt.height_px = 240 + (sized ? 18 * (dims >> 4) : 0);
  opt.end_inset = flags & 0x04;
  opt.ellipse_interval_s = (flags & 0x08) ? 1e-6 : 600.0;
  static const int circles[] = {0, 1, 3, 1000};
  opt.range_circles = circles[(flags >> 4) & 0x03];
  return {std::move(scene), opt};
}

}  // namespace sbnav::render::fuzz
