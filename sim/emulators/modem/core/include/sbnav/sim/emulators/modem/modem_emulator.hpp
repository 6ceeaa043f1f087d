#pragma once
/// @file
/// Emulator of N EvoLogics S2C modems linked by a simulated acoustic channel: one TCP server
/// per modem (one host connection at a time; a new one replaces the old), speaking the subset
/// of the AT interface sbnav's driver uses:
///
///   AT*SENDIM,<len>,<dst>,ack|noack,<data>  -> OK; RECVIM at <dst> after the one-way travel
///                                              time; with ack, DELIVEREDIM,<dst> after the
///                                              round trip, or FAILEDIM,<dst> after ack_timeout_s
///   AT?T                                    -> the last measured one-way propagation time, us
///   other AT commands                       -> OK;  anything else -> ERROR WRONG FORMAT
///
/// Replies use the framing of the command (`+++` prefix: data mode), notifications that of the
/// last command of the connection (data mode until a command came without prefix).
///
/// Channel: travel time = |p_src - p_dst| / sound_speed from the positions set_position() was
/// last given (3-D, depth positive down); the measured time adds Gaussian noise; each message
/// is lost with loss_probability (FAILEDIM), its acknowledgement is a false response (time
/// uniform in (0, max_range_m / c)) with false_probability, or comes by a longer path (+ uniform
/// multipath_min_m..max_m) with multipath_probability; beyond max_range_m, or with a position
/// unknown, a message is lost. Draws come from one seeded stream (sbnav::Rng), so a seed gives
/// the same channel; the threads' timing does not change which draws a message gets, only the
/// order of messages does.
///
/// Time: delays are mission seconds divided by time_scale (mission seconds per wall second);
/// AT?T reports mission microseconds.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace sbnav::sim::emulators::modem {

struct ModemSpec {
  int address = 1;      ///< acoustic address, 1..254
  std::string vehicle;  ///< whose position the modem has
  int port = 0;         ///< TCP port on ChannelConfig::bind_address; 0: ephemeral
};

struct ChannelConfig {
  double sound_speed_mps = 1500.0;
  double time_noise_s = 0.0;  ///< 1-sigma of the measured one-way time
  double loss_probability = 0.0;
  double false_probability = 0.0;
  double multipath_probability = 0.0;
  double multipath_min_m = 5.0;
  double multipath_max_m = 100.0;
  double max_range_m = 5000.0;
  double ack_timeout_s = 3.0;  ///< mission seconds from a lost message to its FAILEDIM
  double im_duration_s = 0.0;  ///< the RECVIM duration field; delays RECVIM by as much
  double time_scale = 1.0;     ///< mission seconds per wall second
  std::uint64_t seed = 1;
  std::string bind_address = "127.0.0.1";
};

struct ModemEmulatorCounters {
  std::uint64_t connections = 0;
  std::uint64_t commands = 0;
  std::uint64_t bad_commands = 0;  ///< rejected by the command decoder, or ERROR answered
  std::uint64_t sent = 0;          ///< AT*SENDIM accepted
  std::uint64_t delivered = 0;     ///< RECVIM written to a connected destination
  std::uint64_t undelivered = 0;   ///< arrived at a modem without a host connection
  std::uint64_t lost = 0;
  std::uint64_t out_of_range = 0;
  std::uint64_t unknown_position = 0;
  std::uint64_t false_responses = 0;
  std::uint64_t multipath = 0;
  std::uint64_t injected_bytes = 0;
};

class ModemEmulator {
 public:
  /// Throws std::invalid_argument on bad specs (address outside 1..254, duplicate address,
  /// time_scale <= 0, probabilities outside 0..1).
  ModemEmulator(std::vector<ModemSpec> modems, ChannelConfig channel);
  ~ModemEmulator();
  ModemEmulator(const ModemEmulator&) = delete;
  ModemEmulator& operator=(const ModemEmulator&) = delete;

  /// Binds every port and serves on a thread. After a stop(), binds the same ports again
  /// (a restarted device), so that the drivers find it where it was. Throws on bind errors.
  void start();
  /// Closes every connection and server, cancels messages in flight, joins the thread.
  void stop();
  bool running() const;

  /// The bound port of modem i (valid after the first start()).
  int port(std::size_t i) const;
  std::size_t size() const;

  /// Thread-safe: the true position of `vehicle`, local NED, depth positive down.
  void set_position(const std::string& vehicle, double x_m, double y_m, double depth_m);
  /// Thread-safe: raw bytes to modem i's host connection (garbage, for tests).
  void inject(std::size_t i, std::string bytes);
  /// Thread-safe: while muted, AT*SENDIM is answered OK but nothing else ever follows.
  void set_mute(bool mute);

  ModemEmulatorCounters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sbnav::sim::emulators::modem
