#pragma once
/// @file
/// Shared-memory hygiene. A Fast DDS process killed by a signal leaves its segments
/// (`/dev/shm/fastrtps_*`), semaphores (`sem.fastrtps_*`) and data-sharing pools
/// (`fast_datasharing_*`) behind. The cleaner records which such names exist when a launch
/// starts and later removes the ones created since, unless a live process still has the file
/// open or mapped (read from /proc/<pid>/fd and /proc/<pid>/maps: another participant may be
/// reading a dead writer's segment). Processes whose /proc entries cannot be read (other users)
/// are not seen.
///
/// What a skipped file becomes (Fast DDS 2.9, read in its SharedMemManager): a live reader's
/// watchdog checks about every 5 s whether each segment it maps still has its owner (the flock on
/// `<segment>_el`) and removes the segment of a dead one itself; the launcher's last clean(),
/// after every child has stopped, removes what is left. A participant's views of other
/// segments are released by that watchdog thread up to about a second after the participant
/// is deleted, so a process that hosted participants itself (a test) must wait for its own
/// mappings to go before clean(), or it keeps a dead peer's segment for good.

#include <set>
#include <string>
#include <vector>

namespace sbnav::launch {

struct ShmHygiene {
  bool enabled = true;
  std::string dir = "/dev/shm";
  std::vector<std::string> prefixes = {"fastrtps_", "sem.fastrtps_", "fast_datasharing_"};
  bool keep_in_use = true;  ///< skip files a live process has open or mapped
};

class ShmCleaner {
 public:
  /// No I/O until snapshot().
  explicit ShmCleaner(ShmHygiene cfg);

  /// Records the matching names present now; they are never removed.
  void snapshot();
  /// Removes the matching files that were not in the snapshot and are not in use; returns
  /// their names. Nothing before snapshot(), or when disabled. Errors are skipped.
  std::vector<std::string> clean();

  const ShmHygiene& config() const { return cfg_; }

 private:
  bool matches(const std::string& name) const;
  std::vector<std::string> list() const;

  ShmHygiene cfg_;
  std::string dir_;  ///< cfg_.dir made canonical at snapshot(), as /proc shows it
  std::set<std::string> before_;
  bool armed_ = false;
};

}  // namespace sbnav::launch
