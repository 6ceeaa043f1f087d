// MCAP v0 record layouts (mcap.dev/spec): opcodes, little-endian encoding into a growing
// buffer, bounds-checked decoding, and the parsed forms of the records sbnav reads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sbnav/recorder/mcap/mcap.hpp"  // the storage types, as this library names them

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "sbnav's MCAP code assumes a little-endian host"
#endif

namespace sbnav::recorder::mcap::detail {

enum class Op : uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
inline constexpr std::size_t kMagicSize = sizeof(kMagic);
inline constexpr std::size_t kRecordHeaderSize = 9;  // opcode u8 + content length u64
// Footer content: summary_start u64, summary_offset_start u64, summary_crc u32.
inline constexpr std::size_t kFooterContentSize = 20;
inline constexpr std::size_t kFooterRecordSize = kRecordHeaderSize + kFooterContentSize;
// Message content before the payload: channel u16, sequence u32, log_time u64, publish u64.
inline constexpr std::size_t kMessageFixedSize = 22;

std::string op_name(uint8_t op);

// Appends little-endian MCAP primitives to a byte vector (capacity is kept across clear()).
class Encoder {
 public:
  explicit Encoder(std::vector<uint8_t>& out) : out_(out) {}
  void u8(uint8_t v) { out_.push_back(v); }
  void u16(uint16_t v) { put(&v, sizeof v); }
  void u32(uint32_t v) { put(&v, sizeof v); }
  void u64(uint64_t v) { put(&v, sizeof v); }
  void bytes(const void* p, std::size_t n) {
    if (n > 0) put(p, n);
  }
  void str(std::string_view s) {
    if (s.size() > UINT32_MAX) throw BagError("MCAP string longer than 4 GiB");
    u32(static_cast<uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
  void string_map(const std::map<std::string, std::string>& m);
  // Starts a record; returns the position to hand to end_record().
  std::size_t begin_record(Op op) {
    u8(static_cast<uint8_t>(op));
    const std::size_t at = out_.size();
    u64(0);
    return at;
  }
  void end_record(std::size_t at) {
    const uint64_t length = out_.size() - at - sizeof(uint64_t);
    std::memcpy(out_.data() + at, &length, sizeof length);
  }
  std::size_t size() const { return out_.size(); }

 private:
  void put(const void* p, std::size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    out_.insert(out_.end(), b, b + n);
  }
  std::vector<uint8_t>& out_;
};

// Bounds-checked little-endian reader over one record's bytes. `base` is the file offset of
// p[0] (or, inside a chunk, the chunk's file offset), used in every error.
class Cursor {
 public:
  Cursor(const uint8_t* p, std::size_t n, uint64_t base, const char* what)
      : p_(p), n_(n), base_(base), what_(what) {}
  uint8_t u8() { return fixed<uint8_t>(); }
  uint16_t u16() { return fixed<uint16_t>(); }
  uint32_t u32() { return fixed<uint32_t>(); }
  uint64_t u64() { return fixed<uint64_t>(); }
  std::string str() {
    const std::string_view v = str_view();
    return std::string(v);
  }
  std::string_view str_view() {
    const uint32_t len = u32();
    need(len);
    std::string_view v(reinterpret_cast<const char*>(p_ + pos_), len);
    pos_ += len;
    return v;
  }
  // A u32-length-prefixed byte string (Schema.data) or a u64-prefixed one (Chunk.records).
  std::pair<const uint8_t*, std::size_t> bytes32() { return take(u32()); }
  std::pair<const uint8_t*, std::size_t> bytes64() { return take(u64()); }
  std::pair<const uint8_t*, std::size_t> rest() { return take(n_ - pos_); }
  std::map<std::string, std::string> string_map();
  std::map<uint16_t, uint64_t> u16_u64_map();
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return n_ - pos_; }
  uint64_t offset() const { return base_ + pos_; }
  [[noreturn]] void fail(const std::string& why) const;

 private:
  template <typename T>
  T fixed() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::pair<const uint8_t*, std::size_t> take(uint64_t len) {
    need(len);
    const uint8_t* p = p_ + pos_;
    pos_ += static_cast<std::size_t>(len);
    return {p, static_cast<std::size_t>(len)};
  }
  void need(uint64_t len) const {
    if (len > n_ - pos_) fail_short(len);
  }
  [[noreturn]] void fail_short(uint64_t len) const;

  const uint8_t* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
  uint64_t base_;
  const char* what_;
};

struct HeaderRecord {
  std::string profile;
  std::string library;
};

struct SchemaRecord {
  uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::string data;
};

struct ChannelRecord {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

struct MessageHeader {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
};

struct ChunkHeader {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t uncompressed_size = 0;
  uint32_t uncompressed_crc = 0;
  std::string compression;
  uint64_t records_size = 0;    // compressed size
  std::size_t records_pos = 0;  // position of the records inside the chunk content
};

struct ChunkIndexRecord {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t chunk_start_offset = 0;
  uint64_t chunk_length = 0;
  std::map<uint16_t, uint64_t> message_index_offsets;
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0;
  uint64_t uncompressed_size = 0;
};

struct StatisticsRecord {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0;
  uint32_t attachment_count = 0;
  uint32_t metadata_count = 0;
  uint32_t chunk_count = 0;
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

struct MetadataRecord {
  std::string name;
  std::map<std::string, std::string> values;
};

struct MetadataIndexRecord {
  uint64_t offset = 0;
  uint64_t length = 0;
  std::string name;
};

struct AttachmentIndexRecord {
  uint64_t offset = 0;
  uint64_t length = 0;
  uint64_t log_time = 0;
  uint64_t create_time = 0;
  uint64_t data_size = 0;
  std::string name;
  std::string media_type;
};

struct FooterRecord {
  uint64_t summary_start = 0;
  uint64_t summary_offset_start = 0;
  uint32_t summary_crc = 0;
};

// Parsers take the record content (after opcode and length); trailing bytes are allowed
// (the spec lets later minor versions append fields).
HeaderRecord parse_header(Cursor c);
SchemaRecord parse_schema(Cursor c);
ChannelRecord parse_channel(Cursor c);
MessageHeader parse_message_header(Cursor& c);
ChunkHeader parse_chunk_header(Cursor& c);
ChunkIndexRecord parse_chunk_index(Cursor c);
StatisticsRecord parse_statistics(Cursor c);
MetadataRecord parse_metadata(Cursor c);
MetadataIndexRecord parse_metadata_index(Cursor c);
AttachmentIndexRecord parse_attachment_index(Cursor c);
FooterRecord parse_footer(Cursor c);

void encode_schema(Encoder& e, uint16_t id, const Schema& s);
void encode_channel(Encoder& e, uint16_t id, uint16_t schema_id, const Channel& c);
void encode_metadata(Encoder& e, const std::string& name,
                     const std::map<std::string, std::string>& values);

uint32_t crc32_update(uint32_t crc, const uint8_t* p, std::size_t n);

}  // namespace sbnav::recorder::mcap::detail
