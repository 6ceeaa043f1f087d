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
///
/// Ports of dead processes are held, not freed (`hold_dead_ports`). A Fast DDS 2.9 SHM port
/// `fastrtps_port<N>` belongs to the participant holding the flock on `fastrtps_port<N>_el`.
/// When that process is killed, the lock goes, and the next participant that probes N (a
/// restarted process: Fast DDS shifts a taken port by 2, so explicit participant ids do not
/// keep ports apart once one process has two participants) takes it over as a "zombie": it
/// deletes the segment and creates a new one, without telling the peers that still write into
/// the old mapping. Those peers go on writing into the unlinked segment, or regenerate onto a
/// segment the new owner deletes again a moment later; either way one writer's samples stop
/// reaching the new process for good, with no error (reliability resends into the same void).
/// Seen as a restarted simulator waiting 240 s for an estimate its estimator had published.
/// clean() therefore takes the flock of every `_el` file nobody holds (a dead process's) and
/// keeps it until release(): port N stays taken, later participants shift past it, and the
/// peers' stale mappings lead nowhere anyone listens. The segment itself may go.

#include <map>
#include <set>
#include <string>
#include <vector>

namespace sbnav::runtime::launch {

struct ShmHygiene {
  bool enabled = true;
  std::string dir = "/dev/shm";
  std::vector<std::string> prefixes = {"fastrtps_", "sem.fastrtps_", "fast_datasharing_"};
  bool keep_in_use = true;  ///< skip files a live process has open or mapped
  bool hold_dead_ports = true;  ///< take the `_el` lock of dead processes' ports until release()
  /// Hold only ports of these DDS domains (Fast DDS's default port mapping: domain d owns
  /// 7400 + 250 d to 7400 + 250 d + 249); empty: any. The launcher sets its children's domains,
  /// so that it never holds, nor later frees, a dead port of a concurrent launch.
  std::set<int> port_domains;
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
  /// Port numbers whose `_el` lock the last clean() took (a dead process's ports), ascending.
  const std::vector<unsigned> &last_held() const { return last_held_; }
  /// Every port held so far, ascending.
  std::vector<unsigned> held() const;
  /// Drops every lock taken and takes no more until the next snapshot(): the next clean()
  /// removes those files like the rest (call it once every process of the launch has stopped).
  void release();
  /// Replaces ShmHygiene::port_domains.
  void hold_only_domains(std::set<int> domains) { cfg_.port_domains = std::move(domains); }

  ShmCleaner(const ShmCleaner&) = delete;
  ShmCleaner& operator=(const ShmCleaner&) = delete;
  ~ShmCleaner();

  const ShmHygiene& config() const { return cfg_; }

 private:
  bool matches(const std::string& name) const;
  std::vector<std::string> list() const;

  ShmHygiene cfg_;
  std::string dir_;  ///< cfg_.dir made canonical at snapshot(), as /proc shows it
  std::set<std::string> before_;
  bool armed_ = false;
  bool holding_ = false;          ///< hold_dead_ports, between snapshot() and release()
  std::map<unsigned, int> held_;  ///< port -> fd of its `_el` file, flocked
  std::vector<unsigned> last_held_;
};

}  // namespace sbnav::runtime::launch
