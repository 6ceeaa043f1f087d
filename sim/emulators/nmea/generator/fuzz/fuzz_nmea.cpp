// libFuzzer target of the NMEA splitter (split-independence of the sentences and of every
// counter, every good sentence's checksum re-checked) and of the generator (whatever it
// writes, the splitter must accept).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "sbnav/sim/emulators/nmea/generator/nmea.hpp"

namespace {

using namespace sbnav::sim::emulators::nmea::generator;

void require(bool ok) {
  if (!ok) std::abort();
}

// The good sentences' bodies, each after its length, in one buffer (no string per sentence:
// the fuzzer's hot path), and every counter.
struct Result {
  std::string bodies;
  std::vector<std::uint64_t> counters;
  bool operator==(const Result& o) const { return bodies == o.bodies && counters == o.counters; }
};

// `out` is reused from input to input (its capacity stays: no allocation per sentence).
void run(std::string_view in, std::size_t chunk, SplitterCounters* c, Result& out) {
  out.bodies.clear();
  Splitter sp;
  std::uint64_t good = 0;
  const auto on = [&](const Sentence& s) {
    const std::string again = sentence(s.body);
    require(again.size() == s.body.size() + 6);
    const std::size_t n = s.body.size();
    out.bodies.append(reinterpret_cast<const char*>(&n), sizeof n);
    out.bodies.append(s.body.data(), s.body.size());
    ++good;
  };
  for (std::size_t i = 0; i < in.size(); i += chunk) sp.feed(in.substr(i, chunk), on);
  sp.flush(on);
  const SplitterCounters& k = sp.counters();
  require(k.good == good);
  require(k.bytes == in.size());
  out.counters = {k.bytes,     k.good,     k.checksum_mismatch, k.no_checksum, k.bad_checksum_field,
                  k.bad_bytes, k.too_long, k.garbage,           k.bad_address, k.comment_lines};
  if (c != nullptr) *c = k;
}

double take(const uint8_t*& p, const uint8_t* end) {
  double v = 0.0;
  if (end - p >= static_cast<std::ptrdiff_t>(sizeof v)) {
    std::memcpy(&v, p, sizeof v);
    p += sizeof v;
  }
  return v;
}

void generate(const uint8_t* p, const uint8_t* end) {
  Fix fix;
  fix.lat_deg = take(p, end);
  fix.lon_deg = take(p, end);
  fix.alt_m = take(p, end);
  fix.hdop = take(p, end);
  fix.speed_mps = take(p, end);
  fix.course_rad = take(p, end);
  fix.sigma_lat_m = take(p, end);
  fix.sigma_lon_m = take(p, end);
  const double t = take(p, end);
  fix.time_ns = (t > -4e18 && t < 4e18) ? static_cast<std::int64_t>(t) : 0;
  fix.quality = p < end ? *p % 10 : 1;
  std::string all;
  for (auto* gen : {&gga, &rmc, &gst, &gsa}) {
    try {
      all += gen(fix, GeneratorConfig{});
    } catch (const std::invalid_argument&) {
    }
  }
  SplitterCounters c;
  static Result got;
  run(all, all.size() + 1, &c, got);
  require(c.bad() == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::size_t chunk = 1 + data[0] % 11;
  const std::string_view in(reinterpret_cast<const char*>(data) + 1, size - 1);
  static Result whole;
  static Result split;
  run(in, in.size() + 1, nullptr, whole);
  run(in, chunk, nullptr, split);
  require(whole == split);
  generate(data + 1, data + size);
  return 0;
}
