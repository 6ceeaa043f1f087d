// libFuzzer target of the PD6 decoder: the first byte chooses how the input is split; the
// oracle is that the sentences do not depend on the split and never carry an invalid number.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "sbnav/pd6/pd6.hpp"

namespace {

using namespace sbnav::pd6;

void require(bool ok) {
  if (!ok) std::abort();
}

std::string signature(const Sentence& s) {
  std::string out = to_string(s.id);
  const double values[] = {
      s.attitude.pitch_rad, s.attitude.roll_rad, s.attitude.heading_rad,
      s.velocity.v1_mps,    s.velocity.v2_mps,   s.velocity.v3_mps,
      s.distance.range_m,   s.timing.depth_m,    static_cast<double>(s.timing.time_ns)};
  for (const double v : values) out += std::to_string(v) + ",";
  return out;
}

void check(const Sentence& s) {
  switch (s.id) {
    case SentenceId::kSA:
      require(std::isfinite(s.attitude.pitch_rad) && std::isfinite(s.attitude.roll_rad));
      require(s.attitude.heading_rad >= 0.0 && s.attitude.heading_rad < 6.2832);
      break;
    case SentenceId::kTS:
      require(s.timing.sound_speed_mps >= 1300.0 && s.timing.sound_speed_mps <= 1800.0);
      break;
    case SentenceId::kWD:
    case SentenceId::kBD:
      break;
    default:
      if (s.velocity.valid) {
        require(std::isfinite(s.velocity.v1_mps) && std::isfinite(s.velocity.v2_mps) &&
                std::isfinite(s.velocity.v3_mps) && s.velocity.status_good);
        require(std::fabs(s.velocity.v1_mps) <= 32.767);
      } else {
        require(std::isnan(s.velocity.v1_mps) && std::isnan(s.velocity.v2_mps) &&
                std::isnan(s.velocity.v3_mps));
      }
      const BodyVelocity b = body_velocity(s.velocity);
      require(b.valid == s.velocity.valid);
  }
}

std::vector<std::string> run(std::string_view in, std::size_t chunk) {
  Decoder d;
  EnsembleBuilder eb;
  std::vector<std::string> out;
  for (std::size_t i = 0; i < in.size(); i += chunk) {
    d.feed(in.substr(i, chunk), [&](const Sentence& s) {
      check(s);
      out.push_back(signature(s));
      (void)eb.add(s);
    });
  }
  d.flush();
  (void)eb.flush();
  require(d.counters().sentences == out.size());
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::size_t chunk = 1 + data[0] % 11;
  const std::string_view in(reinterpret_cast<const char*>(data) + 1, size - 1);
  require(run(in, in.size() + 1) == run(in, chunk));
  return 0;
}
