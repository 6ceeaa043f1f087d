// Throughput of the MCAP writer and reader, and `bag info` on a large bag (not a test):
//
//   sbnav_bench_mcap DIR [GIB]     (writes and deletes bags in DIR; GIB default 1)
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "sbnav/recorder/mcap/bag_info.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

sbnav::recorder::storage::Channel channel(int i) {
  sbnav::recorder::storage::Channel c;
  c.topic = "rt/sbnav/auv1/stream" + std::to_string(i);
  c.message_encoding = "cdr";
  c.schema = {"sbnav::msg::Bench", "omgidl",
              "module sbnav { module msg { struct Bench { sequence<octet> d; }; }; };"};
  return c;
}

// Bytes like a CDR sample: a few varying numbers among fixed ones (compressible).
void fill_cdr_like(std::vector<uint8_t>& p, uint64_t i) {
  for (std::size_t k = 0; k < p.size(); ++k) {
    p[k] = static_cast<uint8_t>(k % 8 < 3 ? (i * 2654435761u >> (k % 8 * 8)) : k % 17);
  }
}

void fill_random(std::vector<uint8_t>& p, uint64_t seed) {
  uint64_t x = seed * 0x9E3779B97F4A7C15ull + 1;
  for (std::size_t k = 0; k + 8 <= p.size(); k += 8) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    std::memcpy(p.data() + k, &x, 8);
  }
}

struct Result {
  double seconds;
  uint64_t bytes;
};

Result write_bag(const std::string& path, sbnav::recorder::mcap::Compression c, std::size_t size,
                 uint64_t count, int channels, bool random) {
  sbnav::recorder::mcap::WriterOptions o;
  o.compression = c;
  const auto t0 = Clock::now();
  auto w = sbnav::recorder::mcap::open_mcap_writer(path, o);
  std::vector<sbnav::recorder::storage::ChannelId> ids;
  for (int i = 0; i < channels; ++i) ids.push_back(w->add_channel(channel(i)));
  std::vector<uint8_t> p(size);
  for (uint64_t i = 0; i < count; ++i) {
    if (random) {
      if (i == 0) fill_random(p, 1);  // random bytes, one message per chunk: incompressible
      p[0] = static_cast<uint8_t>(i);
    } else {
      fill_cdr_like(p, i);
    }
    const uint64_t t = 1'700'000'000'000'000'000ull + i * 10'000;  // 100 kHz of log time
    w->write({ids[i % ids.size()], static_cast<uint32_t>(i), t, t, p.data(), p.size()});
  }
  w->close();
  return {seconds_since(t0), std::filesystem::file_size(path)};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DIR [GIB]\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const double gib = argc > 2 ? std::stod(argv[2]) : 1.0;
  using sbnav::recorder::mcap::Compression;
  try {
    const std::string path = dir + "/sbnav_bench.mcap";
    for (Compression c : {Compression::zstd, Compression::lz4, Compression::none}) {
      for (bool random : {true, false}) {
        const Result r = write_bag(path, c, 1 << 20, 300, 2, random);
        std::printf("write 1 MiB messages  %-4s %-12s %7.0f MB/s of payload (file %.0f MB)\n",
                    sbnav::recorder::mcap::to_string(c).c_str(), random ? "random" : "compressible",
                    300.0 * 1.048576 / r.seconds, double(r.bytes) / 1e6);
      }
      const uint64_t n = 2'000'000;
      const Result r = write_bag(path, c, 100, n, 20, false);
      std::printf("write 100 B messages  %-4s %-12s %7.0f k messages/s (file %.0f MB)\n",
                  sbnav::recorder::mcap::to_string(c).c_str(), "cdr-like", double(n) / r.seconds / 1e3,
                  double(r.bytes) / 1e6);
      auto t0 = Clock::now();
      auto reader = sbnav::recorder::mcap::McapReader::open(path);
      uint64_t got = 0;
      reader->read([&](const sbnav::recorder::storage::MessageView&) { return ++got > 0; });
      std::printf("read  100 B messages  %-4s %-12s %7.0f k messages/s (%llu)\n",
                  sbnav::recorder::mcap::to_string(c).c_str(), "cdr-like",
                  double(got) / seconds_since(t0) / 1e3, static_cast<unsigned long long>(got));
    }
    // A large bag of 1 KiB messages on 20 channels, then `bag info` and a full read.
    for (Compression c : {Compression::none, Compression::zstd}) {
      const auto n = static_cast<uint64_t>(gib * (1 << 20));
      const Result big = write_bag(path, c, 1024, n, 20, false);
      std::printf("write %.1f GiB of 1 KiB messages %s: %.1f s, %.0f MB/s, file %.0f MB\n", gib,
                  sbnav::recorder::mcap::to_string(c).c_str(), big.seconds,
                  double(n * 1024) / big.seconds / 1e6, double(big.bytes) / 1e6);
      auto t0 = Clock::now();
      const sbnav::recorder::mcap::BagInfo info = sbnav::recorder::mcap::bag_info(path);
      const double info_s = seconds_since(t0);
      std::printf("  bag info: %.3f s (%llu messages, %llu chunks, summary %s)\n", info_s,
                  static_cast<unsigned long long>(info.message_count),
                  static_cast<unsigned long long>(info.chunk_count),
                  info.summary_used ? "used" : "not used");
      t0 = Clock::now();
      auto reader = sbnav::recorder::mcap::McapReader::open(path);
      uint64_t got = 0;
      reader->read([&](const sbnav::recorder::storage::MessageView&) { return ++got > 0; });
      const double read_s = seconds_since(t0);
      std::printf("  read all: %.1f s, %.0f MB/s of payload\n", read_s,
                  double(got * 1024) / read_s / 1e6);
    }
    std::filesystem::remove(path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
