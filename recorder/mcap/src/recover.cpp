// Recover: a linear scan that copies every sound record of the data section (chunks
// verbatim, after checking their CRC and records) and rebuilds message indexes, DataEnd and
// the summary. It stops at the first record that does not fit the file or does not parse:
// past that point nothing can be trusted to be framed.
#include "sbnav/recorder/mcap/recover.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>
#include <tuple>

#include "compression.hpp"
#include "file_writer.hpp"
#include "io.hpp"
#include "records.hpp"

namespace sbnav::recorder::mcap {
namespace {

using namespace detail;

class Recoverer {
 public:
  Recoverer(const Source& src, std::unique_ptr<Sink> sink, uint64_t max_chunk_bytes)
      : src_(src), sink_(std::move(sink)), max_chunk_bytes_(max_chunk_bytes) {}

  RecoverReport run() {
    const uint64_t size = src_.size();
    report_.input_size_bytes = size;
    uint8_t magic[kMagicSize] = {};
    if (size >= kMagicSize) src_.read(0, magic, kMagicSize);
    if (size < kMagicSize || std::memcmp(magic, kMagic, kMagicSize) != 0) {
      throw BagError(src_.name() + ": not an MCAP bag (no magic at offset 0), nothing to recover",
                     0);
    }
    HeaderRecord header;
    uint64_t pos = kMagicSize;
    bool header_ok = false;
    try {
      const auto [op, len] = record_header(pos);
      if (op != static_cast<uint8_t>(Op::header)) throw_at("expected a Header record", pos);
      const uint8_t* p = read(pos, kRecordHeaderSize + len);
      header = parse_header(Cursor(p + kRecordHeaderSize, static_cast<std::size_t>(len),
                                   pos + kRecordHeaderSize, "Header"));
      pos += kRecordHeaderSize + len;
      header_ok = true;
    } catch (const BagError& e) {
      stop(pos, e.what());
    }
    FileWriter out(std::move(sink_), header);
    if (header_ok) scan(pos, out);
    report_.bytes_dropped = dropped_bytes_ + (stop_offset_ ? size - *stop_offset_ : 0);
    report_.messages_kept = out.message_count();
    report_.chunks_kept = out.chunk_count();
    out.finish();
    report_.output_size_bytes = out.sink().offset();
    report_.input_intact =
        !report_.damage_offset && report_.chunks_dropped == 0 && report_.notes.empty();
    return report_;
  }

 private:
  [[noreturn]] void throw_at(const std::string& what, uint64_t offset) const {
    throw BagError(what + " at offset " + std::to_string(offset), offset);
  }

  // Damage that costs nothing but the record itself (or only the regenerated summary).
  void damage(uint64_t offset, const std::string& what) {
    if (!report_.damage_offset) {
      report_.damage_offset = offset;
      report_.damage = what;
    }
    report_.notes.push_back(what);
  }
  // Damage that ends the scan: everything from `offset` on is dropped.
  void stop(uint64_t offset, const std::string& what) {
    damage(offset, what);
    stop_offset_ = offset;
  }

  std::pair<uint8_t, uint64_t> record_header(uint64_t pos) const {
    const uint64_t size = src_.size();
    if (size - pos < kRecordHeaderSize) {
      throw_at("truncated record header (" + std::to_string(size - pos) + " of 9 bytes)", pos);
    }
    uint8_t h[kRecordHeaderSize];
    src_.read(pos, h, sizeof h);
    uint64_t len = 0;
    std::memcpy(&len, h + 1, 8);
    if (len > size - pos - kRecordHeaderSize) {
      throw_at("truncated " + op_name(h[0]) + " record (claims " + std::to_string(len) +
                   " bytes, " + std::to_string(size - pos - kRecordHeaderSize) + " remain)",
               pos);
    }
    return {h[0], len};
  }

  const uint8_t* read(uint64_t pos, uint64_t n) {
    if (n > max_chunk_bytes_) {
      throw_at("record of " + std::to_string(n) + " bytes, more than the limit of " +
                   std::to_string(max_chunk_bytes_),
               pos);
    }
    if (const uint8_t* p = src_.view(pos, static_cast<std::size_t>(n))) return p;
    uint8_t* p = record_.reserve(static_cast<std::size_t>(n));
    src_.read(pos, p, static_cast<std::size_t>(n));
    return p;
  }

  void scan(uint64_t pos, FileWriter& out) {
    const uint64_t size = src_.size();
    for (;;) {
      if (pos == size) {
        stop(pos, "the file ends at offset " + std::to_string(pos) +
                      " without a DataEnd record (the bag was not closed)");
        return;
      }
      uint8_t op = 0;
      uint64_t len = 0;
      const uint8_t* p = nullptr;
      try {
        std::tie(op, len) = record_header(pos);
        if (op == 0) throw_at("invalid opcode 0 (zeroed or garbage bytes)", pos);
        if (op == static_cast<uint8_t>(Op::header)) throw_at("second Header record", pos);
        if (op == static_cast<uint8_t>(Op::message_index) ||
            op == static_cast<uint8_t>(Op::data_end) || op == static_cast<uint8_t>(Op::footer)) {
          p = read(pos, kRecordHeaderSize + std::min<uint64_t>(len, 64));
        } else {
          p = read(pos, kRecordHeaderSize + len);
        }
      } catch (const BagError& e) {
        stop(pos, e.what());
        return;
      }
      const uint64_t total = kRecordHeaderSize + len;
      const uint8_t* content = p + kRecordHeaderSize;
      const auto n = static_cast<std::size_t>(len);
      // Parses with `f`; a record that does not parse ends the scan (framing is suspect).
      auto parsed = [&](const char* what, auto&& f) {
        try {
          f();
          return true;
        } catch (const BagError& e) {
          stop(pos, std::string(what) + " record at offset " + std::to_string(pos) +
                        " does not parse: " + e.what());
          return false;
        }
      };
      switch (static_cast<Op>(op)) {
        case Op::schema: {
          SchemaRecord sr;
          if (!parsed("Schema",
                      [&] { sr = parse_schema(Cursor(content, n, pos + 9, "Schema")); })) {
            return;
          }
          if (sr.id != 0 && schema_ids_.insert(sr.id).second) {
            out.write_schema(sr);
            ++report_.schemas_kept;
          }
          break;
        }
        case Op::channel: {
          ChannelRecord cr;
          if (!parsed("Channel", [&] {
                cr = parse_channel(Cursor(content, n, pos + 9, "Channel"));
                if (cr.schema_id != 0 && schema_ids_.count(cr.schema_id) == 0) {
                  throw_at("Channel references undefined schema id " + std::to_string(cr.schema_id),
                           pos);
                }
              })) {
            return;
          }
          if (channel_ids_.insert(cr.id).second) {
            out.write_channel(cr);
            ++report_.channels_kept;
          }
          break;
        }
        case Op::message: {
          MessageHeader m;
          std::pair<const uint8_t*, std::size_t> data;
          if (!parsed("Message", [&] {
                Cursor c(content, n, pos + 9, "Message");
                m = parse_message_header(c);
                if (channel_ids_.count(m.channel_id) == 0) {
                  throw_at("Message for unknown channel id " + std::to_string(m.channel_id), pos);
                }
                data = c.rest();
              })) {
            return;
          }
          out.write_loose_message(m, data.first, data.second);
          break;
        }
        case Op::chunk:
          copy_chunk(pos, content, n, total, out);
          break;
        case Op::attachment:
          copy_attachment(pos, content, n, total, out);
          break;
        case Op::metadata: {
          MetadataRecord m;
          if (!parsed("Metadata",
                      [&] { m = parse_metadata(Cursor(content, n, pos + 9, "Metadata")); })) {
            return;
          }
          out.write_metadata(m.name, m.values);
          ++report_.metadata_kept;
          break;
        }
        case Op::data_end:
          if (!parsed("DataEnd", [&] { Cursor(content, n, pos + 9, "DataEnd").u32(); })) return;
          check_tail(pos + total);
          return;
        case Op::footer:
          damage(pos, "Footer at offset " + std::to_string(pos) + " without a DataEnd");
          return;
        case Op::message_index:  // rebuilt for every kept chunk
        case Op::chunk_index:
        case Op::attachment_index:
        case Op::statistics:
        case Op::metadata_index:
        case Op::summary_offset:
          break;
        default:
          report_.notes.push_back("unknown " + op_name(op) + " record at offset " +
                                  std::to_string(pos) + " (" + std::to_string(total) +
                                  " bytes) not copied");
          dropped_bytes_ += total;
          break;
      }
      pos += total;
    }
  }

  // Copies a chunk verbatim when it decompresses, its CRC matches and its records parse;
  // otherwise drops it (its length framed it, so the scan goes on after it).
  void copy_chunk(uint64_t pos, const uint8_t* content, std::size_t n, uint64_t total,
                  FileWriter& out) {
    ChunkHeader h;
    std::string why;
    std::vector<SchemaRecord> new_schemas;
    std::vector<ChannelRecord> new_channels;
    for (auto& e : entries_) e.clear();
    touched_.clear();
    uint64_t t_min = UINT64_MAX;
    uint64_t t_max = 0;
    uint64_t messages = 0;
    try {
      Cursor c(content, n, pos + kRecordHeaderSize, "Chunk");
      h = parse_chunk_header(c);
      if (h.uncompressed_size > max_chunk_bytes_) {
        throw_at("Chunk of " + std::to_string(h.uncompressed_size) +
                     " uncompressed bytes, more than the limit of " +
                     std::to_string(max_chunk_bytes_),
                 pos);
      }
      decompressor_.decompress(h.compression, content + h.records_pos,
                               static_cast<std::size_t>(h.records_size), h.uncompressed_size,
                               chunk_, pos);
      const uint8_t* u = chunk_.data();
      const std::size_t un = chunk_.size();
      if (h.uncompressed_crc != 0 && crc32_update(0, u, un) != h.uncompressed_crc) {
        throw_at("Chunk CRC mismatch", pos);
      }
      std::set<uint16_t> chunk_channels;
      std::set<uint16_t> chunk_schemas;
      std::size_t at = 0;
      while (at < un) {
        if (un - at < kRecordHeaderSize) throw_at("truncated record inside the chunk", pos);
        const uint8_t op = u[at];
        uint64_t rlen = 0;
        std::memcpy(&rlen, u + at + 1, 8);
        if (rlen > un - at - kRecordHeaderSize) {
          throw_at("record inside the chunk overruns it", pos);
        }
        Cursor rc(u + at + kRecordHeaderSize, static_cast<std::size_t>(rlen), pos,
                  "record in Chunk");
        if (op == static_cast<uint8_t>(Op::message)) {
          const MessageHeader m = parse_message_header(rc);
          if (channel_ids_.count(m.channel_id) == 0 && chunk_channels.count(m.channel_id) == 0) {
            throw_at("Message for unknown channel id " + std::to_string(m.channel_id), pos);
          }
          if (m.channel_id >= entries_.size()) entries_.resize(m.channel_id + 1u);
          if (entries_[m.channel_id].empty()) touched_.push_back(m.channel_id);
          entries_[m.channel_id].push_back({m.log_time, at});
          t_min = std::min(t_min, m.log_time);
          t_max = std::max(t_max, m.log_time);
          ++messages;
        } else if (op == static_cast<uint8_t>(Op::schema)) {
          new_schemas.push_back(parse_schema(rc));
          chunk_schemas.insert(new_schemas.back().id);
        } else if (op == static_cast<uint8_t>(Op::channel)) {
          new_channels.push_back(parse_channel(rc));
          const ChannelRecord& cr = new_channels.back();
          if (cr.schema_id != 0 && schema_ids_.count(cr.schema_id) == 0 &&
              chunk_schemas.count(cr.schema_id) == 0) {
            throw_at("Channel in the chunk references undefined schema id " +
                         std::to_string(cr.schema_id),
                     pos);
          }
          chunk_channels.insert(cr.id);
        }
        at += kRecordHeaderSize + static_cast<std::size_t>(rlen);
      }
    } catch (const BagError& e) {
      why = e.what();
    }
    if (!why.empty()) {  // its length framed it: the scan goes on after it
      ++report_.chunks_dropped;
      dropped_bytes_ += total;
      damage(pos, "chunk at offset " + std::to_string(pos) + " dropped: " + why);
      return;
    }
    for (const SchemaRecord& s : new_schemas) {
      if (s.id != 0 && schema_ids_.insert(s.id).second) out.note_schema(s);
    }
    for (const ChannelRecord& c : new_channels) {
      if (channel_ids_.insert(c.id).second) out.note_channel(c);
    }
    ChunkToWrite w;
    // The time range is rebuilt from the messages (a reader orders chunks by it).
    w.message_start_time = messages > 0 ? t_min : 0;
    w.message_end_time = messages > 0 ? t_max : 0;
    w.uncompressed_size = h.uncompressed_size;
    w.uncompressed_crc = h.uncompressed_crc;
    w.compression = h.compression;
    w.records = content + h.records_pos;
    w.records_size = static_cast<std::size_t>(h.records_size);
    std::sort(touched_.begin(), touched_.end());
    for (uint16_t ch : touched_) {
      auto& list = entries_[ch];
      std::stable_sort(list.begin(), list.end(), [](const IndexEntry& a, const IndexEntry& b) {
        return a.log_time < b.log_time;
      });
      for (const IndexEntry& ie : list) out.count_message(ch, ie.log_time);
      w.indexes.push_back({ch, &list});
    }
    out.write_chunk(w);
  }

  void copy_attachment(uint64_t pos, const uint8_t* content, std::size_t n, uint64_t total,
                       FileWriter& out) {
    AttachmentIndexRecord index;
    std::string why;
    try {
      Cursor c(content, n, pos + kRecordHeaderSize, "Attachment");
      index.log_time = c.u64();
      index.create_time = c.u64();
      index.name = c.str();
      index.media_type = c.str();
      index.data_size = c.bytes64().second;
      const std::size_t covered = c.pos();
      const uint32_t crc = c.u32();
      if (crc != 0 && crc != crc32_update(0, content, covered)) {
        throw_at("Attachment CRC mismatch", pos);
      }
    } catch (const BagError& e) {
      why = e.what();
    }
    if (!why.empty()) {
      dropped_bytes_ += total;
      damage(pos, "attachment at offset " + std::to_string(pos) + " dropped: " + why);
      return;
    }
    out.write_attachment(content, n, index);
    ++report_.attachments_kept;
  }

  // After DataEnd: is the rest a sound summary and footer? (It is rebuilt either way.)
  void check_tail(uint64_t after_data_end) {
    const uint64_t size = src_.size();
    if (size - after_data_end < kFooterRecordSize + kMagicSize) {
      damage(after_data_end, "the summary or footer after offset " +
                                 std::to_string(after_data_end) + " is truncated");
      return;
    }
    uint8_t tail[kFooterRecordSize + kMagicSize];
    const uint64_t footer_offset = size - sizeof tail;
    src_.read(footer_offset, tail, sizeof tail);
    uint64_t flen = 0;
    std::memcpy(&flen, tail + 1, 8);
    if (std::memcmp(tail + kFooterRecordSize, kMagic, kMagicSize) != 0 ||
        tail[0] != static_cast<uint8_t>(Op::footer) || flen != kFooterContentSize) {
      damage(after_data_end, "the summary or footer after offset " +
                                 std::to_string(after_data_end) + " is truncated or damaged");
      return;
    }
    FooterRecord f =
        parse_footer(Cursor(tail + 9, kFooterContentSize, footer_offset + 9, "Footer"));
    if (f.summary_start != 0 && f.summary_crc != 0) {
      if (f.summary_start < after_data_end || f.summary_start > footer_offset) {
        damage(footer_offset, "Footer points outside the file");
        return;
      }
      const uint64_t n = footer_offset + 9 + 16 - f.summary_start;
      const uint8_t* p = read(f.summary_start, n);
      if (crc32_update(0, p, static_cast<std::size_t>(n)) != f.summary_crc) {
        damage(f.summary_start, "summary CRC mismatch");
      }
    }
  }

  const Source& src_;
  std::unique_ptr<Sink> sink_;
  uint64_t max_chunk_bytes_;
  RecoverReport report_;
  ByteBlock record_;
  ByteBlock chunk_;
  Decompressor decompressor_;
  std::set<uint16_t> schema_ids_;
  std::set<uint16_t> channel_ids_;
  std::vector<std::vector<IndexEntry>> entries_;
  std::vector<uint16_t> touched_;
  uint64_t dropped_bytes_ = 0;  // corrupt chunks and attachments, unknown records
  std::optional<uint64_t> stop_offset_;
};

}  // namespace

RecoverReport recover(const std::string& in, const std::string& out) {
  auto src = open_file_source(in);
  std::error_code ec;
  if (in == out || std::filesystem::equivalent(in, out, ec)) {
    throw BagError("recover: the output " + out + " must be another file than the input");
  }
  try {
    Recoverer r(*src, Sink::create_file(out), uint64_t{4} << 30);
    return r.run();
  } catch (...) {
    std::remove(out.c_str());
    throw;
  }
}

RecoverReport recover_memory(const uint8_t* data, std::size_t size, std::vector<uint8_t>& out,
                             uint64_t max_chunk_bytes) {
  auto src = memory_source(data, size);
  Recoverer r(*src, Sink::memory(out), max_chunk_bytes);
  return r.run();
}

std::string format_recover_report(const RecoverReport& r) {
  std::string s;
  s += r.input_intact ? "input intact: lossless copy\n" : "input damaged\n";
  if (r.damage_offset) {
    s += "damage at offset " + std::to_string(*r.damage_offset) + ": " + r.damage + "\n";
  }
  s += "kept: " + std::to_string(r.messages_kept) + " messages in " +
       std::to_string(r.chunks_kept) + " chunks, " + std::to_string(r.channels_kept) +
       " channels, " + std::to_string(r.schemas_kept) + " schemas, " +
       std::to_string(r.metadata_kept) + " metadata, " + std::to_string(r.attachments_kept) +
       " attachments\n";
  s += "dropped: " + std::to_string(r.chunks_dropped) + " corrupt chunks, " +
       std::to_string(r.bytes_dropped) + " of " + std::to_string(r.input_size_bytes) +
       " input bytes\n";
  for (const std::string& n : r.notes) s += "  " + n + "\n";
  return s;
}

nlohmann::json to_json(const RecoverReport& r) {
  nlohmann::json j;
  j["input_size_bytes"] = r.input_size_bytes;
  j["output_size_bytes"] = r.output_size_bytes;
  j["input_intact"] = r.input_intact;
  j["messages_kept"] = r.messages_kept;
  j["chunks_kept"] = r.chunks_kept;
  j["chunks_dropped"] = r.chunks_dropped;
  j["channels_kept"] = r.channels_kept;
  j["schemas_kept"] = r.schemas_kept;
  j["metadata_kept"] = r.metadata_kept;
  j["attachments_kept"] = r.attachments_kept;
  j["bytes_dropped"] = r.bytes_dropped;
  j["damage_offset"] = r.damage_offset ? nlohmann::json(*r.damage_offset) : nlohmann::json();
  j["damage"] = r.damage;
  j["notes"] = r.notes;
  return j;
}

}  // namespace sbnav::recorder::mcap
