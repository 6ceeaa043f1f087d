/// @file
/// Walking the records of an MCAP data section, with the checks of each record.

#include <algorithm>

#include "reader_impl.hpp"

namespace sbnav::recorder::mcap {

using namespace detail;

uint64_t McapReader::Impl::walk(uint64_t begin, uint64_t end, bool full, bool to_data_end) {
  ReadAhead ra(*src);
  uint64_t pos = begin;
  if (full && begin == header_end) {
    walk_state = WalkState{};
    walk_state.full = true;
    std::vector<uint8_t> head(static_cast<std::size_t>(header_end));
    src->read(0, head.data(), head.size());
    walk_state.crc = crc32_update(0, head.data(), head.size());
  }
  while (pos < end) {
    const auto [op, len] = record_header(pos, end);
    const uint64_t content_at = pos + kRecordHeaderSize;
    const uint64_t total = kRecordHeaderSize + len;
    if (op == static_cast<uint8_t>(Op::data_end)) {
      const uint8_t* p = ra.get(pos, static_cast<std::size_t>(total), end);
      Cursor c(p + kRecordHeaderSize, static_cast<std::size_t>(len), content_at, "DataEnd");
      const uint32_t declared = c.u32();
      if (full && declared != 0 && declared != walk_state.crc) {
        fail("data section CRC mismatch (DataEnd says " + std::to_string(declared) +
                 ", the data computes to " + std::to_string(walk_state.crc) + ")",
             pos);
      }
      walk_state.data_end_seen = true;
      walk_state.data_end_at = pos;
      return pos + total;
    }
    if (op == static_cast<uint8_t>(Op::footer)) fail("Footer before DataEnd", pos);
    const bool small = len <= (uint64_t{1} << 20);
    const uint8_t* whole = nullptr;  // the full record, when read
    auto read_whole = [&]() -> const uint8_t* {
      if (whole != nullptr) return whole;
      if (small) {
        whole = ra.get(pos, static_cast<std::size_t>(total), end);
      } else {
        whole = scratch.reserve(static_cast<std::size_t>(total));
        src->read(pos, scratch.data(), static_cast<std::size_t>(total));
      }
      return whole;
    };
    if (full) {
      read_whole();
      walk_state.crc = crc32_update(walk_state.crc, whole, static_cast<std::size_t>(total));
    }
    switch (static_cast<Op>(op)) {
      case Op::schema: {
        SchemaRecord s =
            parse_schema(Cursor(read_whole() + kRecordHeaderSize, static_cast<std::size_t>(len),
                                content_at, "Schema"));
        if (s.id != 0) schemas.emplace(s.id, std::move(s));
        break;
      }
      case Op::channel: {
        ChannelRecord ch =
            parse_channel(Cursor(read_whole() + kRecordHeaderSize, static_cast<std::size_t>(len),
                                 content_at, "Channel"));
        add_channel(std::move(ch), pos);
        break;
      }
      case Op::message: {
        const uint8_t* p = whole != nullptr
                               ? whole
                               : ra.get(pos,
                                        static_cast<std::size_t>(std::min<uint64_t>(
                                            total, kRecordHeaderSize + kMessageFixedSize)),
                                        end);
        Cursor c(p + kRecordHeaderSize, std::min<std::size_t>(kMessageFixedSize, len), content_at,
                 "Message");
        const MessageHeader m = parse_message_header(c);
        if (channel_records.count(m.channel_id) == 0) {
          fail("Message for unknown channel id " + std::to_string(m.channel_id), pos);
        }
        loose.push_back({m.log_time, pos, total});
        acc[m.channel_id].add(m.log_time);
        break;
      }
      case Op::chunk: {
        ChunkRef r;
        r.offset = pos;
        r.length = total;
        const uint8_t* p = whole;
        if (p == nullptr)
          p = ra.get(pos, static_cast<std::size_t>(std::min<uint64_t>(total, 4096)), end);
        Cursor c(p + kRecordHeaderSize,
                 static_cast<std::size_t>(
                     whole != nullptr ? len : std::min<uint64_t>(len, 4096 - kRecordHeaderSize)),
                 content_at, "Chunk");
        ChunkHeader h = parse_chunk_header_prefix(c, len, pos);
        r.start_time = h.message_start_time;
        r.end_time = h.message_end_time;
        r.compression = h.compression;
        r.compressed_size = h.records_size;
        r.uncompressed_size = h.uncompressed_size;
        chunks.push_back(r);
        // The index of a found chunk is not known: scan its messages now.
        Slot slot;
        if (whole != nullptr) {
          decode_chunk(chunks.back(), whole, static_cast<std::size_t>(total), slot, true);
        } else {
          load_chunk(chunks.back(), slot, true);
        }
        break;
      }
      case Op::attachment: {
        ++summary.attachment_count;
        if (full)
          check_attachment(whole + kRecordHeaderSize, static_cast<std::size_t>(len), content_at);
        break;
      }
      case Op::metadata: {
        MetadataRecord m =
            parse_metadata(Cursor(read_whole() + kRecordHeaderSize, static_cast<std::size_t>(len),
                                  content_at, "Metadata"));
        metadata.push_back(std::move(m));
        break;
      }
      case Op::header:
        fail("second Header record", pos);
      default:
        break;  // MessageIndex (rebuilt from chunks), summary records, unknown ones
    }
    pos += total;
  }
  if (to_data_end) {
    fail(
        "the data section ends without a DataEnd record (the bag was not closed: "
        "truncated or crashed; `recover` rebuilds it)",
        pos);
  }
  return pos;
}

ChunkHeader McapReader::Impl::parse_chunk_header_prefix(Cursor& c, uint64_t len, uint64_t pos) const {
  ChunkHeader h;
  h.message_start_time = c.u64();
  h.message_end_time = c.u64();
  h.uncompressed_size = c.u64();
  h.uncompressed_crc = c.u32();
  h.compression = c.str();
  h.records_size = c.u64();
  h.records_pos = c.pos();
  if (h.records_size > len - h.records_pos) {
    fail("Chunk records (" + std::to_string(h.records_size) + " bytes) overrun the record", pos);
  }
  return h;
}

void McapReader::Impl::add_channel(ChannelRecord ch, uint64_t pos) {
  channel_offsets.emplace(ch.id, pos);
  channel_records.emplace(ch.id, std::move(ch));
}

void McapReader::Impl::check_schemas() const {
  for (const auto& [id, c] : channel_records) {
    if (c.schema_id != 0 && schemas.count(c.schema_id) == 0) {
      const auto it = channel_offsets.find(id);
      fail("Channel " + std::to_string(id) + " references schema id " +
               std::to_string(c.schema_id) + ", which the file never defines",
           it != channel_offsets.end() ? it->second : header_end);
    }
  }
}

void McapReader::Impl::check_attachment(const uint8_t* p, std::size_t n, uint64_t content_at) const {
  Cursor c(p, n, content_at, "Attachment");
  c.u64();
  c.u64();
  c.str_view();
  c.str_view();
  c.bytes64();
  const std::size_t covered = c.pos();
  const uint32_t crc = c.u32();
  if (crc != 0 && crc != crc32_update(0, p, covered)) {
    fail("Attachment CRC mismatch", content_at - kRecordHeaderSize);
  }
}

}  // namespace sbnav::recorder::mcap
