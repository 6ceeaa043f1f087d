#pragma once
/// @file
/// Emulator of a Teledyne RDI DVL with PD6 output on a TCP server (any number of clients):
/// every 1 / rate_hz wall seconds it writes one ensemble, `:SA :TS :BI :BS :BE :BD`, from the
/// last truth given (speed over ground along the heading, heading, depth) plus a fixed bias
/// and Gaussian noise per quantity (one seeded stream). The :TS time is the emulator's UTC
/// clock; :BD integrates the earth-frame velocity. Without truth it writes nothing.
/// Resolutions are PD6's: 1 mm/s, 0.01 deg, 0.1 m depth.

#include <cstdint>
#include <memory>
#include <string>

namespace sbnav::sim::emulators::pd6 {

struct Pd6Config {
  std::string bind_address = "127.0.0.1";
  int port = 0;  ///< 0: ephemeral (kept across restarts)
  double rate_hz = 5.0;
  double speed_bias_mps = 0.0;
  double speed_noise_mps = 0.0;
  double heading_bias_rad = 0.0;
  double heading_noise_rad = 0.0;
  double depth_bias_m = 0.0;
  double depth_noise_m = 0.0;
  double altitude_m = 20.0;  ///< range to the bottom in :BD
  std::uint64_t seed = 1;
};

struct Pd6EmulatorCounters {
  std::uint64_t connections = 0;
  std::uint64_t ensembles = 0;  ///< written (to at least one client)
  std::uint64_t ticks_without_truth = 0;
  std::uint64_t injected_bytes = 0;
};

class Pd6Emulator {
 public:
  explicit Pd6Emulator(Pd6Config cfg);  ///< std::invalid_argument on bad values
  ~Pd6Emulator();
  Pd6Emulator(const Pd6Emulator&) = delete;
  Pd6Emulator& operator=(const Pd6Emulator&) = delete;

  void start();  ///< binds (the same port after a stop()) and serves on a thread
  void stop();
  bool running() const;
  int port() const;

  /// Thread-safe: the truth the next ensembles describe.
  void set_truth(double speed_mps, double heading_rad, double depth_m);
  /// Thread-safe: raw bytes to every client (garbage, for tests).
  void inject(std::string bytes);

  Pd6EmulatorCounters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One ensemble's text (CR LF lines), for tests and the emulator.
std::string format_pd6_ensemble(std::int64_t utc_ns, double speed_mps, double heading_rad,
                                double depth_m, double altitude_m, double east_m, double north_m);

}  // namespace sbnav::sim::emulators::pd6
