#pragma once
/// @file
/// A GNSS receiver on TCP: every period it sends GGA, GSA, RMC and (optionally) GST of the latest
/// position to every connected client, as a networked receiver that gpsd reads with
/// `gpsd -N tcp://127.0.0.1:PORT`. No DDS: tests drive it with set_position(); the
/// `nmea_emulator` component feeds it from GroundTruth.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "sbnav/sim/emulators/nmea/generator/nmea.hpp"

namespace sbnav::sim::emulators::nmea {

struct EmulatorConfig {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 0;  ///< 0: an ephemeral port, see NmeaEmulator::port()
  double period_s = 1.0;   ///< between epochs, wall clock
  bool gst = true;         ///< send GST with sigma_h_m
  sim::emulators::nmea::generator::GeneratorConfig generator;
  int satellites = 10;
  double hdop = 0.9;       ///< GGA and GSA (PDOP and VDOP too)
  double sigma_h_m = 1.0;  ///< per-axis 1-sigma in GST
  /// A client with more unsent bytes than this is disconnected (and counted), never waited for.
  std::size_t max_backlog_bytes = 64 * 1024;
};

struct EmulatorCounters {
  std::uint64_t epochs = 0;  ///< periods with a position (sentences sent)
  std::uint64_t epochs_without_position = 0;
  std::uint64_t sentences = 0;  ///< per client
  std::uint64_t bytes = 0;      ///< written, all clients
  std::uint64_t clients_accepted = 0;
  std::uint64_t clients_closed = 0;        ///< by the peer or on a write error
  std::uint64_t clients_dropped_slow = 0;  ///< backlog above max_backlog_bytes
  std::uint64_t accept_errors = 0;
};

class NmeaEmulator {
 public:
  /// std::invalid_argument on a bad configuration. Does not bind (see start()).
  explicit NmeaEmulator(EmulatorConfig cfg);
  ~NmeaEmulator();
  NmeaEmulator(const NmeaEmulator&) = delete;
  NmeaEmulator& operator=(const NmeaEmulator&) = delete;

  /// Binds, listens and starts the I/O thread; std::runtime_error if the address cannot be
  /// bound. Sends nothing until the first set_position().
  void start();
  /// Closes every connection and joins the thread; idempotent.
  void stop();
  /// The bound port (after start()).
  std::uint16_t port() const;

  /// The position the next epochs report: height above the ellipsoid (GGA gets it as altitude
  /// with a geoid separation of 0), UTC ns since the Unix epoch. std::invalid_argument if not
  /// finite or out of range. Thread-safe.
  void set_position(double lat_deg, double lon_deg, double alt_m, std::int64_t time_ns);

  EmulatorCounters counters() const;
  std::size_t clients() const;

  /// The sentences of one epoch (what every client receives).
  static std::string epoch_text(const EmulatorConfig& cfg, double lat_deg, double lon_deg,
                                double alt_m, std::int64_t time_ns);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sbnav::sim::emulators::nmea
