// Writes a bag of real CDR payloads of an omgidl schema with sbnav's MCAP writer, and the
// JSON expectation that tools/mcap-check/mcap-check.mjs checks it against:
//
//   sbnav_write_cdr_bag OUT.mcap EXPECTED.json [zstd|lz4|none]
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sbnav/recorder/mcap/mcap.hpp"

namespace {

const char* const kIdl = R"(module sbnav {
  module test {
    struct Sample {
      long long stamp_ns;
      double range_m;
      string label;
      boolean valid;
      unsigned long count;
      octet flags;
      sequence<double> values;
    };
  };
};
)";

// XCDR1 little-endian: the 4-byte encapsulation header, then each field aligned to its size
// counted from the byte after the header.
class CdrWriter {
 public:
  CdrWriter() : bytes_{0x00, 0x01, 0x00, 0x00} {}
  template <typename T>
  void put(T v) {
    align(sizeof(T));
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  void string(const std::string& s) {
    put(static_cast<uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  void align(std::size_t n) {
    while ((bytes_.size() - 4) % n != 0) bytes_.push_back(0);
  }
  std::vector<uint8_t> bytes_;
};

struct Sample {
  int64_t stamp_ns;
  double range_m;
  std::string label;
  bool valid;
  uint32_t count;
  uint8_t flags;
  std::vector<double> values;
};

std::vector<uint8_t> encode(const Sample& s) {
  CdrWriter w;
  w.put(s.stamp_ns);
  w.put(s.range_m);
  w.string(s.label);
  w.put(static_cast<uint8_t>(s.valid ? 1 : 0));
  w.put(s.count);
  w.put(s.flags);
  w.put(static_cast<uint32_t>(s.values.size()));
  for (double v : s.values) w.put(v);
  return w.bytes();
}

Sample sample(const std::string& topic, uint32_t i) {
  Sample s;
  s.stamp_ns = -1'000'000'000'000'000'000 + int64_t{i} * 1'000'003;  // needs all 64 bits
  s.range_m = 1234.5 + i * 0.25;
  s.label = topic + " #" + std::to_string(i);
  s.valid = i % 2 == 0;
  s.count = 4'000'000'000u - i;
  s.flags = static_cast<uint8_t>(0xA0 + i % 16);
  for (uint32_t k = 0; k < i % 4 + 1; ++k) s.values.push_back(k * 0.5 - 1.0);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: %s OUT.mcap EXPECTED.json [zstd|lz4|none]\n", argv[0]);
    return 2;
  }
  try {
    sbnav::recorder::mcap::WriterOptions options;
    if (argc == 4) options.compression = sbnav::recorder::mcap::parse_compression(argv[3]);
    options.chunk_size_bytes = 16 * 1024;  // several chunks
    auto w = sbnav::recorder::mcap::open_mcap_writer(argv[1], options);
    const std::vector<std::string> topics = {"rt/sbnav/auv1/sample", "rt/sbnav/asv1/sample"};
    std::vector<sbnav::recorder::storage::ChannelId> ids;
    for (const std::string& t : topics) {
      sbnav::recorder::storage::Channel c;
      c.topic = t;
      c.message_encoding = "cdr";
      c.schema = {"sbnav::test::Sample", "omgidl", kIdl};
      c.metadata = {{"reliability", "reliable"}};
      ids.push_back(w->add_channel(c));
    }
    const uint32_t per_topic = 500;
    for (uint32_t i = 0; i < per_topic; ++i) {
      for (std::size_t t = 0; t < topics.size(); ++t) {
        const auto bytes = encode(sample(topics[t], i));
        const uint64_t log_ns = 1'700'000'000'000'000'000ull + i * 10'000'000ull + t;
        w->write({ids[t], i, log_ns, log_ns - 1000, bytes.data(), bytes.size()});
      }
    }
    w->add_metadata("sbnav", {{"test", "official_reader"}});
    w->close();

    nlohmann::json expected;
    expected["messages"] = per_topic * topics.size();
    for (const std::string& t : topics) {
      expected["topics"][t] = per_topic;
      const Sample s = sample(t, 0);
      expected["first"][t] = {{"stamp_ns", std::to_string(s.stamp_ns)},
                              {"range_m", s.range_m},
                              {"label", s.label},
                              {"valid", s.valid},
                              {"count", s.count},
                              {"flags", s.flags},
                              {"values", s.values}};
    }
    std::ofstream(argv[2]) << expected.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
