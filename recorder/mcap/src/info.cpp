#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <ctime>
#include <map>

#include "sbnav/recorder/mcap/bag_info.hpp"

namespace sbnav::recorder::mcap {

std::string iso_utc(uint64_t time_ns) {
  const auto secs = static_cast<std::time_t>(time_ns / 1'000'000'000u);
  const auto frac = static_cast<unsigned long>(time_ns % 1'000'000'000u);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%09luZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, frac);
  return buf;
}

std::string clock_of_stamp(int64_t stamp_ns) {
  return stamp_ns < 100'000'000'000'000'000 ? "mission" : "utc";
}

namespace {

// The stamp of the first message of an sbnav type that begins with `long long stamp_ns`
// (every sbnav::msg type but Health, stamped with the wall clock), read from its plain CDR.
std::string inferred_clock(McapReader& reader) {
  std::map<ChannelId, bool> stamped;
  for (const ChannelStats& c : reader.channels()) {
    const std::string& type = c.channel.schema.name;
    stamped[c.id] = type.rfind("sbnav::msg::", 0) == 0 && type != "sbnav::msg::Health";
  }
  std::string clock;
  try {
    reader.read([&](const MessageView& m) {
      if (!stamped[m.channel] || m.size < 12 || m.data[0] != 0 || m.data[1] > 1) return true;
      const bool little = m.data[1] == 1;
      uint64_t v = 0;
      for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(m.data[4 + (little ? i : 7 - i)]) << (8 * i);
      clock = clock_of_stamp(static_cast<int64_t>(v));
      return false;
    });
  } catch (const BagError&) {
    // A damaged data section: `info` still shows the rest; the clock stays unknown.
  }
  return clock;
}

}  // namespace

BagInfo bag_info(const std::string& path) {
  auto reader = McapReader::open(path);
  return bag_info(*reader, path);
}

BagInfo bag_info(McapReader& reader, const std::string& path) {
  const FileSummary& s = reader.summary();
  BagInfo info;
  info.path = path;
  info.file_size_bytes = s.file_size_bytes;
  info.profile = s.profile;
  info.library = s.library;
  info.summary_used = s.summary_used;
  info.scan_reason = s.scan_reason;
  info.message_count = s.message_count;
  info.start_time_ns = s.message_start_time_ns;
  info.end_time_ns = s.message_end_time_ns;
  info.times_known = s.message_times_known;
  if (info.message_count > 0 && info.end_time_ns > info.start_time_ns) {
    info.duration_s = static_cast<double>(info.end_time_ns - info.start_time_ns) * 1e-9;
  }
  for (const ChannelStats& c : reader.channels()) {
    ChannelInfo ci;
    ci.id = c.id;
    ci.topic = c.channel.topic;
    ci.schema_name = c.channel.schema.name;
    ci.schema_encoding = c.channel.schema.encoding;
    ci.message_encoding = c.channel.message_encoding;
    ci.message_count = c.message_count;
    ci.first_log_time_ns = c.first_log_time_ns;
    ci.last_log_time_ns = c.last_log_time_ns;
    if (ci.message_count >= 2 && ci.last_log_time_ns > ci.first_log_time_ns) {
      ci.rate_hz = static_cast<double>(ci.message_count - 1) /
                   (static_cast<double>(ci.last_log_time_ns - ci.first_log_time_ns) * 1e-9);
    }
    info.channels.push_back(std::move(ci));
  }
  info.chunk_count = s.chunks.size();
  for (const ChunkInfo& c : s.chunks) {
    ++info.chunks_by_compression[c.compression.empty() ? "none" : c.compression];
    info.compressed_bytes += c.compressed_size;
    info.uncompressed_bytes += c.uncompressed_size;
  }
  info.messages_outside_chunks = s.messages_outside_chunks;
  info.schema_count = s.schema_count;
  info.attachment_count = s.attachment_count;
  info.metadata_count = s.metadata_count;
  const auto metadata = reader.metadata();
  for (const auto& [name, values] : metadata) info.metadata_names.push_back(name);
  if (const auto it = metadata.find("sbnav"); it != metadata.end() && it->second.count("clock")) {
    info.clock = it->second.at("clock");
  } else {
    info.clock = inferred_clock(reader);
    info.clock_inferred = !info.clock.empty();
  }
  return info;
}

namespace {

std::string bytes_text(uint64_t n) {
  char buf[64];
  if (n < 1024) {
    std::snprintf(buf, sizeof buf, "%" PRIu64 " B", n);
  } else if (n < (uint64_t{1} << 20)) {
    std::snprintf(buf, sizeof buf, "%.1f KiB", static_cast<double>(n) / 1024.0);
  } else if (n < (uint64_t{1} << 30)) {
    std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(n) / 1048576.0);
  } else {
    std::snprintf(buf, sizeof buf, "%.2f GiB", static_cast<double>(n) / 1073741824.0);
  }
  return buf;
}

}  // namespace

std::string format_bag_info(const BagInfo& info) {
  std::string out;
  char line[512];
  auto add = [&](const char* key, const std::string& value) {
    std::snprintf(line, sizeof line, "%-13s %s\n", key, value.c_str());
    out += line;
  };
  add("path:", info.path);
  add("size:",
      bytes_text(info.file_size_bytes) + " (" + std::to_string(info.file_size_bytes) + " bytes)");
  add("library:", info.library.empty() ? "-" : info.library);
  add("profile:", info.profile.empty() ? "-" : info.profile);
  add("summary:", info.summary_used ? "present (indexed)"
                                    : "not used, data section scanned: " + info.scan_reason);
  std::snprintf(line, sizeof line, "%.3f s", info.duration_s);
  add("duration:", line);
  // Every log time is shown as the number it is, 2^64 - 1 included (a valid MCAP log time).
  if (info.message_count > 0 && info.times_known) {
    add("start:", iso_utc(info.start_time_ns) + " (" + std::to_string(info.start_time_ns) + ")");
    add("end:", iso_utc(info.end_time_ns) + " (" + std::to_string(info.end_time_ns) + ")");
  } else if (info.message_count > 0) {
    const std::string why = " (no index, chunk or message of the bag gives the log times)";
    add("start:", "unknown" + why);
    add("end:", "unknown" + why);
  }
  add("messages:",
      std::to_string(info.message_count) +
          (info.messages_outside_chunks > 0
               ? " (" + std::to_string(info.messages_outside_chunks) + " outside chunks)"
               : ""));
  std::string comp;
  for (const auto& [name, n] : info.chunks_by_compression) {
    comp += (comp.empty() ? "" : ", ") + name + " " + std::to_string(n);
  }
  add("chunks:", std::to_string(info.chunk_count) + (comp.empty() ? "" : " (" + comp + ")"));
  if (info.chunk_count > 0) {
    std::snprintf(line, sizeof line, "%s stored, %s uncompressed (ratio %.2f)",
                  bytes_text(info.compressed_bytes).c_str(),
                  bytes_text(info.uncompressed_bytes).c_str(),
                  info.compressed_bytes > 0 ? static_cast<double>(info.uncompressed_bytes) /
                                                  static_cast<double>(info.compressed_bytes)
                                            : 0.0);
    add("chunk data:", line);
  }
  add("clock:", info.clock.empty()      ? std::string("unknown (no stamped sbnav message)")
                : !info.clock_inferred ? info.clock + " (the recorder's metadata)"
                                       : info.clock + " (inferred from the stamps; log_time is the receive time)");
  add("attachments:", std::to_string(info.attachment_count));
  std::string names;
  for (const std::string& n : info.metadata_names) names += (names.empty() ? "" : ", ") + n;
  add("metadata:", std::to_string(info.metadata_count) + (names.empty() ? "" : " (" + names + ")"));
  add("channels:", std::to_string(info.channels.size()));
  std::size_t topic_w = 5;
  std::size_t type_w = 6;
  for (const ChannelInfo& c : info.channels) {
    topic_w = std::max(topic_w, c.topic.size());
    type_w = std::max(type_w, c.schema_name.size());
  }
  std::snprintf(line, sizeof line, "  %5s  %-*s  %-*s  %-8s  %10s  %10s\n", "id",
                static_cast<int>(topic_w), "topic", static_cast<int>(type_w), "schema", "encoding",
                "messages", "rate_hz");
  out += line;
  for (const ChannelInfo& c : info.channels) {
    std::snprintf(line, sizeof line, "  %5u  %-*s  %-*s  %-8s  %10" PRIu64 "  %10.2f\n",
                  static_cast<unsigned>(c.id), static_cast<int>(topic_w), c.topic.c_str(),
                  static_cast<int>(type_w), c.schema_name.empty() ? "-" : c.schema_name.c_str(),
                  c.message_encoding.c_str(), c.message_count, c.rate_hz);
    out += line;
  }
  return out;
}

nlohmann::json to_json(const BagInfo& info) {
  nlohmann::json j;
  j["path"] = info.path;
  j["file_size_bytes"] = info.file_size_bytes;
  j["profile"] = info.profile;
  j["library"] = info.library;
  j["summary_used"] = info.summary_used;
  j["scan_reason"] = info.scan_reason;
  j["message_count"] = info.message_count;
  j["start_time_ns"] = info.start_time_ns;
  j["end_time_ns"] = info.end_time_ns;
  j["times_known"] = info.times_known;
  const bool times = info.message_count > 0 && info.times_known;
  j["start_time_utc"] = times ? iso_utc(info.start_time_ns) : "";
  j["end_time_utc"] = times ? iso_utc(info.end_time_ns) : "";
  j["duration_s"] = info.duration_s;
  j["chunk_count"] = info.chunk_count;
  j["chunks_by_compression"] = info.chunks_by_compression;
  j["compressed_bytes"] = info.compressed_bytes;
  j["uncompressed_bytes"] = info.uncompressed_bytes;
  j["messages_outside_chunks"] = info.messages_outside_chunks;
  j["schema_count"] = info.schema_count;
  j["attachment_count"] = info.attachment_count;
  j["metadata_count"] = info.metadata_count;
  j["metadata_names"] = info.metadata_names;
  j["clock"] = info.clock;
  j["clock_inferred"] = info.clock_inferred;
  nlohmann::json channels = nlohmann::json::array();
  for (const ChannelInfo& c : info.channels) {
    channels.push_back({{"id", c.id},
                        {"topic", c.topic},
                        {"schema_name", c.schema_name},
                        {"schema_encoding", c.schema_encoding},
                        {"message_encoding", c.message_encoding},
                        {"message_count", c.message_count},
                        {"first_log_time_ns", c.first_log_time_ns},
                        {"last_log_time_ns", c.last_log_time_ns},
                        {"rate_hz", c.rate_hz}});
  }
  j["channels"] = std::move(channels);
  return j;
}

}  // namespace sbnav::recorder::mcap
