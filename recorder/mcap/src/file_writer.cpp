#include "file_writer.hpp"

namespace sbnav::recorder::mcap::detail {

FileWriter::FileWriter(std::unique_ptr<Sink> sink, const HeaderRecord& header)
    : sink_(std::move(sink)) {
  scratch_.clear();
  Encoder e(scratch_);
  e.bytes(kMagic, kMagicSize);
  const std::size_t at = e.begin_record(Op::header);
  e.str(header.profile);
  e.str(header.library);
  e.end_record(at);
  write_record(scratch_);
  sink_->flush();  // an unwritable target fails here, before any message is accepted
}

void FileWriter::write_schema(const SchemaRecord& s) {
  scratch_.clear();
  Encoder e(scratch_);
  encode_schema(e, s.id, Schema{s.name, s.encoding, s.data});
  write_record(scratch_);
  note_schema(s);
}

void FileWriter::write_channel(const ChannelRecord& c) {
  scratch_.clear();
  Encoder e(scratch_);
  Channel ch;
  ch.topic = c.topic;
  ch.message_encoding = c.message_encoding;
  ch.metadata = c.metadata;
  encode_channel(e, c.id, c.schema_id, ch);
  write_record(scratch_);
  note_channel(c);
}

void FileWriter::note_schema(const SchemaRecord& s) { schemas_.emplace(s.id, s); }

void FileWriter::note_channel(const ChannelRecord& c) {
  channels_.emplace(c.id, c);
  if (c.id >= channel_counts_.size()) channel_counts_.resize(c.id + 1u, 0);
}

void FileWriter::write_metadata(const std::string& name,
                                const std::map<std::string, std::string>& values) {
  scratch_.clear();
  Encoder e(scratch_);
  encode_metadata(e, name, values);
  MetadataIndexRecord index;
  index.offset = sink_->offset();
  index.length = scratch_.size();
  index.name = name;
  write_record(scratch_);
  metadata_indexes_.push_back(std::move(index));
}

void FileWriter::write_loose_message(const MessageHeader& m, const uint8_t* data,
                                     std::size_t size) {
  scratch_.clear();
  Encoder e(scratch_);
  e.u8(static_cast<uint8_t>(Op::message));
  e.u64(kMessageFixedSize + size);
  e.u16(m.channel_id);
  e.u32(m.sequence);
  e.u64(m.log_time);
  e.u64(m.publish_time);
  write_record(scratch_);
  sink_->append(data, size);
  count_message(m.channel_id, m.log_time);
}

void FileWriter::write_attachment(const uint8_t* content, std::size_t size,
                                  const AttachmentIndexRecord& index) {
  AttachmentIndexRecord copy = index;
  copy.offset = sink_->offset();
  copy.length = kRecordHeaderSize + size;
  scratch_.clear();
  Encoder e(scratch_);
  e.u8(static_cast<uint8_t>(Op::attachment));
  e.u64(size);
  write_record(scratch_);
  sink_->append(content, size);
  attachment_indexes_.push_back(std::move(copy));
}

void FileWriter::write_chunk(const ChunkToWrite& chunk) {
  ChunkIndexRecord index;
  index.message_start_time = chunk.message_start_time;
  index.message_end_time = chunk.message_end_time;
  index.chunk_start_offset = sink_->offset();
  index.compression = chunk.compression;
  index.compressed_size = chunk.records_size;
  index.uncompressed_size = chunk.uncompressed_size;

  scratch_.clear();
  Encoder e(scratch_);
  e.u8(static_cast<uint8_t>(Op::chunk));
  e.u64(8 + 8 + 8 + 4 + 4 + chunk.compression.size() + 8 + chunk.records_size);
  e.u64(chunk.message_start_time);
  e.u64(chunk.message_end_time);
  e.u64(chunk.uncompressed_size);
  e.u32(chunk.uncompressed_crc);
  e.str(chunk.compression);
  e.u64(chunk.records_size);
  write_record(scratch_);
  sink_->append(chunk.records, chunk.records_size);
  index.chunk_length = sink_->offset() - index.chunk_start_offset;

  const uint64_t indexes_start = sink_->offset();
  scratch_.clear();
  for (const ChannelIndex& ci : chunk.indexes) {
    index.message_index_offsets[ci.channel_id] = indexes_start + scratch_.size();
    const std::size_t at = e.begin_record(Op::message_index);
    e.u16(ci.channel_id);
    e.u32(static_cast<uint32_t>(ci.entries->size() * 16));
    for (const IndexEntry& ie : *ci.entries) {
      e.u64(ie.log_time);
      e.u64(ie.offset);
    }
    e.end_record(at);
  }
  write_record(scratch_);
  index.message_index_length = scratch_.size();
  chunk_indexes_.push_back(std::move(index));
}

void FileWriter::finish() {
  scratch_.clear();
  Encoder e(scratch_);
  const uint32_t data_crc = sink_->crc();
  {
    const std::size_t at = e.begin_record(Op::data_end);
    e.u32(data_crc);
    e.end_record(at);
  }
  write_record(scratch_);
  sink_->crc_restart();
  const uint64_t summary_start = sink_->offset();

  struct Group {
    Op op;
    uint64_t start;
    uint64_t length;
  };
  std::vector<Group> groups;
  auto group = [&](Op op, auto&& body) {
    scratch_.clear();
    body();
    if (scratch_.empty()) return;
    groups.push_back({op, sink_->offset(), scratch_.size()});
    write_record(scratch_);
  };

  group(Op::schema, [&] {
    for (const auto& [id, s] : schemas_) encode_schema(e, id, Schema{s.name, s.encoding, s.data});
  });
  group(Op::channel, [&] {
    for (const auto& [id, c] : channels_) {
      Channel ch;
      ch.topic = c.topic;
      ch.message_encoding = c.message_encoding;
      ch.metadata = c.metadata;
      encode_channel(e, id, c.schema_id, ch);
    }
  });
  group(Op::statistics, [&] {
    const std::size_t at = e.begin_record(Op::statistics);
    e.u64(message_count_);
    e.u16(static_cast<uint16_t>(schemas_.size()));
    e.u32(static_cast<uint32_t>(channels_.size()));
    e.u32(static_cast<uint32_t>(attachment_indexes_.size()));
    e.u32(static_cast<uint32_t>(metadata_indexes_.size()));
    e.u32(static_cast<uint32_t>(chunk_indexes_.size()));
    e.u64(message_count_ > 0 ? start_time_ : 0);
    e.u64(message_count_ > 0 ? end_time_ : 0);
    uint32_t bytes = 0;
    for (std::size_t id = 0; id < channel_counts_.size(); ++id) {
      if (channels_.count(static_cast<uint16_t>(id)) || channel_counts_[id] > 0) bytes += 10;
    }
    e.u32(bytes);
    for (std::size_t id = 0; id < channel_counts_.size(); ++id) {
      if (channels_.count(static_cast<uint16_t>(id)) || channel_counts_[id] > 0) {
        e.u16(static_cast<uint16_t>(id));
        e.u64(channel_counts_[id]);
      }
    }
    e.end_record(at);
  });
  group(Op::chunk_index, [&] {
    for (const ChunkIndexRecord& ci : chunk_indexes_) {
      const std::size_t at = e.begin_record(Op::chunk_index);
      e.u64(ci.message_start_time);
      e.u64(ci.message_end_time);
      e.u64(ci.chunk_start_offset);
      e.u64(ci.chunk_length);
      e.u32(static_cast<uint32_t>(ci.message_index_offsets.size() * 10));
      for (const auto& [ch, off] : ci.message_index_offsets) {
        e.u16(ch);
        e.u64(off);
      }
      e.u64(ci.message_index_length);
      e.str(ci.compression);
      e.u64(ci.compressed_size);
      e.u64(ci.uncompressed_size);
      e.end_record(at);
    }
  });
  group(Op::attachment_index, [&] {
    for (const AttachmentIndexRecord& ai : attachment_indexes_) {
      const std::size_t at = e.begin_record(Op::attachment_index);
      e.u64(ai.offset);
      e.u64(ai.length);
      e.u64(ai.log_time);
      e.u64(ai.create_time);
      e.u64(ai.data_size);
      e.str(ai.name);
      e.str(ai.media_type);
      e.end_record(at);
    }
  });
  group(Op::metadata_index, [&] {
    for (const MetadataIndexRecord& mi : metadata_indexes_) {
      const std::size_t at = e.begin_record(Op::metadata_index);
      e.u64(mi.offset);
      e.u64(mi.length);
      e.str(mi.name);
      e.end_record(at);
    }
  });

  const uint64_t summary_offset_start = sink_->offset();
  scratch_.clear();
  for (const Group& g : groups) {
    const std::size_t at = e.begin_record(Op::summary_offset);
    e.u8(static_cast<uint8_t>(g.op));
    e.u64(g.start);
    e.u64(g.length);
    e.end_record(at);
  }
  e.u8(static_cast<uint8_t>(Op::footer));
  e.u64(kFooterContentSize);
  e.u64(groups.empty() ? 0 : summary_start);
  e.u64(groups.empty() ? 0 : summary_offset_start);
  write_record(scratch_);
  const uint32_t summary_crc = sink_->crc();
  scratch_.clear();
  e.u32(summary_crc);
  e.bytes(kMagic, kMagicSize);
  write_record(scratch_);
  sink_->close();
}

}  // namespace sbnav::recorder::mcap::detail
