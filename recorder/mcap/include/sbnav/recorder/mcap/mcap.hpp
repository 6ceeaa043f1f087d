// MCAP (mcap.dev, spec v0) storage for sbnav bags: a chunked, compressed, indexed writer and
// a validating reader behind the storage interface of sbnav/recorder/storage/storage.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sbnav/recorder/storage/storage.hpp"

namespace sbnav::recorder::mcap {

// The storage interface this library implements, under the names its code and its callers use
// (mcap::Reader is storage::Reader: one type, two spellings of its namespace).
using storage::BagError;
using storage::Channel;
using storage::ChannelId;
using storage::ChannelStats;
using storage::MessageView;
using storage::Reader;
using storage::Schema;
using storage::Writer;

enum class Compression { none, zstd, lz4 };

// "none", "zstd", "lz4".
std::string to_string(Compression compression);
// Inverse of to_string(); throws BagError on anything else.
Compression parse_compression(const std::string& name);

// "sbnav <version>", the default Header.library of sbnav's bags.
std::string default_library();

struct WriterOptions {
  Compression compression = Compression::zstd;
  // zstd level (1 fastest .. 19); lz4 and none ignore it.
  int compression_level = 3;
  // A chunk closes when its uncompressed records reach this size...
  uint64_t chunk_size_bytes = 1u << 20;
  // ...or when a message's log time is >= the chunk's first log time + this (0: no limit).
  uint64_t chunk_duration_ns = 1'000'000'000;
  // fsync() after every chunk (a chunk is always written and flushed when it closes).
  bool fsync_chunks = false;
  std::string profile;
  std::string library = default_library();
};

// Creates (truncates) `path` and writes the magic and Header. Throws BagError with the path
// and strerror on any I/O failure, here and in every later call.
std::unique_ptr<Writer> open_mcap_writer(const std::string& path,
                                         const WriterOptions& options = {});
// The same writer into memory: the file's bytes are appended to `out`, which must outlive
// the writer (tests and fuzzing).
std::unique_ptr<Writer> open_mcap_memory_writer(std::vector<uint8_t>& out,
                                                const WriterOptions& options = {});

struct ReaderOptions {
  // Largest decompressed chunk the reader accepts (a corrupt size must not allocate GiBs).
  uint64_t max_chunk_bytes = uint64_t{4} << 30;
};

struct ChunkInfo {
  uint64_t offset = 0;  // of the Chunk record
  uint64_t length = 0;  // of the Chunk record, opcode and length included
  uint64_t message_start_time_ns = 0;
  uint64_t message_end_time_ns = 0;
  std::string compression;  // "" (none), "zstd", "lz4"
  uint64_t compressed_size = 0;
  uint64_t uncompressed_size = 0;
};

// What the reader learnt when it opened a file: from the summary section when present and
// valid, otherwise from a linear scan of the data section.
struct FileSummary {
  uint64_t file_size_bytes = 0;
  std::string profile;
  std::string library;
  bool summary_used = false;
  // Why the summary could not be used (empty when it was): no summary written, or the
  // footer or summary is damaged (with its offset).
  std::string scan_reason;
  uint64_t message_count = 0;
  uint64_t message_start_time_ns = 0;  // 0 when there is no message
  uint64_t message_end_time_ns = 0;
  // False only when messages are counted (Statistics) but no index, chunk or message gave their
  // times; then the two times above are 0 and mean nothing. Every value of a known time is a
  // time, 2^64 - 1 included: MCAP has no "unknown" sentinel for log times.
  bool message_times_known = true;
  uint64_t schema_count = 0;
  uint64_t channel_count = 0;
  uint64_t attachment_count = 0;
  uint64_t metadata_count = 0;
  std::vector<ChunkInfo> chunks;  // in file order
  uint64_t messages_outside_chunks = 0;
};

// The MCAP reader, with the lower-level access that `bag info` needs.
class McapReader final : public Reader {
 public:
  // Throws BagError (with the byte offset) when the file is not MCAP or is damaged in a way
  // that loses data; a damaged summary falls back to a linear scan (see summary()).
  static std::unique_ptr<McapReader> open(const std::string& path,
                                          const ReaderOptions& options = {});
  // Reads `size` bytes at `data`, which are not copied and must outlive the reader.
  static std::unique_ptr<McapReader> open_memory(const uint8_t* data, std::size_t size,
                                                 const ReaderOptions& options = {});
  ~McapReader() override;
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  std::vector<ChannelStats> channels() const override;
  std::map<std::string, std::map<std::string, std::string>> metadata() const override;
  // Messages in log-time order (ties in file order), one decompressed chunk at a time plus
  // those that overlap it in time. Checks every chunk's CRC on the way.
  void read(const std::function<bool(const MessageView&)>& on_message) override;

  const FileSummary& summary() const;
  // Reads every byte: every record, chunk CRCs, the data-section CRC, and whether the
  // summary agrees with the data. Throws BagError at the first problem.
  void verify();

  struct Impl;

 private:
  explicit McapReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

std::unique_ptr<Reader> open_mcap_reader(const std::string& path);

}  // namespace sbnav::recorder::mcap
