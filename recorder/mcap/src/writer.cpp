// The MCAP Writer: Schema and Channel records in the data section when registered; messages
// into a chunk that closes on size or log-time span and is then compressed, written with
// its message indexes and flushed; the summary on close().
#include <algorithm>
#include <cstring>
#include <tuple>

#include "sbnav/common/version.hpp"
#include "compression.hpp"
#include "file_writer.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"

namespace sbnav::recorder::mcap {

std::string to_string(Compression compression) {
  switch (compression) {
    case Compression::zstd:
      return "zstd";
    case Compression::lz4:
      return "lz4";
    case Compression::none:
      break;
  }
  return "none";
}

Compression parse_compression(const std::string& name) {
  if (name == "zstd") return Compression::zstd;
  if (name == "lz4") return Compression::lz4;
  if (name == "none") return Compression::none;
  throw BagError("unknown compression \"" + name + "\" (expected zstd, lz4 or none)");
}

std::string default_library() { return std::string("sbnav ") + sbnav::version::full(); }

namespace detail {
namespace {

class McapWriter final : public Writer {
 public:
  McapWriter(std::unique_ptr<Sink> sink, const WriterOptions& options)
      : options_(options),
        file_(std::move(sink), HeaderRecord{options.profile, options.library}),
        compressor_(options.compression, options.compression_level) {
    if (options_.chunk_size_bytes == 0) throw BagError("chunk_size_bytes must be > 0");
    chunk_.reserve(static_cast<std::size_t>(
        std::min<uint64_t>(options_.chunk_size_bytes + (64u << 10), uint64_t{64} << 20)));
  }

  ~McapWriter() override {
    if (closed_) return;
    // Keep what was written so far as a file that recover repairs (no summary).
    try {
      if (!file_.sink().failed()) {
        close_chunk();
        file_.flush();
      }
    } catch (...) {
    }
    file_.abandon();
  }

  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  ChannelId add_channel(const Channel& channel) override {
    check_open();
    if (channels_.size() >= UINT16_MAX) throw BagError("a bag holds at most 65535 channels");
    uint16_t schema_id = 0;
    const Schema& s = channel.schema;
    if (!s.name.empty() || !s.encoding.empty() || !s.data.empty()) {
      auto key = std::make_tuple(s.name, s.encoding, s.data);
      auto it = schema_ids_.find(key);
      if (it == schema_ids_.end()) {
        if (schema_ids_.size() >= UINT16_MAX) throw BagError("a bag holds at most 65535 schemas");
        schema_id = static_cast<uint16_t>(schema_ids_.size() + 1);
        file_.write_schema(detail::SchemaRecord{schema_id, s.name, s.encoding, s.data});
        schema_ids_.emplace(std::move(key), schema_id);
      } else {
        schema_id = it->second;
      }
    }
    const auto id = static_cast<ChannelId>(channels_.size() + 1);
    file_.write_channel(
        ChannelRecord{id, schema_id, channel.topic, channel.message_encoding, channel.metadata});
    channels_.push_back(id);
    index_.resize(id + 1u);
    return id;
  }

  void write(const MessageView& m) override {
    check_open();
    if (m.channel == 0 || m.channel > channels_.size()) {
      throw BagError("write to unknown channel id " + std::to_string(m.channel) + " (" +
                     std::to_string(channels_.size()) + " channels registered)");
    }
    if (m.data == nullptr && m.size > 0) throw BagError("message with null data");
    if (!chunk_.empty() && options_.chunk_duration_ns > 0 && m.log_time_ns >= chunk_first_time_ &&
        m.log_time_ns - chunk_first_time_ >= options_.chunk_duration_ns) {
      close_chunk();
    }
    if (chunk_.empty()) {
      chunk_first_time_ = m.log_time_ns;
      chunk_start_ = m.log_time_ns;
      chunk_end_ = m.log_time_ns;
    }
    const std::size_t at = chunk_.size();
    const uint64_t length = kMessageFixedSize + m.size;
    chunk_.resize(at + kRecordHeaderSize + kMessageFixedSize + m.size);
    uint8_t* p = chunk_.data() + at;
    p[0] = static_cast<uint8_t>(Op::message);
    std::memcpy(p + 1, &length, 8);
    std::memcpy(p + 9, &m.channel, 2);
    std::memcpy(p + 11, &m.sequence, 4);
    std::memcpy(p + 15, &m.log_time_ns, 8);
    std::memcpy(p + 23, &m.publish_time_ns, 8);
    if (m.size > 0) std::memcpy(p + 31, m.data, m.size);

    std::vector<IndexEntry>& entries = index_[m.channel];
    if (entries.empty()) touched_.push_back(m.channel);
    entries.push_back({m.log_time_ns, at});
    chunk_start_ = std::min(chunk_start_, m.log_time_ns);
    chunk_end_ = std::max(chunk_end_, m.log_time_ns);
    file_.count_message(m.channel, m.log_time_ns);
    if (chunk_.size() >= options_.chunk_size_bytes) close_chunk();
  }

  // The recorder closes a chunk every second of mission time (storage.hpp).
  void flush() override {
    if (closed_) return;
    close_chunk();
  }

  void add_metadata(const std::string& name,
                    const std::map<std::string, std::string>& values) override {
    check_open();
    file_.write_metadata(name, values);
    file_.flush();
  }

  void close() override {
    if (closed_) return;
    close_chunk();
    closed_ = true;
    file_.finish();
  }

 private:
  void check_open() const {
    if (closed_) throw BagError("writing bag " + file_path() + ": the writer is closed");
  }
  std::string file_path() const { return file_.sink().path(); }

  void close_chunk() {
    if (chunk_.empty()) return;
    ChunkToWrite c;
    c.message_start_time = chunk_start_;
    c.message_end_time = chunk_end_;
    c.uncompressed_size = chunk_.size();
    c.uncompressed_crc = crc32_update(0, chunk_.data(), chunk_.size());
    const std::vector<uint8_t>* out = nullptr;
    if (options_.compression != Compression::none) {
      out = &compressor_.compress(chunk_.data(), chunk_.size());
    }
    if (out != nullptr && out->size() < chunk_.size()) {
      c.compression = mcap_compression_name(options_.compression);
      c.records = out->data();
      c.records_size = out->size();
    } else {  // incompressible: stored as is, cheaper to read back
      c.records = chunk_.data();
      c.records_size = chunk_.size();
    }
    std::sort(touched_.begin(), touched_.end());
    c.indexes.reserve(touched_.size());
    for (uint16_t ch : touched_) {
      std::vector<IndexEntry>& entries = index_[ch];
      if (!std::is_sorted(entries.begin(), entries.end(), by_time)) {
        std::stable_sort(entries.begin(), entries.end(), by_time);
      }
      c.indexes.push_back({ch, &entries});
    }
    file_.write_chunk(c);
    for (uint16_t ch : touched_) index_[ch].clear();
    touched_.clear();
    chunk_.clear();
    file_.flush();
    if (options_.fsync_chunks) file_.sync();
  }

  static bool by_time(const IndexEntry& a, const IndexEntry& b) { return a.log_time < b.log_time; }

  WriterOptions options_;
  FileWriter file_;
  Compressor compressor_;
  std::map<std::tuple<std::string, std::string, std::string>, uint16_t> schema_ids_;
  std::vector<ChannelId> channels_;
  std::vector<std::vector<IndexEntry>> index_;  // by channel id
  std::vector<uint16_t> touched_;               // channels with messages in the open chunk
  std::vector<uint8_t> chunk_;
  uint64_t chunk_first_time_ = 0;
  uint64_t chunk_start_ = 0;
  uint64_t chunk_end_ = 0;
  bool closed_ = false;
};

}  // namespace
}  // namespace detail

std::unique_ptr<Writer> open_mcap_writer(const std::string& path, const WriterOptions& options) {
  return std::make_unique<detail::McapWriter>(detail::Sink::create_file(path), options);
}

std::unique_ptr<Writer> open_mcap_memory_writer(std::vector<uint8_t>& out,
                                                const WriterOptions& options) {
  return std::make_unique<detail::McapWriter>(detail::Sink::memory(out), options);
}

}  // namespace sbnav::recorder::mcap
