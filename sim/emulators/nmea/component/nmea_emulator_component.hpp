#pragma once
// The nmea_emulator component: a GNSS receiver on TCP (NmeaEmulator) whose position is the
// vehicle's GroundTruth (rt/sbnav/[ns/]<vehicle>/truth) converted to latitude and longitude
// around a datum; sentence time = epoch_utc + mission time.

#include <memory>

#include "sbnav/runtime/dds/component.hpp"

namespace sbnav::sim::emulators::nmea {

std::unique_ptr<runtime::dds::Component> make_nmea_emulator_component();

}  // namespace sbnav::sim::emulators::nmea
