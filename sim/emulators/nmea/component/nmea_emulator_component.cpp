#include "nmea_emulator_component.hpp"

#include <sbnav/msg/GroundTruthPubSubTypes.h>

#include <spdlog/spdlog.h>
#include <atomic>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "sbnav/common/local_frame.hpp"
#include "sbnav/sim/emulators/nmea/emulator.hpp"
#include "sbnav/sim/emulators/nmea/epoch.hpp"
#include "sbnav/runtime/dds/dds.hpp"

namespace sbnav::sim::emulators::nmea {
namespace {

class NmeaEmulatorComponent : public runtime::dds::Component {
 public:
  NmeaEmulatorComponent() : Component("nmea_emulator") {}

 protected:
  void on_configure(runtime::dds::Params& p) override {
    vehicle_ =
        p.string("vehicle", "", "vehicle whose GroundTruth is the receiver's position", true);
    ns_ = p.string("ns", "", "topic namespace");
    EmulatorConfig c;
    c.bind_address = p.string("bind", "127.0.0.1", "address to listen on");
    c.port = static_cast<std::uint16_t>(
        p.integer("port", 0, 0, 65535, "TCP port (0: ephemeral, see port_file)"));
    c.period_s = p.number("period_s", 1.0, "s", 0.01, 3600.0,
                          "epoch period (wall clock); each epoch forwards the latest truth");
    c.gst = p.boolean("gst", true, "send GST (per-axis sigma sigma_h_m)");
    c.generator.talker = p.string("talker", "GP", "NMEA talker");
    c.satellites = static_cast<int>(p.integer("satellites", 10, 0, 99, "satellites in GGA"));
    c.hdop = p.number("hdop", 0.9, "", 0.0, 99.0, "HDOP in GGA");
    c.sigma_h_m = p.number("sigma_h_m", 1.0, "m", 0.0, 1e4,
                           "per-axis 1-sigma in GST (the emulator adds no noise)");
    const double lat = p.number("datum_lat_deg", std::nan(""), "deg", -90.0, 90.0,
                                "latitude of the mission's local origin (required)");
    const double lon = p.number("datum_lon_deg", std::nan(""), "deg", -180.0, 180.0,
                                "longitude of the local origin (required)");
    datum_alt_m_ = p.number("datum_alt_m", 0.0, "m", -1e4, 1e5,
                            "height of the local origin above the ellipsoid");
    if (std::isnan(lat) || std::isnan(lon))
      throw runtime::dds::ParamError(p.source() + ": datum_lat_deg and datum_lon_deg are required");
    const std::string epoch =
        p.string("epoch_utc", "2024-01-01T00:00:00Z",
                 "UTC of mission time 0 (sentence time = epoch_utc + stamp_ns)");
    try {
      epoch_ns_ = parse_utc(epoch);
      emulator_ = std::make_unique<NmeaEmulator>(c);
    } catch (const std::invalid_argument& e) {
      throw runtime::dds::ParamError(p.source() + ": " + e.what());
    }
    port_file_ = p.string("port_file", "", "write the bound TCP port to this file at activation");
    local_ = std::make_unique<LocalFrame>(Geodetic{lat, lon, datum_alt_m_});
    participant_ = std::make_unique<runtime::dds::Participant>("nmea_emulator_" +
                                                     (ns_.empty() ? "" : ns_ + "_") + vehicle_);
  }

  void on_activate() override {
    emulator_->start();
    if (!port_file_.empty()) {
      std::ofstream f(port_file_);
      f << emulator_->port() << "\n";
      if (!f) throw std::runtime_error("cannot write " + port_file_);
    }
    spdlog::info("nmea_emulator: {} on TCP port {}", vehicle_, emulator_->port());
    truth_ = std::make_unique<runtime::dds::Reader<msg::GroundTruth, msg::GroundTruthPubSubType>>(
        *participant_, runtime::dds::topic_name(ns_, vehicle_, "truth"),
        [this](const msg::GroundTruth& g) { on_truth(g); });
  }

  void on_deactivate() override {
    truth_.reset();
    emulator_->stop();
    const auto c = emulator_->counters();
    std::lock_guard<std::mutex> lock(mutex_);
    spdlog::info("nmea_emulator: {} epochs, {} clients, {} dropped as slow, {} truth samples rejected",
                 c.epochs, c.clients_accepted, c.clients_dropped_slow, rejected_);
  }

  void on_release() override {
    truth_.reset();
    participant_.reset();
    emulator_.reset();
  }

 private:
  void on_truth(const msg::GroundTruth& g) {
    const Geodetic p = local_->to_geodetic({g.x_m(), g.y_m(), g.depth_m()});
    const double lat = p.lat_deg, lon = p.lon_deg, h = p.height_m;
    try {
      emulator_->set_position(lat, lon, h, epoch_ns_ + g.stamp_ns());
    } catch (const std::invalid_argument& e) {  // a non-finite truth sample: never sent
      std::lock_guard<std::mutex> lock(mutex_);
      if (rejected_++ == 0) spdlog::warn("nmea_emulator: {} (later ones are counted only)", e.what());
    }
  }

  std::string vehicle_, ns_, port_file_;
  double datum_alt_m_ = 0.0;
  std::int64_t epoch_ns_ = 0;
  std::unique_ptr<LocalFrame> local_;
  std::unique_ptr<NmeaEmulator> emulator_;
  std::unique_ptr<runtime::dds::Participant> participant_;
  std::unique_ptr<runtime::dds::Reader<msg::GroundTruth, msg::GroundTruthPubSubType>> truth_;
  mutable std::mutex mutex_;
  std::uint64_t rejected_ = 0;
};

}  // namespace

std::unique_ptr<runtime::dds::Component> make_nmea_emulator_component() {
  return std::make_unique<NmeaEmulatorComponent>();
}

}  // namespace sbnav::sim::emulators::nmea
