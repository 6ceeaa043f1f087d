/// @file
/// Opening an MCAP bag: header, footer, summary section and chunk indexes, or a linear scan.
///
/// Opening uses the summary section when the footer, the summary CRC and the
/// chunk indexes are sound (then only the gaps between indexed chunks are walked, which for
/// sbnav's bags holds a few Schema, Channel and Metadata records); otherwise it scans the
/// data section linearly, decompressing every chunk. Damage in the data section is always a
/// BagError with the byte offset; damage in the summary only costs the scan.

#include <algorithm>
#include <set>

#include "reader_impl.hpp"

namespace sbnav::recorder::mcap {

using namespace detail;

void McapReader::Impl::open() {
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

void McapReader::Impl::reset_content() {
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

std::pair<uint8_t, uint64_t> McapReader::Impl::record_header(uint64_t offset, uint64_t limit) const {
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

std::string McapReader::Impl::try_summary() {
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

void McapReader::Impl::setup_indexed() {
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
      if (a.timed && r->start_time >= a.first) break;
      read_message_index(*r, ch, r->index_offsets.at(ch), &times);
      for (uint64_t t : times) a.saw(t);
    }
    std::sort(list.begin(), list.end(),
              [](const ChunkRef* x, const ChunkRef* y) { return x->end_time > y->end_time; });
    for (const ChunkRef* r : list) {
      if (a.timed && r->end_time <= a.last) break;
      read_message_index(*r, ch, r->index_offsets.at(ch), &times);
      for (uint64_t t : times) a.saw(t);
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
    summary.message_times_known = true;  // the writer's own record of them
  }
}

uint64_t McapReader::Impl::read_message_index(const ChunkRef& r, uint16_t ch, uint64_t off,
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

void McapReader::Impl::finish_linear() {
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
  summary.message_times_known = true;  // a scan sees every message
}

void McapReader::Impl::fill_summary() {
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
  bool timed = false;
  for (const auto& [ch, a] : acc) {
    n += a.count;
    if (a.count > 0 && a.timed) {
      first = std::min(first, a.first);
      last = std::max(last, a.last);
      timed = true;
    }
  }
  summary.message_count = n;
  summary.message_times_known = n == 0 || timed;
  summary.message_start_time_ns = n > 0 && timed ? first : 0;
  summary.message_end_time_ns = n > 0 && timed ? last : 0;
}

void McapReader::Impl::verify() {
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

}  // namespace sbnav::recorder::mcap
