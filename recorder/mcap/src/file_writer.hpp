// The record layer shared by the writer and recover: data-section records, chunks with their
// message indexes, and the closing DataEnd, summary section, summary offsets and footer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "io.hpp"
#include "records.hpp"

namespace sbnav::recorder::mcap::detail {

struct IndexEntry {
  uint64_t log_time;
  uint64_t offset;  // of the Message record inside the chunk's uncompressed records
};

// One channel's message index of a chunk.
struct ChannelIndex {
  uint16_t channel_id;
  const std::vector<IndexEntry>* entries;
};

struct ChunkToWrite {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t uncompressed_size = 0;
  uint32_t uncompressed_crc = 0;
  std::string compression;
  const uint8_t* records = nullptr;  // compressed
  std::size_t records_size = 0;
  // Ascending channel ids; every entry list sorted by log time.
  std::vector<ChannelIndex> indexes;
};

class FileWriter {
 public:
  FileWriter(std::unique_ptr<Sink> sink, const HeaderRecord& header);

  // Records written in the data section (and remembered for the summary).
  void write_schema(const SchemaRecord& s);
  void write_channel(const ChannelRecord& c);
  void write_metadata(const std::string& name, const std::map<std::string, std::string>& values);
  // A Message record outside any chunk (recover of unchunked files).
  void write_loose_message(const MessageHeader& m, const uint8_t* data, std::size_t size);
  // An Attachment record copied verbatim (content without opcode and length).
  void write_attachment(const uint8_t* content, std::size_t size,
                        const AttachmentIndexRecord& index);
  void write_chunk(const ChunkToWrite& chunk);
  // Schemas and channels defined inside chunks, for the summary only.
  void note_schema(const SchemaRecord& s);
  void note_channel(const ChannelRecord& c);
  // Counts a message of a chunk for the Statistics record.
  void count_message(uint16_t channel_id, uint64_t log_time) {
    if (channel_id >= channel_counts_.size()) channel_counts_.resize(channel_id + 1u, 0);
    ++channel_counts_[channel_id];
    ++message_count_;
    if (log_time < start_time_) start_time_ = log_time;
    if (log_time > end_time_) end_time_ = log_time;
  }

  void flush() { sink_->flush(); }
  void sync() { sink_->sync(); }
  // DataEnd, summary, footer, magic; closes the file.
  void finish();
  void abandon() noexcept { sink_->abandon(); }
  Sink& sink() { return *sink_; }
  const Sink& sink() const { return *sink_; }
  uint64_t message_count() const { return message_count_; }
  std::size_t chunk_count() const { return chunk_indexes_.size(); }

 private:
  void write_record(const std::vector<uint8_t>& bytes) { sink_->append(bytes); }

  std::unique_ptr<Sink> sink_;
  std::vector<uint8_t> scratch_;
  std::map<uint16_t, SchemaRecord> schemas_;
  std::map<uint16_t, ChannelRecord> channels_;
  std::vector<ChunkIndexRecord> chunk_indexes_;
  std::vector<MetadataIndexRecord> metadata_indexes_;
  std::vector<AttachmentIndexRecord> attachment_indexes_;
  std::vector<uint64_t> channel_counts_;
  uint64_t message_count_ = 0;
  uint64_t start_time_ = UINT64_MAX;
  uint64_t end_time_ = 0;
};

}  // namespace sbnav::recorder::mcap::detail
