// The storage layer of sbnav bags, as in rosbag2: front ends (recorder, player, replay,
// info, cat, render) see serialized messages on channels; the format behind them (MCAP,
// recorder/mcap) or a mock for tests implements these two interfaces.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sbnav::recorder::storage {

// A bag that cannot be read or written: the message says what and, for a malformed file,
// the byte offset where reading failed.
class BagError : public std::runtime_error {
 public:
  explicit BagError(const std::string& what, std::optional<uint64_t> offset = std::nullopt)
      : std::runtime_error(what), offset_(offset) {}
  // Byte offset in the file of the record that failed, when known.
  std::optional<uint64_t> offset() const { return offset_; }

 private:
  std::optional<uint64_t> offset_;
};

struct Schema {
  std::string name;      // fully scoped type name, "sbnav::msg::NavEstimate"
  std::string encoding;  // "omgidl"; empty for a schemaless channel
  std::string data;      // self-contained IDL text
};

struct Channel {
  std::string topic;             // DDS topic name, "rt/sbnav/auv1/nav/ekf"
  std::string message_encoding;  // "cdr"
  Schema schema;
  // Free-form per channel: the recorder stores the writer's QoS here ("reliability",
  // "durability", "history_depth", "writer_guid", ...).
  std::map<std::string, std::string> metadata;
};

using ChannelId = uint16_t;

// One serialized message; `data` is only valid during the call that hands it over.
struct MessageView {
  ChannelId channel = 0;
  uint32_t sequence = 0;         // per channel, from the writer when known
  uint64_t log_time_ns = 0;      // receive time at the recorder (ns since the Unix epoch)
  uint64_t publish_time_ns = 0;  // the sample's source timestamp
  const uint8_t* data = nullptr;
  std::size_t size = 0;
};

class Writer {
 public:
  virtual ~Writer() = default;
  // Registers a channel (and its schema, deduplicated by name + encoding + data) and
  // returns its id for write(). Ids are dense from 1 in registration order.
  virtual ChannelId add_channel(const Channel& channel) = 0;
  virtual void write(const MessageView& message) = 0;
  // Closes the open chunk now and writes it out (the recorder calls it every second of
  // mission time, so a crash loses at most that). No-op when nothing is buffered.
  virtual void flush() = 0;
  // Named key/value metadata record ("sbnav" -> mission, seed, version...).
  virtual void add_metadata(const std::string& name,
                            const std::map<std::string, std::string>& values) = 0;
  // Flushes the open chunk and writes indexes and summary. Idempotent. Destruction
  // without close() leaves a file that `recover` repairs (as after kill -9).
  virtual void close() = 0;
};

struct ChannelStats {
  ChannelId id = 0;
  Channel channel;
  uint64_t message_count = 0;
  uint64_t first_log_time_ns = 0;  // 0 when message_count == 0
  uint64_t last_log_time_ns = 0;
};

class Reader {
 public:
  virtual ~Reader() = default;
  virtual std::vector<ChannelStats> channels() const = 0;
  virtual std::map<std::string, std::map<std::string, std::string>> metadata() const = 0;
  // Every message in log-time order (ties in file order); return false from the callback to
  // stop early. Throws BagError on a malformed file.
  virtual void read(const std::function<bool(const MessageView&)>& on_message) = 0;
};

}  // namespace sbnav::recorder::storage
