// libFuzzer target of the PD6 decoder: the first byte chooses how the input is split; the
// oracle is that the sentences (every field, bit for bit), the counters and the number of
// ensembles do not depend on the split, and that no sentence carries an invalid number.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <vector>

#include "sbnav/drivers/pd6/pd6.hpp"

namespace {

using namespace sbnav::drivers::pd6;

void require(bool ok) {
  if (!ok) std::abort();
}

// Every field of a sentence, bit for bit (NaN payloads and -0.0 included): the split must
// not change a single bit. Plain words, no text: the fuzzer runs this for every sentence.
struct Signature {
  std::array<std::uint64_t, 20> words{};
  bool operator==(const Signature& o) const { return words == o.words; }
};

std::uint64_t bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

Signature signature(const Sentence& s) {
  const auto u = [](auto v) { return static_cast<std::uint64_t>(v); };
  return Signature{{u(s.id),
                    bits(s.attitude.pitch_rad),
                    bits(s.attitude.roll_rad),
                    bits(s.attitude.heading_rad),
                    u(s.timing.time_ns),
                    bits(s.timing.salinity_ppt),
                    bits(s.timing.temperature_c),
                    bits(s.timing.depth_m),
                    bits(s.timing.sound_speed_mps),
                    u(s.timing.bit_errors) << 32 | u(static_cast<std::uint32_t>(s.timing.bit_code)),
                    bits(s.velocity.v1_mps),
                    bits(s.velocity.v2_mps),
                    bits(s.velocity.v3_mps),
                    bits(s.velocity.error_mps),
                    u(s.velocity.status_good) << 1 | u(s.velocity.valid),
                    bits(s.distance.east_m),
                    bits(s.distance.north_m),
                    bits(s.distance.up_m),
                    bits(s.distance.range_m),
                    bits(s.distance.time_since_good_s)}};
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

struct Result {
  std::vector<Signature> sentences;
  std::vector<std::uint64_t> counters;
  std::size_t ensembles = 0;
  bool operator==(const Result& o) const {
    return sentences == o.sentences && counters == o.counters && ensembles == o.ensembles;
  }
};

// `out` is reused from input to input (its capacity stays: no allocation per sentence).
void run(std::string_view in, std::size_t chunk, Result& out) {
  out.sentences.clear();
  out.counters.clear();
  out.ensembles = 0;
  Decoder d;
  EnsembleBuilder eb;
  for (std::size_t i = 0; i < in.size(); i += chunk) {
    d.feed(in.substr(i, chunk), [&](const Sentence& s) {
      check(s);
      out.sentences.push_back(signature(s));
      if (eb.add(s)) ++out.ensembles;
    });
  }
  d.flush();
  if (eb.flush()) ++out.ensembles;
  require(d.counters().sentences == out.sentences.size());
  require(d.counters().bytes == in.size());
  d.counters().for_each([&](const char*, std::uint64_t v) { out.counters.push_back(v); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::size_t chunk = 1 + data[0] % 11;
  const std::string_view in(reinterpret_cast<const char*>(data) + 1, size - 1);
  static Result whole;
  static Result split;
  run(in, in.size() + 1, whole);
  run(in, chunk, split);
  require(whole == split);
  return 0;
}
