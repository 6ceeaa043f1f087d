#pragma once
// Every component sbnav can run, by name: the top floor is the only code that knows them all.

#include "bridge_component.hpp"
#include "estimator_component.hpp"
#include "evologics_component.hpp"
#include "gpsd_component.hpp"
#include "modem_emulator_component.hpp"
#include "pd6_component.hpp"
#include "pd6_emulator_component.hpp"
#include "nmea_emulator_component.hpp"
#include "recorder_component.hpp"
#include "sbnav/runtime/dds/component.hpp"
#include "sim_component.hpp"

namespace sbnav::cli {

inline runtime::dds::Registry component_registry() {
  runtime::dds::Registry r;
  r.add("sim", "simulator: AUVs, beacons, sensors and acoustic channel of a mission",
        sim::make_sim_component);
  r.add("estimator", "DR, EKF and PF of one vehicle", estimator::make_estimator_component);
  r.add("recorder", "every topic (or a list) into an MCAP bag", recorder::make_recorder_component);
  r.add("bridge", "Foxglove WebSocket server: every topic, and map/3D/log channels, for Foxglove or Lichtblick",
        bridge::make_bridge_component);
  r.add("evologics", "EvoLogics S2C modem driver: vehicle role ranges, beacon role answers pings",
        drivers::evologics::make_component);
  r.add("pd6", "Teledyne RDI PD6 DVL driver: DvlVelocity, Attitude, Depth",
        drivers::pd6::make_component);
  r.add("modem_emulator", "emulated EvoLogics modems (TCP) linked by an acoustic channel",
        sim::emulators::modem::make_modem_emulator_component);
  r.add("pd6_emulator", "emulated PD6 DVL (TCP) fed by GroundTruth",
        sim::emulators::pd6::make_pd6_emulator_component);
  r.add("gpsd", "gpsd client (libgps): GnssFix and Health of one vehicle", drivers::gpsd::make_component);
  r.add("nmea_emulator", "GNSS receiver on TCP (NMEA) from a vehicle's GroundTruth, for gpsd", sim::emulators::nmea::make_nmea_emulator_component);
  // Names before the drivers got one folder per device (drivers/<device>/): still accepted,
  // with a warning.
  r.alias("modem", "evologics");
  r.alias("dvl", "pd6");
  r.alias("gnss", "gpsd");
  return r;
}

}  // namespace sbnav::cli
