#pragma once
// `pd6_emulator`: a Teledyne RDI DVL with PD6 output on TCP, fed by a vehicle's GroundTruth.

#include <memory>

#include "sbnav/runtime/dds/component.hpp"

namespace sbnav::sim::emulators::pd6 {

std::unique_ptr<runtime::dds::Component> make_pd6_emulator_component();

}  // namespace sbnav::sim::emulators::pd6
