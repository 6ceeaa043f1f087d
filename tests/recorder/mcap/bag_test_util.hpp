// Helpers of the bag tests: scratch folders, whole-file bytes, and messages read back.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "support/mock_storage.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"

namespace sbnav::recorder::storage::testing {

// A fresh folder under the system temp dir, removed with its contents on destruction.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "sbnav_bag_XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
}

inline void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes,
                        std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(size));
}

inline void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  write_bytes(path, bytes, bytes.size());
}

inline std::vector<StoredMessage> read_all(Reader& reader) {
  std::vector<StoredMessage> out;
  reader.read([&](const MessageView& m) {
    StoredMessage s;
    s.channel = m.channel;
    s.sequence = m.sequence;
    s.log_time_ns = m.log_time_ns;
    s.publish_time_ns = m.publish_time_ns;
    s.data.assign(m.data, m.data + m.size);
    out.push_back(std::move(s));
    return true;
  });
  return out;
}

inline Channel make_channel(
    const std::string& topic, const std::string& type = "sbnav::msg::Test",
    const std::string& idl = "module sbnav { module msg { struct Test { double x; }; }; };") {
  Channel c;
  c.topic = topic;
  c.message_encoding = "cdr";
  c.schema = Schema{type, "omgidl", idl};
  c.metadata = {{"reliability", "reliable"}, {"durability", "volatile"}};
  return c;
}

// Payload bytes that depend on the message, so that a mix-up shows.
inline std::vector<uint8_t> payload(uint64_t seed, std::size_t size) {
  std::vector<uint8_t> p(size);
  uint64_t x = seed * 0x9E3779B97F4A7C15ull + 1;
  for (std::size_t i = 0; i < size; ++i) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    p[i] = static_cast<uint8_t>(x);
  }
  return p;
}

}  // namespace sbnav::recorder::storage::testing
