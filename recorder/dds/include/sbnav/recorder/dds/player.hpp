#pragma once
/// @file
/// The player: republishes a bag's raw CDR bytes on DDS with their type names and the QoS
/// the recorder stored (reliability, durability), paced by log time at a rate, or as fast as
/// the readers accept (reliable KEEP_ALL writers block while a reader's history is full, so
/// nothing is dropped).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "sbnav/recorder/storage/storage.hpp"

namespace sbnav::recorder::dds {

struct PlayOptions {
  double rate = 1.0;  ///< multiple of recorded speed (log time)
  bool fast = false;  ///< ignore log time: as fast as readers accept
  std::vector<std::string> topics;  ///< exact names; empty: all
  std::string exclude;              ///< ECMAScript regex of topics not to play
  double start_s = 0.0;             ///< skip the first seconds of the bag (log time)
  bool loop = false;                ///< start again at the end (until stop)
  std::map<std::string, std::string> remap;  ///< topic FROM -> TO
  /// Before the first message, wait until every played topic has this many readers (0: no
  /// wait), at most `wait_timeout`.
  int wait_for_readers = 0;
  std::chrono::milliseconds wait_timeout{10000};
  /// At the end, wait until readers acknowledged everything (reliable topics).
  bool wait_for_acks = true;
  std::string participant_name = "sbnav_player";
};

struct PlayStats {
  std::uint64_t published = 0, skipped = 0, loops = 0;
  /// Messages of an older schema republished in the current one (upgrade.hpp), and messages
  /// of such a channel that did not decode with the bag's schema (not published).
  std::uint64_t upgraded = 0, undecodable = 0;
  std::map<std::string, std::uint64_t> per_topic;  ///< after remapping
  double wall_s = 0.0;
  /// Largest lateness of a publication against its due time (paced play), seconds.
  double max_late_s = 0.0;
};

/// Validates "FROM:=TO" remap arguments; throws std::invalid_argument naming the bad one.
std::map<std::string, std::string> parse_remaps(const std::vector<std::string>& args);

/// Plays `reader` until its end (or forever with loop) or until `stop` is set.
/// Throws std::runtime_error when a channel cannot be published (no type name...).
PlayStats play(recorder::storage::Reader& reader, const PlayOptions& options,
               const std::atomic<bool>* stop = nullptr);

}  // namespace sbnav::recorder::dds
