#pragma once
/// @file
/// The recorder front end: discovers every DDS writer (built-in discovery gives topic, type
/// name and QoS), subscribes to the topics it is asked for with raw-bytes readers whose
/// reliability and durability copy the writer's, and writes each sample to a recorder::storage::Writer with
/// its receive time or, on the mission clock, its mission stamp (log_time; see BagClock) and its
/// source timestamp (publish_time). It counts what it received
/// per remote writer and detects loss from the writers' sequence numbers.
///
/// Chunks close at least every `chunk_mission_ns` of mission time: sbnav's sensor, estimate
/// and truth types begin with `long long stamp_ns` on the mission clock, which the recorder
/// reads from the CDR bytes (Health is stamped with the wall clock and does not count). The
/// storage itself closes chunks on log time and size. A recorder killed with -9 therefore
/// loses at most the last second of mission time, whatever the simulation's speed.

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sbnav/recorder/storage/storage.hpp"

namespace sbnav::recorder::dds {

/// Which clock a bag's log_time follows (its "clock" metadata, `bag info` shows it).
enum class BagClock {
  /// The wall-clock receive time (UTC), as on a vehicle, where every stamp is UTC too.
  kUtc,
  /// Simulation (mission-time stamps, 0 at the start): the message's own stamp_ns, as rosbag2
  /// logs with use_sim_time; a message without one (Health) at the latest mission stamp
  /// received so far (0 before any). A 6 h mission simulated in 15 s then spans 6 h, and
  /// `bag play --rate 1` takes 6 h. publish_time stays the DDS source time (wall clock).
  kMission,
};
const char* to_string(BagClock c);
/// "utc" or "mission"; throws std::invalid_argument otherwise.
BagClock parse_bag_clock(const std::string& s);

struct RecorderOptions {
  /// Topics to record (exact names); empty: every topic discovered.
  std::vector<std::string> topics;
  /// ECMAScript regex; matching topics are not recorded (applies to --all too).
  std::string exclude;
  std::string participant_name = "sbnav_recorder";
  /// Close the open chunk when the mission clock advanced this far since the chunk began
  /// (0: only the storage's own log-time and size limits).
  std::int64_t chunk_mission_ns = 1'000'000'000;
  BagClock clock = BagClock::kUtc;
  /// The schema of a type name, or nullopt (recorded schemaless). Default: sbnav's own IDL.
  std::function<std::optional<recorder::storage::Schema>(const std::string& type_name)> schema_for;
};

struct WriterCount {
  std::string guid;
  std::uint64_t received = 0;
  std::uint64_t lost = 0;  ///< holes in the writer's sequence numbers
  std::int64_t first_sequence = 0, last_sequence = 0;
};

struct TopicCount {
  std::string topic, type;
  std::string reliability, durability;
  std::uint64_t received = 0, lost = 0, bytes = 0;
  std::vector<WriterCount> writers;
};

struct RecorderStats {
  std::vector<TopicCount> topics;
  /// Topics discovered but not recorded, with the reason (excluded, keyed, QoS...).
  std::vector<std::pair<std::string, std::string>> refused;
  std::uint64_t messages = 0, bytes = 0, lost = 0;
  std::string storage_error;  ///< the write failure that stopped recording, if any
  nlohmann::json to_json() const;
};

class Recorder {
 public:
  /// Starts discovering and recording at once. `storage` must outlive the recorder.
  Recorder(RecorderOptions options, recorder::storage::Writer& storage);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Takes what the readers still hold, then deletes them; nothing is written afterwards.
  /// Idempotent. Does not close the storage.
  void stop();
  RecorderStats stats() const;
  /// Waits until `n` topics are subscribed and each has matched at least one writer.
  bool wait_for_topics(std::size_t n, std::chrono::milliseconds timeout) const;
  /// Waits until no sample arrived for `quiet`, or `timeout` passed. True if quiet.
  bool wait_quiet(std::chrono::milliseconds quiet, std::chrono::milliseconds timeout) const;
  /// Non-empty once writing to the storage failed (disk full...): recording stopped.
  std::string failure() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The schema sbnav embeds for one of its own type names, or nullopt.
std::optional<recorder::storage::Schema> builtin_schema(const std::string& type_name);

/// True for sbnav types stamped on the mission clock (the first member `long long stamp_ns`).
bool mission_stamped(const std::string& type_name);

/// The first 8 bytes after the CDR encapsulation header as an int64 (the stamp of sbnav's
/// types), honouring the header's byte order; nullopt if too short or not plain CDR.
std::optional<std::int64_t> leading_int64(const uint8_t* data, std::size_t size);

}  // namespace sbnav::recorder::dds
