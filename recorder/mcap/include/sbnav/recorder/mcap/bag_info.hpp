// `bag info` for MCAP bags: what a bag holds, from its summary when it has one.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sbnav/recorder/mcap/mcap.hpp"

namespace sbnav::recorder::mcap {

struct ChannelInfo {
  ChannelId id = 0;
  std::string topic;
  std::string schema_name;       // "" for a schemaless channel
  std::string schema_encoding;   // "omgidl"
  std::string message_encoding;  // "cdr"
  uint64_t message_count = 0;
  uint64_t first_log_time_ns = 0;  // 0 without messages
  uint64_t last_log_time_ns = 0;
  // (count - 1) / (last - first): the mean message rate; 0 below two messages.
  double rate_hz = 0.0;
};

struct BagInfo {
  std::string path;
  uint64_t file_size_bytes = 0;
  std::string profile;
  std::string library;
  bool summary_used = false;  // false: the data section had to be scanned
  std::string scan_reason;    // why, when it was
  uint64_t message_count = 0;
  uint64_t start_time_ns = 0;  // log times; 0 without messages
  uint64_t end_time_ns = 0;
  // False when the bag counts its messages but nothing in it gives their times (see
  // FileSummary::message_times_known); the times above are then shown as unknown.
  bool times_known = true;
  double duration_s = 0.0;
  std::vector<ChannelInfo> channels;  // by channel id
  uint64_t chunk_count = 0;
  std::map<std::string, uint64_t> chunks_by_compression;  // "none", "zstd", "lz4" -> chunks
  uint64_t compressed_bytes = 0;                          // chunk records as stored
  uint64_t uncompressed_bytes = 0;
  uint64_t messages_outside_chunks = 0;
  uint64_t schema_count = 0;
  uint64_t attachment_count = 0;
  uint64_t metadata_count = 0;
  std::vector<std::string> metadata_names;
  // The clock of the bag's stamps and, for sbnav's recorder since it wrote it, of its log
  // times: "mission" (simulation: stamps from 0, log_time the mission stamp) or "utc" (a
  // vehicle: UTC stamps, log_time the receive time). From the "sbnav" metadata's "clock";
  // older bags: inferred from the first stamped message (a stamp before 1973, 10^17 ns, is
  // mission time), and their log times are receive times whatever it says. "" when neither.
  std::string clock;
  bool clock_inferred = false;
};

// The clock a stamp belongs to: "mission" below 10^17 ns (3 years of mission), else "utc".
std::string clock_of_stamp(int64_t stamp_ns);

// Reads what `info` shows: from the summary section when present (no chunk is decompressed),
// otherwise by a linear scan. Throws BagError when the bag cannot be read.
BagInfo bag_info(const std::string& path);
BagInfo bag_info(McapReader& reader, const std::string& path);

// "2024-05-01T12:00:00.123456789Z".
std::string iso_utc(uint64_t time_ns);
// Human-readable, one fact per line, channels as a table.
std::string format_bag_info(const BagInfo& info);
nlohmann::json to_json(const BagInfo& info);

}  // namespace sbnav::recorder::mcap
