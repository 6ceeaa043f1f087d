#include "records.hpp"

#include <zlib.h>

namespace sbnav::recorder::mcap::detail {

std::string op_name(uint8_t op) {
  switch (static_cast<Op>(op)) {
    case Op::header:
      return "Header";
    case Op::footer:
      return "Footer";
    case Op::schema:
      return "Schema";
    case Op::channel:
      return "Channel";
    case Op::message:
      return "Message";
    case Op::chunk:
      return "Chunk";
    case Op::message_index:
      return "MessageIndex";
    case Op::chunk_index:
      return "ChunkIndex";
    case Op::attachment:
      return "Attachment";
    case Op::attachment_index:
      return "AttachmentIndex";
    case Op::statistics:
      return "Statistics";
    case Op::metadata:
      return "Metadata";
    case Op::metadata_index:
      return "MetadataIndex";
    case Op::summary_offset:
      return "SummaryOffset";
    case Op::data_end:
      return "DataEnd";
  }
  return "opcode 0x" + std::string(1, "0123456789abcdef"[op >> 4]) +
         std::string(1, "0123456789abcdef"[op & 15]);
}

void Encoder::string_map(const std::map<std::string, std::string>& m) {
  uint64_t bytes = 0;
  for (const auto& [k, v] : m) bytes += 8 + k.size() + v.size();
  u32(static_cast<uint32_t>(bytes));
  for (const auto& [k, v] : m) {
    str(k);
    str(v);
  }
}

void Cursor::fail(const std::string& why) const {
  throw BagError(std::string(what_) + " at offset " + std::to_string(offset()) + ": " + why,
                 offset());
}

void Cursor::fail_short(uint64_t len) const {
  fail("record too short (a field needs " + std::to_string(len) + " bytes, " +
       std::to_string(n_ - pos_) + " left)");
}

std::map<std::string, std::string> Cursor::string_map() {
  auto [p, n] = bytes32();
  Cursor inner(p, n, base_ + (p - p_), what_);
  std::map<std::string, std::string> m;
  while (inner.remaining() > 0) {
    std::string k = inner.str();
    std::string v = inner.str();
    m[std::move(k)] = std::move(v);
  }
  return m;
}

std::map<uint16_t, uint64_t> Cursor::u16_u64_map() {
  auto [p, n] = bytes32();
  Cursor inner(p, n, base_ + (p - p_), what_);
  std::map<uint16_t, uint64_t> m;
  while (inner.remaining() > 0) {
    const uint16_t k = inner.u16();
    m[k] = inner.u64();
  }
  return m;
}

HeaderRecord parse_header(Cursor c) {
  HeaderRecord h;
  h.profile = c.str();
  h.library = c.str();
  return h;
}

SchemaRecord parse_schema(Cursor c) {
  SchemaRecord s;
  s.id = c.u16();
  s.name = c.str();
  s.encoding = c.str();
  auto [p, n] = c.bytes32();
  s.data.assign(reinterpret_cast<const char*>(p), n);
  return s;
}

ChannelRecord parse_channel(Cursor c) {
  ChannelRecord ch;
  ch.id = c.u16();
  ch.schema_id = c.u16();
  ch.topic = c.str();
  ch.message_encoding = c.str();
  ch.metadata = c.string_map();
  return ch;
}

MessageHeader parse_message_header(Cursor& c) {
  MessageHeader m;
  m.channel_id = c.u16();
  m.sequence = c.u32();
  m.log_time = c.u64();
  m.publish_time = c.u64();
  return m;
}

ChunkHeader parse_chunk_header(Cursor& c) {
  ChunkHeader h;
  h.message_start_time = c.u64();
  h.message_end_time = c.u64();
  h.uncompressed_size = c.u64();
  h.uncompressed_crc = c.u32();
  h.compression = c.str();
  const uint64_t records_at = c.pos() + sizeof(uint64_t);
  auto [p, n] = c.bytes64();
  (void)p;
  h.records_size = n;
  h.records_pos = static_cast<std::size_t>(records_at);
  return h;
}

ChunkIndexRecord parse_chunk_index(Cursor c) {
  ChunkIndexRecord r;
  r.message_start_time = c.u64();
  r.message_end_time = c.u64();
  r.chunk_start_offset = c.u64();
  r.chunk_length = c.u64();
  r.message_index_offsets = c.u16_u64_map();
  r.message_index_length = c.u64();
  r.compression = c.str();
  r.compressed_size = c.u64();
  r.uncompressed_size = c.u64();
  return r;
}

StatisticsRecord parse_statistics(Cursor c) {
  StatisticsRecord s;
  s.message_count = c.u64();
  s.schema_count = c.u16();
  s.channel_count = c.u32();
  s.attachment_count = c.u32();
  s.metadata_count = c.u32();
  s.chunk_count = c.u32();
  s.message_start_time = c.u64();
  s.message_end_time = c.u64();
  s.channel_message_counts = c.u16_u64_map();
  return s;
}

MetadataRecord parse_metadata(Cursor c) {
  MetadataRecord m;
  m.name = c.str();
  m.values = c.string_map();
  return m;
}

MetadataIndexRecord parse_metadata_index(Cursor c) {
  MetadataIndexRecord m;
  m.offset = c.u64();
  m.length = c.u64();
  m.name = c.str();
  return m;
}

AttachmentIndexRecord parse_attachment_index(Cursor c) {
  AttachmentIndexRecord a;
  a.offset = c.u64();
  a.length = c.u64();
  a.log_time = c.u64();
  a.create_time = c.u64();
  a.data_size = c.u64();
  a.name = c.str();
  a.media_type = c.str();
  return a;
}

FooterRecord parse_footer(Cursor c) {
  FooterRecord f;
  f.summary_start = c.u64();
  f.summary_offset_start = c.u64();
  f.summary_crc = c.u32();
  return f;
}

void encode_schema(Encoder& e, uint16_t id, const Schema& s) {
  const std::size_t at = e.begin_record(Op::schema);
  e.u16(id);
  e.str(s.name);
  e.str(s.encoding);
  e.u32(static_cast<uint32_t>(s.data.size()));
  e.bytes(s.data.data(), s.data.size());
  e.end_record(at);
}

void encode_channel(Encoder& e, uint16_t id, uint16_t schema_id, const Channel& c) {
  const std::size_t at = e.begin_record(Op::channel);
  e.u16(id);
  e.u16(schema_id);
  e.str(c.topic);
  e.str(c.message_encoding);
  e.string_map(c.metadata);
  e.end_record(at);
}

void encode_metadata(Encoder& e, const std::string& name,
                     const std::map<std::string, std::string>& values) {
  const std::size_t at = e.begin_record(Op::metadata);
  e.str(name);
  e.string_map(values);
  e.end_record(at);
}

uint32_t crc32_update(uint32_t crc, const uint8_t* p, std::size_t n) {
  return static_cast<uint32_t>(::crc32_z(crc, p, n));
}

}  // namespace sbnav::recorder::mcap::detail
