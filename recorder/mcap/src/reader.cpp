// The MCAP reader. Opening uses the summary section when the footer, the summary CRC and the
// chunk indexes are sound (then only the gaps between indexed chunks are walked, which for
// sbnav's bags holds a few Schema, Channel and Metadata records); otherwise it scans the
// data section linearly, decompressing every chunk. Damage in the data section is always a
// BagError with the byte offset; damage in the summary only costs the scan.
#include <algorithm>
#include <limits>
#include <optional>
#include <queue>
#include <set>

#include "compression.hpp"
#include "io.hpp"
#include "records.hpp"
#include "sbnav/bag/mcap.hpp"

namespace sbnav::bag {
namespace {

using namespace mcap;

std::string at(uint64_t offset) { return " at offset " + std::to_string(offset); }

struct ChunkRef {
  uint64_t offset = 0;
  uint64_t length = 0;  // whole record
  uint64_t start_time = 0;
  uint64_t end_time = 0;
  std::string compression;
  uint64_t compressed_size = 0;
  uint64_t uncompressed_size = 0;
  uint64_t index_length = 0;                   // message index records after the chunk
  std::map<uint16_t, uint64_t> index_offsets;  // empty: not indexed
  bool from_index = false;                     // from a ChunkIndex record (else found)
};

struct LooseRef {
  uint64_t log_time;
  uint64_t offset;  // of the Message record
  uint64_t length;  // whole record
};

struct ChannelAcc {
  uint64_t count = 0;
  uint64_t first = std::numeric_limits<uint64_t>::max();
  uint64_t last = 0;
  void add(uint64_t t) {
    ++count;
    first = std::min(first, t);
    last = std::max(last, t);
  }
};

// A message of a decompressed chunk, ready to hand over.
struct Entry {
  uint64_t log_time;
  uint64_t publish_time;
  std::size_t data_pos;
  std::size_t size;
  std::size_t record_pos;
  uint32_t sequence;
  uint16_t channel;
};

struct Slot {
  ByteBlock buf;
  std::vector<Entry> entries;
  std::size_t next = 0;
  uint64_t chunk_offset = 0;
};

}  // namespace

struct McapReader::Impl {
  std::unique_ptr<Source> src;
  ReaderOptions options;
  FileSummary summary;
  uint64_t header_end = 0;
  std::map<uint16_t, SchemaRecord> schemas;
  std::map<uint16_t, ChannelRecord> channel_records;
  std::map<uint16_t, ChannelAcc> acc;
  std::vector<MetadataRecord> metadata;
  std::vector<ChunkRef> chunks;  // file order
  std::vector<LooseRef> loose;   // file order
  Decompressor decompressor;
  ByteBlock scratch;  // records read whole (chunks, message indexes)
  std::optional<StatisticsRecord> statistics;

  const std::string& name() const { return src->name(); }

  [[noreturn]] void fail(const std::string& what, uint64_t offset) const {
    throw BagError(name() + ": " + what + at(offset), offset);
  }

  // ---- opening ----------------------------------------------------------------------------

  void open() {
    const uint64_t size = src->size();
    summary.file_size_bytes = size;
    if (size == 0) throw BagError(name() + ": empty file (0 bytes), not an MCAP bag", 0);
    uint8_t magic[kMagicSize];
    if (size < kMagicSize) {
      throw BagError(
          name() + ": not an MCAP bag (" + std::to_string(size) + " bytes, shorter than the magic)",
          0);
    }
    src->read(0, magic, kMagicSize);
    if (std::memcmp(magic, kMagic, kMagicSize) != 0) {
      throw BagError(name() + ": not an MCAP bag (wrong magic at offset 0)", 0);
    }
    const auto [op, len] = record_header(kMagicSize, size);
    if (op != static_cast<uint8_t>(Op::header)) {
      fail("expected a Header record, found " + op_name(op), kMagicSize);
    }
    std::vector<uint8_t> content(static_cast<std::size_t>(len));
    src->read(kMagicSize + kRecordHeaderSize, content.data(), content.size());
    const HeaderRecord h = parse_header(
        Cursor(content.data(), content.size(), kMagicSize + kRecordHeaderSize, "Header"));
    summary.profile = h.profile;
    summary.library = h.library;
    header_end = kMagicSize + kRecordHeaderSize + len;

    std::string reason = try_summary();
    if (reason.empty()) {
      summary.summary_used = true;
      setup_indexed();
    } else {
      reset_content();
      summary.scan_reason = reason;
      walk(header_end, size, /*full=*/true, /*to_data_end=*/true);
      finish_linear();
    }
    check_schemas();
  }

  void reset_content() {
    schemas.clear();
    channel_records.clear();
    channel_offsets.clear();
    acc.clear();
    summary.attachment_count = 0;
    metadata.clear();
    chunks.clear();
    loose.clear();
    statistics.reset();
  }

  // Opcode and content length of the record at `offset`, checked against `limit`.
  std::pair<uint8_t, uint64_t> record_header(uint64_t offset, uint64_t limit) const {
    if (offset > limit || limit - offset < kRecordHeaderSize) {
      fail("truncated record header (" + std::to_string(limit - std::min(offset, limit)) +
               " of 9 bytes before the end at " + std::to_string(limit) + ")",
           offset);
    }
    uint8_t h[kRecordHeaderSize];
    src->read(offset, h, sizeof h);
    uint64_t len = 0;
    std::memcpy(&len, h + 1, sizeof len);
    if (len > limit - offset - kRecordHeaderSize) {
      fail(op_name(h[0]) + " record claims " + std::to_string(len) + " bytes but only " +
               std::to_string(limit - offset - kRecordHeaderSize) +
               " remain: the bag is truncated or corrupt (`recover` keeps what is complete)",
           offset);
    }
    return {h[0], len};
  }

  // Returns why the summary cannot be used, or "" after loading it.
  std::string try_summary() {
    const uint64_t size = src->size();
    const uint64_t min_size = header_end + kFooterRecordSize + kMagicSize;
    if (size < min_size) {
      return "no footer: the file ends at offset " + std::to_string(size) +
             " before a Footer could fit (truncated, or not closed)";
    }
    uint8_t tail[kFooterRecordSize + kMagicSize];
    const uint64_t footer_offset = size - sizeof tail;
    src->read(footer_offset, tail, sizeof tail);
    if (std::memcmp(tail + kFooterRecordSize, kMagic, kMagicSize) != 0) {
      return "no closing magic at offset " + std::to_string(size - kMagicSize) +
             " (truncated, or not closed)";
    }
    uint64_t footer_len = 0;
    std::memcpy(&footer_len, tail + 1, 8);
    if (tail[0] != static_cast<uint8_t>(Op::footer) || footer_len != kFooterContentSize) {
      return "no Footer record at offset " + std::to_string(footer_offset);
    }
    const FooterRecord f = parse_footer(Cursor(tail + kRecordHeaderSize, kFooterContentSize,
                                               footer_offset + kRecordHeaderSize, "Footer"));
    if (f.summary_start == 0) return "no summary section (Footer.summary_start = 0)";
    if (f.summary_start < header_end || f.summary_start > footer_offset ||
        (f.summary_offset_start != 0 &&
         (f.summary_offset_start < f.summary_start || f.summary_offset_start > footer_offset))) {
      return "Footer at offset " + std::to_string(footer_offset) +
             " points outside the file (summary_start " + std::to_string(f.summary_start) +
             ", summary_offset_start " + std::to_string(f.summary_offset_start) + ")";
    }
    const uint64_t summary_len = footer_offset - f.summary_start;
    std::vector<uint8_t> bytes(static_cast<std::size_t>(summary_len) + kRecordHeaderSize + 16);
    src->read(f.summary_start, bytes.data(), bytes.size());
    if (f.summary_crc != 0) {
      const uint32_t crc = crc32_update(0, bytes.data(), bytes.size());
      if (crc != f.summary_crc) {
        return "summary CRC mismatch (footer " + std::to_string(f.summary_crc) + ", computed " +
               std::to_string(crc) + ") for the summary at offset " +
               std::to_string(f.summary_start);
      }
    }
    const uint64_t records_end =
        f.summary_offset_start != 0 ? f.summary_offset_start : footer_offset;
    std::vector<ChunkIndexRecord> indexes;
    uint64_t pos = f.summary_start;
    try {
      while (pos < records_end) {
        const std::size_t rel = static_cast<std::size_t>(pos - f.summary_start);
        if (records_end - pos < kRecordHeaderSize) {
          fail("truncated record header in the summary", pos);
        }
        const uint8_t op = bytes[rel];
        uint64_t len = 0;
        std::memcpy(&len, bytes.data() + rel + 1, 8);
        if (len > records_end - pos - kRecordHeaderSize) {
          fail("summary " + op_name(op) + " record overruns the summary", pos);
        }
        Cursor c(bytes.data() + rel + kRecordHeaderSize, static_cast<std::size_t>(len),
                 pos + kRecordHeaderSize, "summary record");
        switch (static_cast<Op>(op)) {
          case Op::schema: {
            SchemaRecord s = parse_schema(c);
            if (s.id != 0) schemas.emplace(s.id, std::move(s));
            break;
          }
          case Op::channel: {
            ChannelRecord ch = parse_channel(c);
            channel_records.emplace(ch.id, std::move(ch));
            break;
          }
          case Op::statistics:
            statistics = parse_statistics(c);
            break;
          case Op::chunk_index:
            indexes.push_back(parse_chunk_index(c));
            break;
          case Op::metadata_index:
          case Op::summary_offset:
          default:
            break;
        }
        pos += kRecordHeaderSize + len;
      }
    } catch (const BagError& e) {
      reset_content();
      return std::string("damaged summary: ") + e.what();
    }
    // Chunk indexes must describe disjoint chunks inside the data section.
    std::sort(indexes.begin(), indexes.end(), [](const auto& a, const auto& b) {
      return a.chunk_start_offset < b.chunk_start_offset;
    });
    uint64_t prev_end = header_end;
    for (const ChunkIndexRecord& ci : indexes) {
      const uint64_t end = ci.chunk_start_offset + ci.chunk_length;
      if (ci.chunk_start_offset < prev_end || ci.chunk_length < kRecordHeaderSize ||
          end < ci.chunk_start_offset || end > f.summary_start ||
          ci.message_index_length > f.summary_start - end ||
          ci.message_start_time > ci.message_end_time) {
        reset_content();
        return "ChunkIndex for the chunk at offset " + std::to_string(ci.chunk_start_offset) +
               " is inconsistent with the file layout";
      }
      for (const auto& [ch, off] : ci.message_index_offsets) {
        if (off < end || off >= end + ci.message_index_length) {
          reset_content();
          return "ChunkIndex for the chunk at offset " + std::to_string(ci.chunk_start_offset) +
                 " has a message index outside it";
        }
      }
      prev_end = end + ci.message_index_length;
      ChunkRef r;
      r.offset = ci.chunk_start_offset;
      r.length = ci.chunk_length;
      r.start_time = ci.message_start_time;
      r.end_time = ci.message_end_time;
      r.compression = ci.compression;
      r.compressed_size = ci.compressed_size;
      r.uncompressed_size = ci.uncompressed_size;
      r.index_length = ci.message_index_length;
      r.index_offsets = ci.message_index_offsets;
      r.from_index = true;
      chunks.push_back(std::move(r));
    }
    data_end_limit = f.summary_start;
    return "";
  }

  uint64_t data_end_limit = 0;

  // ---- walking the data section -----------------------------------------------------------

  struct WalkState {
    bool full = false;
    uint32_t crc = 0;
    bool data_end_seen = false;
    uint64_t data_end_at = 0;
  };
  WalkState walk_state;

  // Walks the records in [begin, end). full: reads every byte (CRC of the data section,
  // every chunk decompressed and checked); otherwise only what the index does not give.
  // Returns the offset after the last record walked.
  uint64_t walk(uint64_t begin, uint64_t end, bool full, bool to_data_end) {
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

  // Parses a chunk header of which only a prefix may be in `c`; checks it against `len`.
  ChunkHeader parse_chunk_header_prefix(Cursor& c, uint64_t len, uint64_t pos) const {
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

  // Schemas may follow in a chunk or the summary; check_schemas() runs after opening.
  void add_channel(ChannelRecord ch, uint64_t pos) {
    channel_offsets.emplace(ch.id, pos);
    channel_records.emplace(ch.id, std::move(ch));
  }
  std::map<uint16_t, uint64_t> channel_offsets;

  void check_schemas() const {
    for (const auto& [id, c] : channel_records) {
      if (c.schema_id != 0 && schemas.count(c.schema_id) == 0) {
        const auto it = channel_offsets.find(id);
        fail("Channel " + std::to_string(id) + " references schema id " +
                 std::to_string(c.schema_id) + ", which the file never defines",
             it != channel_offsets.end() ? it->second : header_end);
      }
    }
  }

  void check_attachment(const uint8_t* p, std::size_t n, uint64_t content_at) const {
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

  // ---- chunks -----------------------------------------------------------------------------

  // Reads, checks and decompresses a chunk into `slot` (entries sorted by log time).
  void load_chunk(const ChunkRef& r, Slot& slot, bool learn) {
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

  void decode_chunk(const ChunkRef& r, const uint8_t* p, std::size_t total, Slot& slot,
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

  // ---- the indexed path -------------------------------------------------------------------

  void setup_indexed() {
    // Walk the gaps between indexed chunks (and their message indexes).
    std::vector<ChunkRef> indexed = chunks;
    chunks.clear();
    uint64_t pos = header_end;
    auto walk_gap = [&](uint64_t end) {
      if (pos < end) walk(pos, end, false, false);
      if (walk_state.data_end_seen) {
        fail("DataEnd record before the last indexed chunk", walk_state.data_end_at);
      }
    };
    for (const ChunkRef& r : indexed) {
      walk_gap(r.offset);
      chunks.push_back(r);
      pos = r.offset + r.length + r.index_length;
    }
    walk(pos, data_end_limit, false, false);
    std::sort(chunks.begin(), chunks.end(),
              [](const ChunkRef& a, const ChunkRef& b) { return a.offset < b.offset; });

    // Channels only defined inside chunks: decompress the chunks that may hold them.
    std::set<uint16_t> missing;
    if (statistics) {
      for (const auto& [ch, n] : statistics->channel_message_counts) {
        if (n > 0 && channel_records.count(ch) == 0) missing.insert(ch);
      }
    }
    for (const ChunkRef& r : chunks) {
      for (const auto& [ch, off] : r.index_offsets) {
        if (channel_records.count(ch) == 0) missing.insert(ch);
      }
    }
    if (!missing.empty()) {
      Slot slot;
      for (const ChunkRef& r : chunks) {
        if (!r.from_index) continue;
        load_chunk(r, slot, false);
        bool all = true;
        for (uint16_t ch : missing) all = all && channel_records.count(ch) > 0;
        if (all) break;
      }
      for (uint16_t ch : missing) {
        if (channel_records.count(ch) == 0) {
          fail("messages of channel id " + std::to_string(ch) +
                   " are indexed but the channel is never defined",
               header_end);
        }
      }
    }

    // Per-channel counts and first/last log times.
    std::map<uint16_t, uint64_t> counts;
    for (const ChunkRef& r : chunks) {
      if (!r.from_index) continue;
      if (r.index_offsets.empty()) {
        if (r.uncompressed_size > 0) {  // no message index: count by decompressing
          Slot slot;
          load_chunk(r, slot, true);
        }
        continue;
      }
      if (!statistics) {
        for (const auto& [ch, off] : r.index_offsets) {
          counts[ch] += read_message_index(r, ch, off, nullptr);
        }
      }
    }
    // acc so far holds loose messages and chunks without an index; add the indexed ones.
    std::map<uint16_t, std::vector<const ChunkRef*>> by_channel;
    for (const ChunkRef& r : chunks) {
      for (const auto& [ch, off] : r.index_offsets) by_channel[ch].push_back(&r);
    }
    for (auto& [ch, list] : by_channel) {
      ChannelAcc& a = acc[ch];
      std::sort(list.begin(), list.end(),
                [](const ChunkRef* x, const ChunkRef* y) { return x->start_time < y->start_time; });
      std::vector<uint64_t> times;
      for (const ChunkRef* r : list) {
        if (r->start_time >= a.first) break;
        read_message_index(*r, ch, r->index_offsets.at(ch), &times);
        for (uint64_t t : times) a.first = std::min(a.first, t);
      }
      std::sort(list.begin(), list.end(),
                [](const ChunkRef* x, const ChunkRef* y) { return x->end_time > y->end_time; });
      for (const ChunkRef* r : list) {
        if (r->end_time <= a.last && a.last != 0) break;
        read_message_index(*r, ch, r->index_offsets.at(ch), &times);
        for (uint64_t t : times) a.last = std::max(a.last, t);
      }
    }
    if (statistics) {
      for (auto& [ch, a] : acc) a.count = 0;
      for (const auto& [ch, n] : statistics->channel_message_counts) acc[ch].count = n;
    } else {
      for (const auto& [ch, n] : counts) acc[ch].count += n;
    }
    fill_summary();
    if (statistics) {
      summary.message_count = statistics->message_count;
      summary.message_start_time_ns = statistics->message_start_time;
      summary.message_end_time_ns = statistics->message_end_time;
    }
  }

  // Reads one MessageIndex record; returns its entry count, and the times if asked.
  uint64_t read_message_index(const ChunkRef& r, uint16_t ch, uint64_t off,
                              std::vector<uint64_t>* times) {
    const uint64_t limit = r.offset + r.length + r.index_length;
    const auto [op, len] = record_header(off, limit);
    if (op != static_cast<uint8_t>(Op::message_index)) {
      fail("expected a MessageIndex record (the chunk index points here), found " + op_name(op),
           off);
    }
    const std::size_t want =
        times != nullptr ? static_cast<std::size_t>(len) : std::min<std::size_t>(6, len);
    uint8_t* p = scratch.reserve(std::max<std::size_t>(want, 1));
    src->read(off + kRecordHeaderSize, p, want);
    Cursor c(p, want, off + kRecordHeaderSize, "MessageIndex");
    if (c.u16() != ch) fail("MessageIndex for another channel than its ChunkIndex says", off);
    const uint32_t bytes = c.u32();
    if (bytes % 16 != 0 || bytes > len - 6) fail("malformed MessageIndex", off);
    if (times != nullptr) {
      times->clear();
      for (uint32_t i = 0; i < bytes / 16; ++i) {
        const uint64_t t = c.u64();
        c.u64();
        times->push_back(t);
      }
    }
    return bytes / 16;
  }

  void finish_linear() {
    fill_summary();
    uint64_t n = 0;
    uint64_t first = std::numeric_limits<uint64_t>::max();
    uint64_t last = 0;
    for (const auto& [ch, a] : acc) {
      n += a.count;
      if (a.count > 0) {
        first = std::min(first, a.first);
        last = std::max(last, a.last);
      }
    }
    summary.message_count = n;
    summary.message_start_time_ns = n > 0 ? first : 0;
    summary.message_end_time_ns = n > 0 ? last : 0;
  }

  void fill_summary() {
    summary.schema_count = schemas.size();
    summary.channel_count = channel_records.size();
    summary.metadata_count = metadata.size();
    summary.messages_outside_chunks = loose.size();
    summary.chunks.clear();
    for (const ChunkRef& r : chunks) {
      ChunkInfo ci;
      ci.offset = r.offset;
      ci.length = r.length;
      ci.message_start_time_ns = r.start_time;
      ci.message_end_time_ns = r.end_time;
      ci.compression = r.compression;
      ci.compressed_size = r.compressed_size;
      ci.uncompressed_size = r.uncompressed_size;
      summary.chunks.push_back(std::move(ci));
    }
    uint64_t n = 0;
    uint64_t first = std::numeric_limits<uint64_t>::max();
    uint64_t last = 0;
    for (const auto& [ch, a] : acc) {
      n += a.count;
      if (a.count > 0 && a.first != std::numeric_limits<uint64_t>::max()) {
        first = std::min(first, a.first);
        last = std::max(last, a.last);
      }
    }
    summary.message_count = n;
    summary.message_start_time_ns =
        n > 0 && first != std::numeric_limits<uint64_t>::max() ? first : 0;
    summary.message_end_time_ns = n > 0 ? last : 0;
  }

  // ---- reading ----------------------------------------------------------------------------

  void read(const std::function<bool(const MessageView&)>& on_message) {
    std::vector<const ChunkRef*> order;
    order.reserve(chunks.size());
    for (const ChunkRef& r : chunks) order.push_back(&r);
    std::stable_sort(order.begin(), order.end(), [](const ChunkRef* a, const ChunkRef* b) {
      return a->start_time < b->start_time;
    });
    std::vector<LooseRef> loose_sorted = loose;
    std::stable_sort(loose_sorted.begin(), loose_sorted.end(),
                     [](const LooseRef& a, const LooseRef& b) { return a.log_time < b.log_time; });

    std::vector<std::unique_ptr<Slot>> slots;
    std::vector<std::size_t> free_slots;
    auto key_less = [&](std::size_t a, std::size_t b) {  // heap order: greater = later
      const Slot& x = *slots[a];
      const Slot& y = *slots[b];
      const Entry& ex = x.entries[x.next];
      const Entry& ey = y.entries[y.next];
      if (ex.log_time != ey.log_time) return ex.log_time > ey.log_time;
      if (x.chunk_offset != y.chunk_offset) return x.chunk_offset > y.chunk_offset;
      return ex.record_pos > ey.record_pos;
    };
    std::priority_queue<std::size_t, std::vector<std::size_t>, decltype(key_less)> heap(key_less);
    std::size_t next_chunk = 0;
    std::size_t li = 0;
    std::vector<uint8_t> loose_buf;

    for (;;) {
      // The earliest message waiting; no sentinel time: a message may be logged at 2^64 - 1
      // (with UINT64_MAX for "none", such a message ended the read and was silently lost).
      bool waiting = false;
      uint64_t t_min = 0;
      if (!heap.empty()) {
        const Slot& s = *slots[heap.top()];
        t_min = s.entries[s.next].log_time;
        waiting = true;
      }
      if (li < loose_sorted.size()) {
        t_min = waiting ? std::min(t_min, loose_sorted[li].log_time) : loose_sorted[li].log_time;
        waiting = true;
      }
      if (next_chunk < order.size() && (!waiting || order[next_chunk]->start_time <= t_min)) {
        std::size_t id;
        if (!free_slots.empty()) {
          id = free_slots.back();
          free_slots.pop_back();
        } else {
          id = slots.size();
          slots.push_back(std::make_unique<Slot>());
        }
        load_chunk(*order[next_chunk++], *slots[id], false);
        if (slots[id]->entries.empty()) {
          free_slots.push_back(id);
        } else {
          heap.push(id);
        }
        continue;
      }
      if (!waiting) break;
      bool take_loose = false;
      if (li < loose_sorted.size()) {
        if (heap.empty()) {
          take_loose = true;
        } else {
          const Slot& s = *slots[heap.top()];
          const Entry& e = s.entries[s.next];
          const LooseRef& l = loose_sorted[li];
          take_loose =
              l.log_time < e.log_time || (l.log_time == e.log_time && l.offset < s.chunk_offset);
        }
      }
      MessageView v;
      if (take_loose) {
        const LooseRef& l = loose_sorted[li++];
        loose_buf.resize(static_cast<std::size_t>(l.length));
        src->read(l.offset, loose_buf.data(), loose_buf.size());
        Cursor c(loose_buf.data() + kRecordHeaderSize, loose_buf.size() - kRecordHeaderSize,
                 l.offset + kRecordHeaderSize, "Message");
        const MessageHeader m = parse_message_header(c);
        auto [p, n] = c.rest();
        v.channel = m.channel_id;
        v.sequence = m.sequence;
        v.log_time_ns = m.log_time;
        v.publish_time_ns = m.publish_time;
        v.data = p;
        v.size = n;
        if (!on_message(v)) return;
        continue;
      }
      const std::size_t id = heap.top();
      heap.pop();
      Slot& s = *slots[id];
      const Entry& e = s.entries[s.next++];
      v.channel = e.channel;
      v.sequence = e.sequence;
      v.log_time_ns = e.log_time;
      v.publish_time_ns = e.publish_time;
      v.data = s.buf.data() + e.data_pos;
      v.size = e.size;
      const bool more = on_message(v);
      if (s.next < s.entries.size()) {
        heap.push(id);
      } else {
        free_slots.push_back(id);
      }
      if (!more) return;
    }
  }

  // ---- verify -----------------------------------------------------------------------------

  void verify() {
    Impl fresh;
    fresh.src = memory_alias();
    fresh.options = options;
    fresh.header_end = header_end;
    fresh.summary.file_size_bytes = summary.file_size_bytes;
    fresh.walk(header_end, src->size(), true, true);
    fresh.finish_linear();
    if (!summary.summary_used) return;
    auto mismatch = [&](const std::string& what, uint64_t a, uint64_t b) {
      throw BagError(name() + ": the summary disagrees with the data: " + what + " " +
                     std::to_string(a) + " in the summary, " + std::to_string(b) + " in the data");
    };
    if (summary.message_count != fresh.summary.message_count) {
      mismatch("message count", summary.message_count, fresh.summary.message_count);
    }
    if (summary.chunks.size() != fresh.summary.chunks.size()) {
      mismatch("chunk count", summary.chunks.size(), fresh.summary.chunks.size());
    }
    for (const auto& [ch, a] : acc) {
      const auto it = fresh.acc.find(ch);
      const uint64_t n = it == fresh.acc.end() ? 0 : it->second.count;
      if (a.count != n) mismatch("channel " + std::to_string(ch) + " message count", a.count, n);
    }
  }

  // A second Source over the same bytes (verify walks with its own state).
  std::unique_ptr<Source> memory_alias() const;
};

namespace {
class AliasSource final : public mcap::Source {
 public:
  explicit AliasSource(const mcap::Source& s) : s_(s) {}
  uint64_t size() const override { return s_.size(); }
  void read(uint64_t offset, void* dst, std::size_t n) const override { s_.read(offset, dst, n); }
  const uint8_t* view(uint64_t offset, std::size_t n) const override { return s_.view(offset, n); }
  const std::string& name() const override { return s_.name(); }

 private:
  const mcap::Source& s_;
};
}  // namespace

std::unique_ptr<mcap::Source> McapReader::Impl::memory_alias() const {
  return std::make_unique<AliasSource>(*src);
}

McapReader::McapReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
McapReader::~McapReader() = default;

std::unique_ptr<McapReader> McapReader::open(const std::string& path,
                                             const ReaderOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->src = mcap::open_file_source(path);
  impl->options = options;
  impl->open();
  return std::unique_ptr<McapReader>(new McapReader(std::move(impl)));
}

std::unique_ptr<McapReader> McapReader::open_memory(const uint8_t* data, std::size_t size,
                                                    const ReaderOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->src = mcap::memory_source(data, size);
  impl->options = options;
  impl->open();
  return std::unique_ptr<McapReader>(new McapReader(std::move(impl)));
}

std::vector<ChannelStats> McapReader::channels() const {
  std::vector<ChannelStats> out;
  for (const auto& [id, c] : impl_->channel_records) {
    ChannelStats s;
    s.id = id;
    s.channel.topic = c.topic;
    s.channel.message_encoding = c.message_encoding;
    s.channel.metadata = c.metadata;
    if (c.schema_id != 0) {
      const auto it = impl_->schemas.find(c.schema_id);
      if (it != impl_->schemas.end()) {
        s.channel.schema = Schema{it->second.name, it->second.encoding, it->second.data};
      }
    }
    const auto a = impl_->acc.find(id);
    if (a != impl_->acc.end() && a->second.count > 0) {
      s.message_count = a->second.count;
      if (a->second.first != std::numeric_limits<uint64_t>::max()) {
        s.first_log_time_ns = a->second.first;
        s.last_log_time_ns = a->second.last;
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::map<std::string, std::map<std::string, std::string>> McapReader::metadata() const {
  std::map<std::string, std::map<std::string, std::string>> out;
  for (const MetadataRecord& m : impl_->metadata) {
    auto& dst = out[m.name];
    for (const auto& [k, v] : m.values) dst[k] = v;
  }
  return out;
}

void McapReader::read(const std::function<bool(const MessageView&)>& on_message) {
  impl_->read(on_message);
}

const FileSummary& McapReader::summary() const { return impl_->summary; }

void McapReader::verify() { impl_->verify(); }

std::unique_ptr<Reader> open_mcap_reader(const std::string& path) { return McapReader::open(path); }

}  // namespace sbnav::bag
