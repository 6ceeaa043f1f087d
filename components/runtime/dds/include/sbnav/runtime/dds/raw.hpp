#pragma once
/// @file
/// Untyped DDS endpoints for the tools that handle any topic without knowing its type at
/// compile time (the recorder, the player, the recording benchmark): a reader and a writer of
/// serialized bytes under a type name, with the QoS given, and the discovery events of remote
/// writers. Fast DDS stays behind this header: the recorder and the CLI see only sbnav types.
///
/// The bytes are a sample's whole serialized payload, the 4-byte CDR encapsulation header
/// included. Fast DDS matches endpoints by topic and type name (sbnav's types carry no
/// TypeObject), so a raw reader matches typed writers and a raw writer typed readers. Keyed
/// types cannot be carried: their instance handles need the key, which raw bytes do not give
/// without the type.

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace sbnav::runtime::dds {

class Participant;

enum class Reliability { kReliable, kBestEffort };
enum class Durability { kVolatile, kTransientLocal, kTransient, kPersistent };

/// "reliable" / "best_effort".
const char* to_string(Reliability r);
/// "volatile", "transient_local", "transient", "persistent".
const char* to_string(Durability d);

/// A DDS endpoint's GUID (prefix and entity id, 16 bytes).
using Guid = std::array<std::uint8_t, 16>;
/// Fast DDS's own text form of a GUID ("01.0f.…|0.0.1.3"), as its logs print it.
std::string guid_string(const Guid& g);

/// A remote writer that discovery reported.
struct WriterDiscovery {
  std::string topic, type;
  Guid guid{};
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  bool keyed = false;
  bool removed = false;  ///< the writer is gone (a CHANGED_QOS event reads as discovered)
};

/// Called on Fast DDS's discovery thread: must not create or delete entities (hand the event
/// to a thread of one's own), and must not block.
using WriterDiscoveryCallback = std::function<void(const WriterDiscovery&)>;

/// QoS of a raw endpoint: the profile's, with reliability and durability replaced. Payloads
/// of any size: the history's buffers grow on demand.
struct RawQos {
  std::string profile;  ///< XML profile to start from; empty: the sbnav reliable profile
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  /// Writers only: largest sample (bytes) the writer must carry.
  std::uint32_t max_sample_bytes = 65536;
  /// Writers only, 0 = the profile's: a bounded history (samples) for large payloads.
  std::int32_t history_samples = 0;
};

/// What a raw reader knows of one sample besides its bytes.
struct RawSampleInfo {
  Guid writer{};
  std::int64_t sequence = 0;         ///< the writer's sequence number
  std::uint64_t source_time_ns = 0;  ///< the writer's source timestamp (0 if before 1970)
};

/// A reader of serialized bytes. `on_data` is called on Fast DDS's thread when samples are
/// waiting (possibly before the constructor returned: it is handed the reader); it takes
/// them with take(). `on_matched` gets the current number of matched
/// writers whenever it changes.
class RawReader {
 public:
  RawReader(Participant& p, const std::string& topic, const std::string& type_name,
            const RawQos& qos, std::function<void(RawReader&)> on_data,
            std::function<void(int matched)> on_matched = {});
  ~RawReader();
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;

  /// Takes the next valid sample into `bytes` (reused) and `info`; false when none is left.
  bool take(std::vector<std::uint8_t>& bytes, RawSampleInfo& info);
  /// No more on_data / on_matched calls after this returns; take() still works.
  void stop_listening();
  const std::string& topic() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A writer of serialized bytes.
class RawWriter {
 public:
  RawWriter(Participant& p, const std::string& topic, const std::string& type_name,
            const RawQos& qos);
  ~RawWriter();
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;

  /// The writer's own sample buffer: fill it and call write() to publish without a copy.
  std::vector<std::uint8_t>& buffer();
  /// Publishes buffer(), one try: false when a reliable writer's history stayed full for the
  /// profile's max_blocking_time (a slow reader), or the sample is larger than
  /// max_sample_bytes. The buffer is left as it was, so the caller may simply retry.
  bool write();
  /// Copies `size` bytes into buffer(), then write().
  bool write(const std::uint8_t* data, std::size_t size);
  int matched() const;
  /// Waits until `n` readers are matched; false on timeout.
  bool wait_for_readers(int n, std::chrono::milliseconds timeout);
  /// Waits until every matched reader acknowledged every sample; false on timeout.
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout);
  const std::string& topic() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sbnav::runtime::dds
