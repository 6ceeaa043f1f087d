#pragma once
// Test helpers: child processes in their own process group (gpsd, gpsfake), free ports, gpsd's
// SysV shared memory, the NMEA logs' expected positions, and a DDS collector of GnssFix and
// Health samples.

#include <sbnav/msg/GnssFixPubSubTypes.h>
#include <sbnav/msg/HealthPubSubTypes.h>
#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "sbnav/sim/emulators/nmea/generator/nmea.hpp"
#include "sbnav/runtime/dds/dds.hpp"

namespace sbnav::gnsstest {

/// True if `program` is an executable on PATH (or an absolute path).
bool have_program(const std::string& program);

/// A TCP port on 127.0.0.1 that was free a moment ago.
std::uint16_t free_port();

/// A private temporary directory, removed with its contents by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// SysV shared-memory segments visible to this process, by shmid -> (key, attach count).
struct ShmSegment {
  std::int64_t key = 0;
  std::int64_t nattch = 0;
  pid_t creator = 0;
};
std::map<std::int64_t, ShmSegment> shm_segments();

/// A child process in its own process group, its stdout and stderr in `log_path`. With
/// `private_ipc` it runs under `unshare --ipc` (when available): gpsd's SysV shared memory
/// (NTP segments 0x4e545030.., its export segment) lives in a namespace that disappears with
/// it, instead of being left in the host's.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& log_path,
          const std::map<std::string, std::string>& env = {}, bool private_ipc = true);
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  bool running();
  /// Waits up to `timeout` for the child to exit; its exit status, or -1 if still running.
  int wait(std::chrono::milliseconds timeout);
  /// Signals the whole process group (the child and what it started).
  void signal_group(int sig);
  /// SIGTERM to the group, SIGKILL after `grace`, reaped. Idempotent.
  void stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));

  static bool private_ipc_available();

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

/// Positions of the GGA sentences with a fix (quality > 0) and a good checksum, in order.
struct LogPosition {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
};
struct LogScan {
  std::vector<LogPosition> gga;
  sim::emulators::nmea::generator::SplitterCounters counters;
};
LogScan scan_log(const std::string& path);

/// Collects the GnssFix samples of one topic and the Health samples of one component.
class Collector {
 public:
  Collector(const std::string& fix_topic, const std::string& component_name);
  std::vector<msg::GnssFix> fixes() const;
  std::vector<msg::Health> health() const;
  /// Waits until `pred()` holds (polled; it may call the accessors).
  bool wait_for(const std::function<bool()>& pred, std::chrono::milliseconds timeout);
  std::size_t fix_count() const;
  /// The counter of the last Health sample (0 if none).
  std::uint64_t last_counter(const std::string& name) const;
  int last_state() const;  ///< -1 if no Health yet

 private:
  std::string component_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::vector<msg::GnssFix> fixes_;
  std::vector<msg::Health> health_;
  runtime::dds::Participant participant_;
  runtime::dds::Reader<msg::GnssFix, msg::GnssFixPubSubType> fix_reader_;
  runtime::dds::Reader<msg::Health, msg::HealthPubSubType> health_reader_;
};

/// A private DDS domain for this test process.
void use_private_domain();

}  // namespace sbnav::gnsstest
