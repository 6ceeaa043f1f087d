// sbnav bench record: recording throughput against the bare pub/sub ceiling, in one run.

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>

#include "commands.hpp"
#include "options.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"
#include "sbnav/recorder/dds/recorder.hpp"
#include "sbnav/runtime/dds/dds.hpp"
#include "sbnav/runtime/dds/raw.hpp"

namespace sbnav::cli {

namespace {

struct Result {
  long received = 0;
  long lost = 0;
  double seconds = 0.0;  // first write to the last sample stored, as the receiver saw it
  long bag_bytes = 0;
};

/// The receiving process: a bare raw reader counting samples, or the recorder into MCAP.
/// Reports through a pipe.
[[noreturn]] void receiver(const std::string& topic, long n, bool record, const std::string& bag, int fd) {
  Result r;
  {
    std::mutex m;
    std::condition_variable cv;
    if (record) {
      recorder::mcap::WriterOptions wo;
      auto writer = recorder::mcap::open_mcap_writer(bag, wo);
      recorder::dds::RecorderOptions o;
      o.topics = {topic};
      recorder::dds::Recorder rec(o, *writer);
      std::chrono::steady_clock::time_point first{};
      for (;;) {
        const auto s = rec.stats();
        const long got = s.topics.empty() ? 0 : static_cast<long>(s.topics[0].received);
        if (got > 0 && first == std::chrono::steady_clock::time_point{}) first = std::chrono::steady_clock::now();
        if (got >= n) break;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      rec.stop();
      writer->close();
      const auto s = rec.stats();
      r.received = static_cast<long>(s.topics.at(0).received);
      r.lost = static_cast<long>(s.lost);
      r.bag_bytes = static_cast<long>(std::filesystem::file_size(bag));
    } else {
      runtime::dds::Participant part("bench_bare_reader");
      long got = 0;
      std::vector<std::uint8_t> bytes;
      runtime::dds::RawSampleInfo info;
      runtime::dds::RawReader rd(part, topic, "sbnav::bench::Blob", runtime::dds::RawQos{}, [&](runtime::dds::RawReader& reader) {
        while (reader.take(bytes, info)) {
          std::lock_guard<std::mutex> lock(m);
          ++got;
          cv.notify_all();
        }
      });
      std::unique_lock<std::mutex> lock(m);
      cv.wait_for(lock, std::chrono::seconds(600), [&] { return got >= n; });
      lock.unlock();
      rd.stop_listening();
      r.received = got;
    }
  }
  const ssize_t w = write(fd, &r, sizeof r);
  _exit(w == sizeof r ? 0 : 1);
}

/// The writing process: waits for the receiver, writes n samples, waits for its report.
[[noreturn]] void writer_process(const std::string& topic, long n, std::size_t size_bytes, int from_receiver,
                                 int to_parent) {
  Result r;
  bool ok = false;
  {
    runtime::dds::Participant part("bench_blob_writer");
    runtime::dds::RawQos q;
    q.max_sample_bytes = static_cast<std::uint32_t>(size_bytes + 64);
    // Large samples: a shorter history keeps the writer's memory bounded.
    if (size_bytes > 65536) q.history_samples = 64;
    runtime::dds::RawWriter w(part, topic, "sbnav::bench::Blob", q);
    w.wait_for_readers(1, std::chrono::seconds(30));
    if (w.matched() > 0) {
      // Incompressible and different every time: each sample is a window of a 64 MiB random
      // pool (larger than zstd's window), so the recorder's compression gets no help.
      std::vector<uint8_t> pool((64u << 20) + size_bytes);
      std::uint64_t x = 0x9E3779B97F4A7C15ull;
      for (auto& b : pool) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        b = static_cast<uint8_t>(x >> 24);
      }
      std::vector<std::uint8_t>& bytes = w.buffer();
      bytes.resize(size_bytes);
      const std::size_t span = pool.size() - size_bytes;
      const auto t0 = std::chrono::steady_clock::now();
      for (long i = 0; i < n; ++i) {
        std::memcpy(bytes.data(), pool.data() + (static_cast<std::size_t>(i) * size_bytes) % span, size_bytes);
        bytes[0] = 0;
        bytes[1] = 1;  // CDR_LE encapsulation header
        bytes[2] = bytes[3] = 0;
        while (!w.write()) {
        }
      }
      ok = read(from_receiver, &r, sizeof r) == sizeof r;
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  }
  const ssize_t wr = ok ? write(to_parent, &r, sizeof r) : 0;
  _exit(ok && wr == sizeof r ? 0 : 1);
}

/// One measurement in two fresh processes (Fast DDS does not survive a fork once started, so
/// this process never starts it): a writer and the receiver.
Result measure(long n, std::size_t size_bytes, bool record, const std::string& bag) {
  const std::string topic =
      "rt/sbnav/bench/" + std::to_string(getpid()) + (record ? "/recorded" : "/bare");
  int rx[2], res[2];
  if (pipe(rx) != 0 || pipe(res) != 0) throw std::runtime_error("pipe");
  const pid_t receiver_pid = fork();
  if (receiver_pid == 0) {
    close(rx[0]);
    close(res[0]);
    close(res[1]);
    receiver(topic, n, record, bag, rx[1]);
  }
  const pid_t writer_pid = fork();
  if (writer_pid == 0) {
    close(rx[1]);
    close(res[0]);
    writer_process(topic, n, size_bytes, rx[0], res[1]);
  }
  close(rx[0]);
  close(rx[1]);
  close(res[1]);
  Result r;
  const ssize_t got = read(res[0], &r, sizeof r);
  close(res[0]);
  int st = 0;
  waitpid(writer_pid, &st, 0);
  if (got != sizeof r) {
    kill(receiver_pid, SIGKILL);
    waitpid(receiver_pid, nullptr, 0);
    throw std::runtime_error("the writer or the receiver failed (not discovered within 30 s?)");
  }
  waitpid(receiver_pid, &st, 0);
  return r;
}

}  // namespace

int bench_record(int argc, char** argv) {
  po::options_description desc("options");
  desc.add_options()("messages", po::value<long>()->default_value(200000), "samples to send")(
      "size", po::value<std::size_t>()->default_value(64), "bytes per sample (CDR header included)")(
      "bag", po::value<std::string>(), "bag file to write (default: a temporary file, removed)")(
      "json", po::bool_switch(), "print one JSON object");
  po::positional_options_description pos;
  auto p = parse_options(argc, argv, "sbnav bench record [--messages N] [--size BYTES] [--json]", desc, pos,
                         "Two processes over Fast DDS: first a bare raw reader (the pub/sub ceiling), then\n"
                         "the recorder writing MCAP (zstd), on the same samples. Prints both rates, their\n"
                         "ratio and the losses.");
  if (p.exit_status) return *p.exit_status;
  const long n = p.vm["messages"].as<long>();
  const std::size_t size = p.vm["size"].as<std::size_t>();
  if (n < 1 || size < 12 || size > (64u << 20)) {
    std::cerr << "sbnav bench record: --messages >= 1, --size in [12, 64 MiB]\n";
    return 2;
  }
  if (!std::getenv("SBNAV_DOMAIN")) setenv("SBNAV_DOMAIN", std::to_string(1 + getpid() % 200).c_str(), 1);
  const bool keep = p.vm.count("bag") > 0;
  const std::string bag = keep ? p.vm["bag"].as<std::string>()
                               : (std::filesystem::temp_directory_path() /
                                  ("sbnav-bench-" + std::to_string(getpid()) + ".mcap"))
                                     .string();
  const Result bare = measure(n, size, false, bag);
  const Result rec = measure(n, size, true, bag);
  if (!keep) std::filesystem::remove(bag);
  const double bare_rate = static_cast<double>(n) / bare.seconds, rec_rate = static_cast<double>(n) / rec.seconds;
  const double mb = static_cast<double>(size) * static_cast<double>(n) / 1e6;
  const long lost = (n - bare.received) + (n - rec.received) + rec.lost;
  if (p.vm["json"].as<bool>()) {
    std::printf("{\"messages\": %ld, \"size_bytes\": %zu, \"bare_msg_per_s\": %.0f, \"recorded_msg_per_s\": %.0f, "
                "\"ratio\": %.3f, \"recorded_mb_per_s\": %.1f, \"bag_bytes\": %ld, \"lost\": %ld}\n",
                n, size, bare_rate, rec_rate, rec_rate / bare_rate, mb / rec.seconds, rec.bag_bytes, lost);
  } else {
    std::printf("bare pub/sub: %ld x %zu B in %.3f s: %.0f msg/s, %.1f MB/s\n", n, size, bare.seconds, bare_rate,
                mb / bare.seconds);
    std::printf("recorded:     %ld x %zu B in %.3f s: %.0f msg/s, %.1f MB/s (%.1f %% of bare), bag %ld bytes\n", n,
                size, rec.seconds, rec_rate, mb / rec.seconds, 100.0 * rec_rate / bare_rate, rec.bag_bytes);
    std::printf("lost: %ld\n", lost);
  }
  return lost == 0 ? 0 : 1;
}

}  // namespace sbnav::cli
