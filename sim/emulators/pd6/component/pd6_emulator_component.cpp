#include "pd6_emulator_component.hpp"

#include <sbnav/msg/GroundTruthPubSubTypes.h>

#include <cstdio>
#include <fstream>

#include "sbnav/sim/emulators/pd6/pd6_emulator.hpp"
#include "sbnav/runtime/dds/dds.hpp"

namespace sbnav::sim::emulators::pd6 {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

class Pd6EmulatorComponent : public runtime::dds::Component {
 public:
  Pd6EmulatorComponent() : Component("pd6_emulator") {}

 protected:
  void on_configure(runtime::dds::Params& p) override {
    ns_ = p.string("ns", "", "topic namespace");
    vehicle_ =
        p.string("vehicle", "",
                 "vehicle whose GroundTruth (rt/sbnav/[ns/]<v>/truth) the DVL measures", true);
    Pd6Config c;
    c.bind_address = p.string("bind_address", "127.0.0.1", "address the TCP server listens on");
    c.port = static_cast<int>(p.integer("port", 0, 0, 65535, "TCP port; 0: ephemeral"));
    port_file_ = p.string("port_file", "", "file that receives the bound port once listening");
    c.rate_hz = p.number("rate_hz", 5.0, "Hz", 0.01, 100.0, "ensembles per wall second");
    c.speed_bias_mps = p.number("speed_bias_mps", 0.0, "m/s", -10.0, 10.0, "speed bias");
    c.speed_noise_mps = p.number("speed_noise_mps", 0.0, "m/s", 0.0, 10.0, "speed 1-sigma noise");
    c.heading_bias_rad =
        kDegToRad * p.number("heading_bias_deg", 0.0, "deg", -180.0, 180.0, "heading bias");
    c.heading_noise_rad =
        kDegToRad * p.number("heading_noise_deg", 0.0, "deg", 0.0, 180.0, "heading 1-sigma noise");
    c.depth_bias_m = p.number("depth_bias_m", 0.0, "m", -100.0, 100.0, "depth bias");
    c.depth_noise_m = p.number("depth_noise_m", 0.0, "m", 0.0, 100.0, "depth 1-sigma noise");
    c.altitude_m =
        p.number("altitude_m", 20.0, "m", 0.0, 9999.0, "range to the bottom reported in :BD");
    c.seed =
        static_cast<std::uint64_t>(p.integer("seed", 1, 0, INT64_MAX, "seed of the noise stream"));
    try {
      emulator_ = std::make_unique<Pd6Emulator>(c);
    } catch (const std::invalid_argument& e) {
      throw runtime::dds::ParamError(p.source() + ": " + e.what());
    }
    participant_ = std::make_unique<runtime::dds::Participant>("pd6_emulator_" +
                                                     (ns_.empty() ? "" : ns_ + "_") + vehicle_);
  }

  void on_activate() override {
    truth_ = std::make_unique<runtime::dds::Reader<msg::GroundTruth, msg::GroundTruthPubSubType>>(
        *participant_, runtime::dds::topic_name(ns_, vehicle_, "truth"), [this](const msg::GroundTruth& t) {
          emulator_->set_truth(t.speed_mps(), t.heading_rad(), t.depth_m());
        });
    emulator_->start();
    if (!port_file_.empty()) {
      { std::ofstream(port_file_ + ".tmp") << emulator_->port() << "\n"; }
      std::rename((port_file_ + ".tmp").c_str(), port_file_.c_str());
    }
  }

  void on_deactivate() override {
    truth_.reset();
    emulator_->stop();
  }

  void on_release() override {
    truth_.reset();
    emulator_.reset();
    participant_.reset();
  }

 private:
  std::string ns_, vehicle_, port_file_;
  std::unique_ptr<Pd6Emulator> emulator_;
  std::unique_ptr<runtime::dds::Participant> participant_;
  std::unique_ptr<runtime::dds::Reader<msg::GroundTruth, msg::GroundTruthPubSubType>> truth_;
};

}  // namespace

std::unique_ptr<runtime::dds::Component> make_pd6_emulator_component() {
  return std::make_unique<Pd6EmulatorComponent>();
}

}  // namespace sbnav::sim::emulators::pd6
