/// @file
/// Reading, checking and decompressing one MCAP chunk into its messages, sorted by log time.

#include <algorithm>

#include "reader_impl.hpp"

namespace sbnav::recorder::mcap {

using namespace detail;

void McapReader::Impl::load_chunk(const ChunkRef& r, Slot& slot, bool learn) {
  if (r.length > (uint64_t{1} << 40)) fail("implausible Chunk length", r.offset);
  const auto total = static_cast<std::size_t>(r.length);
  if (const uint8_t* p = src->view(r.offset, total)) {
    decode_chunk(r, p, total, slot, learn);
    return;
  }
  uint8_t* p = scratch.reserve(total);
  src->read(r.offset, p, total);
  decode_chunk(r, p, total, slot, learn);
}

void McapReader::Impl::decode_chunk(const ChunkRef& r, const uint8_t* p, std::size_t total, Slot& slot,
                                    bool learn) {
  if (total < kRecordHeaderSize || p[0] != static_cast<uint8_t>(Op::chunk)) {
    fail("expected a Chunk record (the chunk index points here)", r.offset);
  }
  uint64_t len = 0;
  std::memcpy(&len, p + 1, 8);
  if (len != total - kRecordHeaderSize) {
    fail("Chunk length " + std::to_string(len) + " disagrees with its index", r.offset);
  }
  Cursor c(p + kRecordHeaderSize, static_cast<std::size_t>(len), r.offset + kRecordHeaderSize,
           "Chunk");
  const ChunkHeader h = parse_chunk_header_prefix(c, len, r.offset);
  if (r.from_index &&
      (h.compression != r.compression || h.records_size != r.compressed_size ||
       h.uncompressed_size != r.uncompressed_size || h.message_start_time != r.start_time ||
       h.message_end_time != r.end_time)) {
    fail("Chunk header disagrees with its ChunkIndex", r.offset);
  }
  if (h.uncompressed_size > options.max_chunk_bytes) {
    fail("Chunk claims " + std::to_string(h.uncompressed_size) +
             " uncompressed bytes, more than the reader's limit of " +
             std::to_string(options.max_chunk_bytes),
         r.offset);
  }
  const uint8_t* records = p + kRecordHeaderSize + h.records_pos;
  decompressor.decompress(h.compression, records, static_cast<std::size_t>(h.records_size),
                          h.uncompressed_size, slot.buf, r.offset);
  const uint8_t* u = slot.buf.data();
  const std::size_t n = slot.buf.size();
  if (h.uncompressed_crc != 0) {
    const uint32_t crc = crc32_update(0, u, n);
    if (crc != h.uncompressed_crc) {
      fail("Chunk CRC mismatch (declared " + std::to_string(h.uncompressed_crc) + ", computed " +
               std::to_string(crc) + "): the chunk's data is corrupt",
           r.offset);
    }
  }
  slot.entries.clear();
  slot.next = 0;
  slot.chunk_offset = r.offset;
  std::size_t pos = 0;
  while (pos < n) {
    if (n - pos < kRecordHeaderSize) {
      fail("truncated record inside the chunk (at " + std::to_string(pos) +
               " of its uncompressed records)",
           r.offset);
    }
    const uint8_t op = u[pos];
    uint64_t rlen = 0;
    std::memcpy(&rlen, u + pos + 1, 8);
    if (rlen > n - pos - kRecordHeaderSize) {
      fail(op_name(op) + " record inside the chunk (at " + std::to_string(pos) +
               " of its uncompressed records) overruns the chunk",
           r.offset);
    }
    Cursor rc(u + pos + kRecordHeaderSize, static_cast<std::size_t>(rlen), r.offset,
              "record in Chunk");
    switch (static_cast<Op>(op)) {
      case Op::message: {
        const MessageHeader m = parse_message_header(rc);
        if (channel_records.count(m.channel_id) == 0) {
          fail("Message (at " + std::to_string(pos) +
                   " of the chunk's records) for unknown channel id " +
                   std::to_string(m.channel_id),
               r.offset);
        }
        if (m.log_time < h.message_start_time || m.log_time > h.message_end_time) {
          fail("Message log time " + std::to_string(m.log_time) +
                   " outside the chunk's declared range [" +
                   std::to_string(h.message_start_time) + ", " +
                   std::to_string(h.message_end_time) + "]",
               r.offset);
        }
        const std::size_t data_pos = pos + kRecordHeaderSize + kMessageFixedSize;
        slot.entries.push_back({m.log_time, m.publish_time, data_pos,
                                static_cast<std::size_t>(rlen) - kMessageFixedSize, pos,
                                m.sequence, m.channel_id});
        if (learn) acc[m.channel_id].add(m.log_time);
        break;
      }
      case Op::schema: {
        SchemaRecord s = parse_schema(rc);
        if (s.id != 0) schemas.emplace(s.id, std::move(s));
        break;
      }
      case Op::channel:
        add_channel(parse_channel(rc), r.offset);
        break;
      default:
        break;
    }
    pos += kRecordHeaderSize + static_cast<std::size_t>(rlen);
  }
  std::stable_sort(slot.entries.begin(), slot.entries.end(),
                   [](const Entry& a, const Entry& b) { return a.log_time < b.log_time; });
}

}  // namespace sbnav::recorder::mcap
