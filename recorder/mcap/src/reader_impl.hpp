/// @file
/// The MCAP reader's state (internal): records found, chunk and message references, and the steps.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "compression.hpp"
#include "io.hpp"
#include "records.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"

namespace sbnav::recorder::mcap {
namespace detail {

inline std::string at(uint64_t offset) { return " at offset " + std::to_string(offset); }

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
  // Whether first and last are log times that were seen. 2^64 - 1 is a valid log time (the
  // MCAP spec keeps no sentinel), so `first` at its initial value does not say "unknown".
  bool timed = false;
  void add(uint64_t t) {
    ++count;
    saw(t);
  }
  void saw(uint64_t t) {
    first = std::min(first, t);
    last = std::max(last, t);
    timed = true;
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

}  // namespace detail

struct McapReader::Impl {
  using ChunkRef = detail::ChunkRef;
  using LooseRef = detail::LooseRef;
  using ChannelAcc = detail::ChannelAcc;
  using Entry = detail::Entry;
  using Slot = detail::Slot;
  using Source = detail::Source;
  using ByteBlock = detail::ByteBlock;
  using Cursor = detail::Cursor;
  using Decompressor = detail::Decompressor;
  using ChunkHeader = detail::ChunkHeader;
  using SchemaRecord = detail::SchemaRecord;
  using ChannelRecord = detail::ChannelRecord;
  using MetadataRecord = detail::MetadataRecord;
  using StatisticsRecord = detail::StatisticsRecord;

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
    throw BagError(name() + ": " + what + detail::at(offset), offset);
  }

  // ---- opening ----------------------------------------------------------------------------

  void open();
  void reset_content();

  // Opcode and content length of the record at `offset`, checked against `limit`.
  std::pair<uint8_t, uint64_t> record_header(uint64_t offset, uint64_t limit) const;

  // Returns why the summary cannot be used, or "" after loading it.
  std::string try_summary();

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
  uint64_t walk(uint64_t begin, uint64_t end, bool full, bool to_data_end);

  // Parses a chunk header of which only a prefix may be in `c`; checks it against `len`.
  ChunkHeader parse_chunk_header_prefix(Cursor& c, uint64_t len, uint64_t pos) const;

  // Schemas may follow in a chunk or the summary; check_schemas() runs after opening.
  void add_channel(ChannelRecord ch, uint64_t pos);
  std::map<uint16_t, uint64_t> channel_offsets;

  void check_schemas() const;
  void check_attachment(const uint8_t* p, std::size_t n, uint64_t content_at) const;

  // ---- chunks -----------------------------------------------------------------------------

  // Reads, checks and decompresses a chunk into `slot` (entries sorted by log time).
  void load_chunk(const ChunkRef& r, Slot& slot, bool learn);
  void decode_chunk(const ChunkRef& r, const uint8_t* p, std::size_t total, Slot& slot,
                    bool learn);

  // ---- the indexed path -------------------------------------------------------------------

  void setup_indexed();

  // Reads one MessageIndex record; returns its entry count, and the times if asked.
  uint64_t read_message_index(const ChunkRef& r, uint16_t ch, uint64_t off,
                              std::vector<uint64_t>* times);

  void finish_linear();
  void fill_summary();

  // ---- reading ----------------------------------------------------------------------------

  void read(const std::function<bool(const MessageView&)>& on_message);

  // ---- verify -----------------------------------------------------------------------------

  void verify();

  // A second Source over the same bytes (verify walks with its own state).
  std::unique_ptr<Source> memory_alias() const;
};

}  // namespace sbnav::recorder::mcap
